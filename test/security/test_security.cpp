// DDS Security (issue #9). Every keystore is made here, at test time, by `omni security`
// (Debian's openssl), in the test's temporary folder.
//
//   * a secured domain runs the paper scenario with the unsecured (and direct) log;
//   * a participant without identity receives nothing and injects nothing;
//   * a valid identity without permission to publish /omni/wheel_command is refused,
//     and the launch says which process, topic and permissions file;
//   * UDP on loopback: a raw-socket capture holds a known payload in clear unsecured,
//     never secured;
//   * expired, wrongly signed, tampered or missing files: a clear message naming the
//     file, non-zero exit, nothing started.
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "../support/child.hpp"
#include "../support/domain.hpp"
#include "../support/run_command.hpp"
#include "security_marker.hpp"

using omni::test::Child;
using omni::test::claim_domain;
using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";
const std::string kProbe = OMNI_SECURITY_PROBE;
const std::string kAllTopics =
    " --topic rt/omni/reference:omni_msgs/msg/Reference --topic rt/omni/measured_pose:omni_msgs/msg/MeasuredPose"
    " --topic rt/omni/ground_truth:omni_msgs/msg/GroundTruth --topic rt/omni/state_estimate:omni_msgs/msg/StateEstimate"
    " --topic rt/omni/wheel_command:omni_msgs/msg/WheelCommand"
    " --topic rt/omni/controller_status:omni_msgs/msg/ControllerStatus --topic rt/clock:rosgraph_msgs/msg/Clock";

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "omni_security_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string env(const std::string& profile = OMNI_LOOPBACK_PROFILE) {
  return "OMNI_FASTDDS_PROFILE='" + profile + "' ROS_DOMAIN_ID=" + std::to_string(claim_domain()) + " ";
}

// The paper's four processes; the plant optionally capped in speed (lockstep.max_speed)
// so that a run lasts long enough for outside participants to try their luck, and
// waiting for one more /clock reader than the trajectory (lockstep.min_clock_subscribers)
// so that it starts only once an outside reader is there; the controller optionally
// given another enclave.
std::string write_launch(const std::string& dir, double max_speed, const std::string& controller_enclave = "") {
  std::string y = "processes:\n";
  for (const char* c : {"trajectory", "plant", "observer", "controller"}) {
    y += std::string("  - {name: ") + c + ", type: component, plugin: " + c + ", namespace: /omni, parameters: [" + kPaper + "]";
    if (std::string(c) == "plant" && max_speed > 0)
      y += ", overrides: [\"plant.lockstep.max_speed=" + std::to_string(max_speed) + "\", \"plant.lockstep.min_clock_subscribers=2\"]";
    if (std::string(c) == "controller" && !controller_enclave.empty()) y += ", enclave: " + controller_enclave;
    y += "}\n";
  }
  const std::string path = dir + "/launch.yaml";
  std::ofstream(path) << y;
  return path;
}

// A keystore with the paper graph's enclaves (/omni/<component>), /omni/paper_graph (the
// one-container launch), a monitor, and the capture test's talker and listener.
std::string make_keystore(const std::string& dir) {
  const std::string ks = dir + "/keystore";
  for (const std::string& cmd :
       {" security create-keystore " + ks,
        " security create-enclave " + ks + " --launch " + kSrc + "/bringup/paper_processes.yaml",
        " security create-enclave " + ks + " --launch " + kSrc + "/bringup/paper_container.yaml",
        " security create-enclave " + ks + " /omni/monitor",
        " security create-enclave " + ks + " /probe/talker --publish /omni/reference",
        " security create-enclave " + ks + " /probe/listener --subscribe /omni/reference"}) {
    const auto r = run_command(kOmni + cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
  }
  return ks;
}

// "key=N" in a probe's output; -1 if absent.
long field(const std::string& output, const std::string& key) {
  const auto at = output.rfind(key + "=");
  return at == std::string::npos ? -1 : std::atol(output.c_str() + at + key.size() + 1);
}

std::string direct_log(const std::string& dir) {
  const auto r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --controller intelligent --log " + dir + "/direct.log");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return slurp(dir + "/direct.log");
}

}  // namespace

TEST(Security, KeystoreHasTheRos2LayoutAndLeastPrivilegePermissions) {
  const std::string dir = fresh_dir("layout");
  const std::string ks = make_keystore(dir);
  for (const char* f : {"public/ca.cert.pem", "public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
                        "private/ca.key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
                        "enclaves/governance.xml", "enclaves/governance.p7s"})
    EXPECT_TRUE(exists(ks + "/" + f)) << f;
  for (const char* e : {"controller", "plant", "observer", "trajectory", "paper_graph", "monitor"})
    for (const char* f : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem", "governance.p7s",
                          "permissions.xml", "permissions.p7s"})
      EXPECT_TRUE(exists(ks + "/enclaves/omni/" + e + "/" + f)) << e << "/" << f;
  // Debian's openssl agrees: signed by the keystore's CA, ECDSA P-256, CN = the enclave.
  auto r = run_command("openssl smime -verify -in " + ks + "/enclaves/omni/controller/permissions.p7s -CAfile " + ks +
                       "/public/permissions_ca.cert.pem -text -out /dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_command("openssl verify -CAfile " + ks + "/public/identity_ca.cert.pem " + ks + "/enclaves/omni/controller/cert.pem");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_command("openssl x509 -in " + ks + "/enclaves/omni/controller/cert.pem -noout -subject -text");
  EXPECT_NE(r.output.find("CN = /omni/controller"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("prime256v1"), std::string::npos) << r.output;
  // Each component gets exactly its own topics.
  const auto section = [](const std::string& xml, const std::string& tag) {
    const auto a = xml.find("<" + tag + ">"), b = xml.find("</" + tag + ">");
    return a == std::string::npos ? std::string() : xml.substr(a, b - a);
  };
  const std::string controller = slurp(ks + "/enclaves/omni/controller/permissions.xml");
  EXPECT_NE(section(controller, "publish").find("<topic>rt/omni/wheel_command</topic>"), std::string::npos) << controller;
  EXPECT_NE(section(controller, "subscribe").find("<topic>rt/omni/state_estimate</topic>"), std::string::npos);
  EXPECT_EQ(section(controller, "publish").find("rt/omni/measured_pose"), std::string::npos);
  EXPECT_NE(controller.find("<default>DENY</default>"), std::string::npos);
  const std::string observer = slurp(ks + "/enclaves/omni/observer/permissions.xml");
  EXPECT_EQ(observer.find("wheel_command"), std::string::npos) << observer;
  const std::string plant = slurp(ks + "/enclaves/omni/plant/permissions.xml");
  EXPECT_NE(section(plant, "subscribe").find("<topic>rt/omni/wheel_command</topic>"), std::string::npos) << plant;
  EXPECT_EQ(section(plant, "publish").find("wheel_command"), std::string::npos) << plant;
  const std::string monitor = slurp(ks + "/enclaves/omni/monitor/permissions.xml");
  EXPECT_NE(section(monitor, "subscribe").find("<topic>rt/omni/*</topic>"), std::string::npos) << monitor;
  EXPECT_EQ(section(monitor, "publish").find("rt/"), std::string::npos) << monitor;  // only ros_discovery_info
  // An enclave name that tells nothing is refused, naming the options.
  r = run_command(kOmni + " security create-enclave " + ks + " /omni/whatever");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot tell what enclave /omni/whatever may publish"), std::string::npos) << r.output;
  r = run_command(kOmni + " security list " + ks);
  EXPECT_NE(r.output.find("/omni/controller\n"), std::string::npos) << r.output;
}

TEST(Security, SecuredDomainRunsThePaperScenarioWithTheUnsecuredLog) {
  const std::string dir = fresh_dir("paper");
  const std::string ks = make_keystore(dir);
  const std::string direct = direct_log(dir);
  ASSERT_GT(direct.size(), 100000u);
  run_command("mkdir -p " + dir + "/plain " + dir + "/secure " + dir + "/secure_container");
  auto r = run_command(env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --log-dir " + dir + "/plain");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --secure " + ks + " --log-dir " +
                  dir + "/secure");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(env() + kOmni + " launch " + kSrc + "/bringup/paper_container.yaml --secure " + ks + " --log-dir " +
                  dir + "/secure_container");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(slurp(dir + "/plain/omni.log") == direct);
  EXPECT_TRUE(slurp(dir + "/secure/omni.log") == direct) << "the secured four-process log differs";
  EXPECT_TRUE(slurp(dir + "/secure_container/omni.log") == direct) << "the secured container log differs";
  r = run_command(kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --secure " + ks + " --check");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("controller: enclave /omni/controller ok"), std::string::npos) << r.output;
}

TEST(Security, ParticipantWithoutIdentitySeesNoDataAndCannotInject) {
  const std::string dir = fresh_dir("no_identity");
  const std::string ks = make_keystore(dir);
  const std::string direct = direct_log(dir);
  // 60 s of lockstep in about 3 s, started once a second /clock reader is there: unsecured,
  // the listener without identity; secured, the monitor (the listener cannot match).
  const std::string launch = write_launch(dir, 20.0);
  for (const bool secure : {false, true}) {
    SCOPED_TRACE(secure ? "secured graph" : "unsecured graph");
    const std::string out = dir + (secure ? "/secure" : "/plain");
    run_command("mkdir -p " + out);
    Child listener(env() + kProbe + " listen --duration 60" + kAllTopics, out + "/listener.txt");
    Child injector(env() + kProbe + " inject --duration 60 --rate 200", out + "/injector.txt");
    // With an identity (the monitor's), the same data is there to be seen.
    Child monitor(env() + kProbe + " listen --duration 60 --keystore " + ks + " --enclave /omni/monitor" + kAllTopics,
                  out + "/monitor.txt");
    ASSERT_TRUE(listener.wait_for_output("ready", std::chrono::seconds(10))) << listener.output();
    ASSERT_TRUE(injector.wait_for_output("ready", std::chrono::seconds(10))) << injector.output();
    ASSERT_TRUE(monitor.wait_for_output("ready", std::chrono::seconds(10))) << monitor.output();
    const auto r = run_command(env() + kOmni + " launch " + launch + (secure ? " --secure " + ks : "") + " --log-dir " + out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (Child* c : {&listener, &injector, &monitor}) c->signal(SIGINT);  // they print their counts
    ASSERT_EQ(listener.wait(std::chrono::seconds(15)), 0) << listener.output();
    ASSERT_EQ(injector.wait(std::chrono::seconds(15)), 0) << injector.output();
    ASSERT_EQ(monitor.wait(std::chrono::seconds(15)), 0) << monitor.output();
    EXPECT_TRUE(slurp(out + "/omni.log") == direct) << "the log differs from the direct runner's";
    std::printf("%s: no-identity listener: %s", secure ? "secured" : "unsecured", listener.output().c_str());
    std::printf("%s: no-identity injector: %s", secure ? "secured" : "unsecured", injector.output().c_str());
    // The listener also hears the injector (both without identity, on the same domain):
    // its samples carry the marker, the graph's never do.
    const long graph_samples = field(listener.output(), "received") - field(listener.output(), "marker");
    const long injector_matched = field(injector.output(), "matched");
    if (!secure) {
      // The probes work: unsecured, they see the graph and reach the plant (which drops
      // the NaN commands and says so).
      EXPECT_GT(graph_samples, 1000) << listener.output();
      EXPECT_EQ(injector_matched, 2) << "the plant and the listener:\n" << injector.output();
      EXPECT_NE(r.output.find("/omni/plant input"), std::string::npos) << r.output;
      // An identity-holding participant sees nothing of an unsecured domain.
      EXPECT_NE(monitor.output().find("received=0 matched=0"), std::string::npos) << monitor.output();
    } else {
      EXPECT_EQ(graph_samples, 0) << listener.output();
      EXPECT_EQ(injector_matched, 1) << "only the other probe without identity, never the plant:\n" << injector.output();
      EXPECT_EQ(r.output.find("/omni/plant input"), std::string::npos) << "a command reached the plant:\n" << r.output;
      EXPECT_GT(field(monitor.output(), "received"), 1000) << monitor.output();
    }
  }
}

TEST(Security, IdentityWithoutPublishPermissionIsRefused) {
  const std::string dir = fresh_dir("no_permission");
  const std::string ks = make_keystore(dir);
  // A participant with the monitor's valid identity cannot create a wheel_command writer.
  auto r = run_command(env() + kProbe + " inject --duration 1 --keystore " + ks + " --enclave /omni/monitor");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("cannot create DataWriter on rt/omni/wheel_command (DDS Security: enclave /omni/monitor is "
                          "not permitted this topic by " + ks),
            std::string::npos)
      << r.output;
  // In a graph: the controller started with the observer's identity (valid, but no
  // permission for wheel_command) is refused, the launch says so and stops.
  const std::string launch = write_launch(dir, 0, "/omni/observer");
  r = run_command(env() + kOmni + " launch " + launch + " --secure " + ks + " --log-dir " + dir);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("cannot create DataWriter on rt/omni/wheel_command (DDS Security: enclave /omni/observer"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("process 'controller'"), std::string::npos) << r.output;
}

namespace {
// Raw capture of the UDP datagrams on `lo` to and from one DDS domain's ports.
class LoopbackCapture {
 public:
  explicit LoopbackCapture(int domain) : low_(7400 + 250 * domain), high_(7400 + 250 * (domain + 1)) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    int size = 16 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    sockaddr_ll sll{};
    sll.sll_family = AF_PACKET;
    sll.sll_protocol = htons(ETH_P_ALL);
    sll.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&sll), sizeof sll) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] { run(); });
  }
  ~LoopbackCapture() { stop(); }
  bool ok() const { return fd_ >= 0; }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  size_t datagrams() const { return datagrams_; }
  // Datagrams to a participant's user-data unicast port (RTPS d3 = 11 + 2 * participant id),
  // i.e. samples, their heartbeats and acknowledgements; discovery uses the other ports.
  size_t user_unicast_datagrams() const { return user_unicast_; }
  size_t bytes() const { return bytes_; }
  size_t markers() const { return markers_; }
  size_t count(const std::string& text) const {
    size_t n = 0;
    for (size_t at = payload_.find(text); at != std::string::npos; at = payload_.find(text, at + 1)) ++n;
    return n;
  }

 private:
  void run() {
    std::vector<uint8_t> buf(1 << 16);
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n <= 0 || from.sll_pkttype == PACKET_OUTGOING) continue;  // lo shows each datagram twice
      if (n < 14 + 20 + 8) continue;
      const uint8_t* ip = buf.data() + 14;
      if (((ip[0] >> 4) != 4) || ip[9] != IPPROTO_UDP) continue;
      const size_t ihl = (ip[0] & 0xF) * 4u;
      const uint8_t* udp = ip + ihl;
      if (static_cast<ssize_t>(14 + ihl + 8) > n) continue;
      const int sport = (udp[0] << 8) | udp[1], dport = (udp[2] << 8) | udp[3];
      const auto ours = [this](int port) { return port >= low_ && port < high_; };
      if (!ours(sport) && !ours(dport)) continue;
      const uint8_t* payload = udp + 8;
      const size_t size = static_cast<size_t>(n) - 14 - ihl - 8;
      ++datagrams_;
      if (ours(dport) && (dport - low_) >= 11 && (dport - low_) % 2 == 1) ++user_unicast_;
      bytes_ += size;
      markers_ += omni::test::count_marker(payload, size);
      payload_.append(reinterpret_cast<const char*>(payload), size);
    }
  }
  int low_, high_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  size_t datagrams_ = 0, bytes_ = 0, markers_ = 0, user_unicast_ = 0;
  std::string payload_;
};
}  // namespace

TEST(Security, UdpCaptureHoldsNoPlaintextPayloadUnderSecurity) {
  const std::string dir = fresh_dir("capture");
  const std::string ks = make_keystore(dir);
  const std::string udp_env = env(OMNI_UDP_LOOPBACK_PROFILE);
  const std::string topics = " --topic rt/omni/reference:omni_msgs/msg/Reference";
  for (const bool secure : {false, true}) {
    SCOPED_TRACE(secure ? "secured" : "unsecured");
    LoopbackCapture capture(claim_domain());
    ASSERT_TRUE(capture.ok()) << "cannot open an AF_PACKET socket on lo (needs root or CAP_NET_RAW): " << std::strerror(errno);
    const std::string sl = secure ? " --keystore " + ks + " --enclave /probe/listener" : "";
    const std::string st = secure ? " --keystore " + ks + " --enclave /probe/talker" : "";
    Child listener(udp_env + kProbe + " listen --expect 50 --duration 20" + topics + sl, dir + "/listener.txt");
    ASSERT_TRUE(listener.wait_for_output("ready", std::chrono::seconds(10))) << listener.output();
    const auto r = run_command(udp_env + kProbe + " talk --count 50 --rate 200 --duration 20" + st);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_EQ(listener.wait(std::chrono::seconds(20)), 0) << listener.output();
    capture.stop();
    // The payload reached the subscriber in both runs...
    EXPECT_NE(listener.output().find("marker=50"), std::string::npos) << listener.output();
    EXPECT_NE(r.output.find("published=50 matched=1"), std::string::npos) << r.output;
    std::printf("%s: %zu datagrams, %zu bytes of UDP payload on the domain's ports; known payload found %zu times; "
                "'rt/omni/reference' found %zu times; 'enclave=' %zu times\n",
                secure ? "secured" : "unsecured", capture.datagrams(), capture.bytes(), capture.markers(),
                capture.count("rt/omni/reference"), capture.count("enclave="));
    ASSERT_GT(capture.datagrams(), 20u);
    // ...but the wire carries it in clear only without security.
    if (secure) EXPECT_EQ(capture.markers(), 0u);
    else EXPECT_GE(capture.markers(), 50u);
    // Participant announcements stay in clear, secured too, and name the enclave (USER_DATA).
    EXPECT_GT(capture.count(secure ? "enclave=/probe/talker;" : "enclave=/;"), 0u);
  }
}

// Shared memory under DDS Security: two secured processes on one host with the shared-memory
// profile (fastdds_loopback.xml) exchange their samples over it: no datagram reaches a
// user-data port on lo while all 50 samples arrive; with the UDP-only profile the same
// secured pair sends them there (the capture sees user traffic when there is some). No
// process says its shared-memory locator is unusable.
TEST(Security, SecuredProcessesOnOneHostExchangeSamplesOverSharedMemory) {
  const std::string dir = fresh_dir("secured_shm");
  const std::string ks = make_keystore(dir);
  const std::string topics = " --topic rt/omni/reference:omni_msgs/msg/Reference";
  for (const bool shm : {true, false}) {
    SCOPED_TRACE(shm ? "shared memory profile" : "UDP profile");
    const std::string profile_env = env(shm ? OMNI_LOOPBACK_PROFILE : OMNI_UDP_LOOPBACK_PROFILE);
    LoopbackCapture capture(claim_domain());
    ASSERT_TRUE(capture.ok()) << "cannot open an AF_PACKET socket on lo (needs root or CAP_NET_RAW): " << std::strerror(errno);
    Child listener(profile_env + kProbe + " listen --expect 50 --duration 20" + topics + " --keystore " + ks +
                       " --enclave /probe/listener",
                   dir + "/listener.txt");
    ASSERT_TRUE(listener.wait_for_output("ready", std::chrono::seconds(10))) << listener.output();
    const auto r = run_command(profile_env + kProbe + " talk --count 50 --rate 200 --duration 20 --keystore " + ks +
                               " --enclave /probe/talker");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_EQ(listener.wait(std::chrono::seconds(20)), 0) << listener.output();
    capture.stop();
    EXPECT_NE(listener.output().find("marker=50"), std::string::npos) << listener.output();
    std::printf("secured, %s: %zu datagrams on the domain's ports, %zu to user-data ports\n", shm ? "shared memory" : "UDP",
                capture.datagrams(), capture.user_unicast_datagrams());
    ASSERT_GT(capture.datagrams(), 0u);  // discovery and authentication: over UDP either way
    if (shm) EXPECT_EQ(capture.user_unicast_datagrams(), 0u);
    else EXPECT_GE(capture.user_unicast_datagrams(), 50u);
    for (const std::string& out : {listener.output(), r.output})
      EXPECT_EQ(out.find("reach it over UDP"), std::string::npos) << out;
  }
}

TEST(Security, ExpiredWronglySignedOrMissingFilesAreRefusedClearly) {
  const std::string dir = fresh_dir("bad_certs");
  const std::string ks = make_keystore(dir);
  const std::string enc = ks + "/enclaves/omni/controller";
  const std::string logs = dir + "/logs";
  run_command("mkdir -p " + logs);
  const auto launch_refused = [&](const std::string& what) {
    const auto r = run_command(env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --secure " + ks +
                               " --log-dir " + logs + " --verbose");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("process 'controller' needs enclave /omni/controller"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("started"), std::string::npos) << "something started:\n" << r.output;
    EXPECT_FALSE(exists(logs + "/omni.log"));
  };
  const auto context_refused = [&](const std::string& what) {
    const auto r = run_command(env() + kProbe + " listen --duration 1 --keystore " + ks + " --enclave /omni/controller");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  };
  run_command("cp -a " + enc + " " + dir + "/controller.good");
  const auto restore = [&] { run_command("rm -rf " + enc + " && cp -a " + dir + "/controller.good " + enc); };

  // Expired: the same key and subject, re-signed by the keystore's CA, valid until yesterday.
  auto r = run_command("cd " + enc + " && openssl req -new -key key.pem -subj '/CN=\\/omni\\/controller' -out r.csr && "
                       "openssl x509 -req -in r.csr -CA " + ks + "/public/ca.cert.pem -CAkey " + ks +
                       "/private/ca.key.pem -set_serial 99 -days -1 -out cert.pem && rm r.csr");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(kOmni + " security check " + ks + " /omni/controller");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(enc + "/cert.pem: identity certificate expired on "), std::string::npos) << r.output;
  launch_refused(enc + "/cert.pem: identity certificate expired on ");
  context_refused(enc + "/cert.pem: identity certificate expired on ");
  restore();

  // Wrongly signed: an identity for the same name from another keystore's CA.
  const std::string other = dir + "/other";
  ASSERT_EQ(run_command(kOmni + " security create-keystore " + other).exit_code, 0);
  ASSERT_EQ(run_command(kOmni + " security create-enclave " + other + " /omni/controller").exit_code, 0);
  run_command("cp " + other + "/enclaves/omni/controller/cert.pem " + other + "/enclaves/omni/controller/key.pem " + enc);
  launch_refused(enc + "/cert.pem: identity certificate (subject CN=/omni/controller, issuer CN=omni_rbf_keystore_CA) "
                 "is not signed by the CA " + ks + "/enclaves/omni/controller/identity_ca.cert.pem");
  context_refused("is not signed by the CA");
  restore();

  // Permissions changed after signing (wheel_command given to ... the same file, edited).
  r = run_command("sed -i 's|<topic>rt/omni/controller_status</topic>|<topic>rt/omni/measured_pose</topic>|' " + enc +
                  "/permissions.p7s");
  ASSERT_EQ(r.exit_code, 0);
  launch_refused(enc + "/permissions.p7s: the permissions document is not signed by the permissions CA");
  restore();

  // Missing: the enclave was never created.
  run_command("rm -rf " + enc);
  launch_refused(enc + "/identity_ca.cert.pem does not exist (create the enclave with: omni security create-enclave " + ks +
                 " /omni/controller)");
  context_refused("does not exist");
}

// The ROS 2 services of each node (docs/ros2-services.md): its enclave may take requests on
// rq/<ns>/<node>/* and answer on rr/<ns>/<node>/*, for its own node only; a secured graph
// creates every service under the permissions Fast DDS enforces (no "not available" warning).
TEST(Security, ServiceTopicsArePermittedOnlyToTheirOwnNode) {
  const std::string dir = fresh_dir("services");
  const std::string ks = make_keystore(dir);
  const auto section = [](const std::string& xml, const std::string& tag) {
    const auto a = xml.find("<" + tag + ">"), b = xml.find("</" + tag + ">");
    return a == std::string::npos ? std::string() : xml.substr(a, b - a);
  };
  const std::string controller = slurp(ks + "/enclaves/omni/controller/permissions.xml");
  EXPECT_NE(section(controller, "subscribe").find("<topic>rq/omni/controller/*</topic>"), std::string::npos) << controller;
  EXPECT_NE(section(controller, "publish").find("<topic>rr/omni/controller/*</topic>"), std::string::npos) << controller;
  EXPECT_NE(section(controller, "publish").find("<topic>rt/omni/controller/transition_event</topic>"), std::string::npos);
  EXPECT_NE(section(controller, "publish").find("<topic>rt/parameter_events</topic>"), std::string::npos);
  EXPECT_EQ(controller.find("rq/omni/plant"), std::string::npos) << controller;
  const std::string plant = slurp(ks + "/enclaves/omni/plant/permissions.xml");
  EXPECT_NE(section(plant, "subscribe").find("<topic>rq/omni/plant/*</topic>"), std::string::npos) << plant;
  EXPECT_EQ(plant.find("rq/omni/controller"), std::string::npos) << plant;
  EXPECT_EQ(plant.find("rr/omni/controller"), std::string::npos) << plant;
  const std::string monitor = slurp(ks + "/enclaves/omni/monitor/permissions.xml");
  EXPECT_EQ(monitor.find("rr/"), std::string::npos) << monitor;
  run_command("mkdir -p " + dir + "/secure");
  const auto r = run_command(env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --secure " + ks +
                             " --log-dir " + dir + "/secure");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("services not available"), std::string::npos) << r.output;
}

// Service requests (#27) under DDS Security: an enclave granted the controller's services
// (`omni security create-enclave --call controller`) sets a gain and reads it back. Refused,
// with no reply and nothing changed: the same enclave name from a rogue keystore (its own
// CA), and a valid identity of the graph's keystore with permissions signed by the rogue
// permissions CA (a stolen certificate with self-written grants), which the controller names
// and counts. A valid identity without the grant (the monitor's) cannot even create the
// request writer.
TEST(Security, ServiceRequestsOnlyFromCallersThePermissionsAllow) {
  const std::string dir = fresh_dir("service_callers");
  const std::string ks = make_keystore(dir);
  const std::string rogue = dir + "/rogue", mixed = dir + "/mixed";
  for (const std::string& cmd : {" security create-enclave " + ks + " /omni/operator --call controller",
                                 " security create-keystore " + rogue,
                                 " security create-enclave " + rogue + " /omni/operator --call controller"}) {
    const auto r = run_command(kOmni + cmd);
    ASSERT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
  }
  const std::string op = "/enclaves/omni/operator";
  auto r = run_command("mkdir -p " + mixed + op + " && cp " + ks + op + "/cert.pem " + ks + op + "/key.pem " + ks + op +
                       "/identity_ca.cert.pem " + mixed + op + " && cp " + rogue + op + "/permissions.xml " + rogue + op +
                       "/permissions.p7s " + rogue + op + "/permissions_ca.cert.pem " + rogue + op + "/governance.p7s " +
                       mixed + op);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string operator_xml = slurp(ks + op + "/permissions.xml");
  EXPECT_NE(operator_xml.find("<topic>rq/omni/controller/*</topic>"), std::string::npos) << operator_xml;
  EXPECT_NE(operator_xml.find("<topic>rr/omni/controller/*</topic>"), std::string::npos) << operator_xml;
  EXPECT_EQ(operator_xml.find("rt/omni/wheel_command"), std::string::npos) << operator_xml;
  // The controller alone, secured: it serves its services while it waits for its inputs.
  run_command("mkdir -p " + dir + "/run");
  Child controller("ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=" + ks +
                       " ROS_SECURITY_ENCLAVE_OVERRIDE=/omni/controller " + env() + kOmni + " container --params " +
                       kPaper + " --component controller --log-dir " + dir + "/run",
                   dir + "/controller.txt");
  const std::string call = " call --service /omni/controller --set rbf.eta=";
  // The refused callers first: nothing they send may reach the controller.
  for (const std::string& refused : {rogue, mixed}) {
    const auto c = run_command(env() + kProbe + call + "99,99,99 --duration 8 --keystore " + refused +
                               " --enclave /omni/operator");
    EXPECT_EQ(c.exit_code, 0) << refused << "\n" << c.output;
    EXPECT_NE(c.output.find("set: no reply"), std::string::npos) << refused << "\n" << c.output;
  }
  const auto allowed = run_command(env() + kProbe + call + "60,60,70 --duration 15 --keystore " + ks +
                                   " --enclave /omni/operator");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("set: successful=1"), std::string::npos) << allowed.output;
  // Read back: the allowed caller's value, never the refused ones' 99.
  EXPECT_NE(allowed.output.find("get: rbf.eta=[60.000000, 60.000000, 70.000000]"), std::string::npos) << allowed.output;
  const auto monitor = run_command(env() + kProbe + call + "1,1,1 --duration 3 --keystore " + ks + " --enclave /omni/monitor");
  EXPECT_EQ(monitor.exit_code, 3) << monitor.output;
  EXPECT_NE(monitor.output.find("cannot create the endpoints of /omni/controller/set_parameters"), std::string::npos)
      << monitor.output;
  EXPECT_NE(monitor.output.find("(DDS Security: enclave /omni/monitor is not permitted this topic"), std::string::npos)
      << monitor.output;
  controller.signal(SIGINT);
  EXPECT_EQ(controller.wait(std::chrono::seconds(15)), 130) << controller.output();  // stopped by SIGINT
  const std::string out = controller.output();
  EXPECT_NE(out.find("omni::core: DDS Security refused participant"), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("DDS Security refused ([0-9]+) participant\\(s\\)"))) << out;
  EXPECT_GE(std::stoi(m[1]), 1) << out;
  EXPECT_EQ(out.find("[99"), std::string::npos) << "a refused caller's value reached the controller:\n" << out;
}
