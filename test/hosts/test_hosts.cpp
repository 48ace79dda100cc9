// Several hosts (issue #10): the paper scenario spread over three "hosts" -- Linux network
// namespaces made here, each joined by a veth pair to a bridge in a namespace of its own --
// that discover each other through two Fast DDS Discovery Servers (`fastdds discovery`,
// ROS_DISCOVERY_SERVER), never by multicast:
//
//   h1 10.77.0.11: trajectory + controller    s1 10.77.0.1: discovery server id 0 (primary)
//   h2 10.77.0.12: observer                   s2 10.77.0.2: discovery server id 1
//   h3 10.77.0.13: plant                      br: the bridge (no address)
//
//   * without any server running, the graph does not start (no multicast discovery), even
//     though the links carry multicast (a 224.0.0.0/4 route in every host);
//   * with both servers, SIGKILL of the primary mid-run (the controller's log half written):
//     the run completes through the second, with the direct runner's log byte for byte, and
//     thousands of packets went over every host's veth;
//   * with only the second server up from the start, discovery goes through it alone.
//
// Every namespace (and so every veth) is removed on every exit path (RAII), and the
// namespaces of an earlier run of this test that was killed outright are removed first.
// Skips only when network namespaces are not permitted (not root).
#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <dirent.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/domain.hpp"
#include "../support/run_command.hpp"

using omni::test::claim_domain;
using omni::test::run_command;
using Clock = std::chrono::steady_clock;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";
const std::string kProfile = kSrc + "/config/fastdds_hosts.xml";
const std::string kLaunch = kSrc + "/bringup/paper_hosts.yaml";
const std::string kPrefix = "omni-hosts-";  // + <pid>-<role>
const std::string kServers = "10.77.0.1:11811;10.77.0.2:11812";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

long file_size(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A process of the test (through /bin/sh, output to a file), in its own process group, killed
// with its group when the test ends in any way -- also when the test process itself dies
// (PR_SET_PDEATHSIG), so that no launcher or server outlives a crashed test.
class Proc {
 public:
  Proc(const std::string& command, const std::string& output) : output_(output) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      ::setpgid(0, 0);
      const std::string full = "exec " + command + " > '" + output + "' 2>&1";
      ::execl("/bin/sh", "sh", "-c", full.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);
  }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;
  ~Proc() { kill_group(SIGKILL); }
  void kill_group(int sig) {
    if (!running_) return;
    ::kill(-pid_, sig);
    if (sig == SIGKILL) wait(std::chrono::seconds(10));
  }
  void signal(int sig) const { ::kill(pid_, sig); }
  bool running() {
    poll();
    return running_;
  }
  // The exit code (128 + signal), or -1 if still running after `timeout`.
  int wait(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (running() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return running_ ? -1 : code_;
  }
  std::string output() const { return slurp(output_); }

 private:
  void poll() {
    if (!running_) return;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      running_ = false;
      code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
  }
  pid_t pid_ = -1;
  bool running_ = true;
  int code_ = -1;
  std::string output_;
};

struct Counters {
  long rx = 0, tx = 0;  // packets
};

// Removes namespace `ns`: first every process still inside it (only ever ours: the names
// carry this test's prefix and pid), then the namespace, which takes its veth end along
// (and the peer end with it).
void remove_netns(const std::string& ns) {
  run_command("for p in $(ip netns pids " + ns + " 2>/dev/null); do kill -9 $p; done; ip netns del " + ns);
}

// Namespaces left by a run of this test that was killed outright (its pid is gone).
void remove_stale_namespaces() {
  DIR* dir = ::opendir("/run/netns");
  if (dir == nullptr) return;
  std::vector<std::string> stale;
  while (dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    if (name.rfind(kPrefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + kPrefix.size(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(name);
  }
  ::closedir(dir);
  for (const auto& ns : stale) remove_netns(ns);
}

// The test's network: one namespace per host and server, each with a veth `veth0`
// (10.77.0.x/24) whose peer is a port of bridge br0 in namespace <prefix>br.
class Network {
 public:
  struct Node {
    std::string role, address;
  };
  static const std::vector<Node>& nodes() {
    static const std::vector<Node> n = {{"h1", "10.77.0.11"}, {"h2", "10.77.0.12"}, {"h3", "10.77.0.13"},
                                        {"s1", "10.77.0.1"},  {"s2", "10.77.0.2"}};
    return n;
  }
  Network() : prefix_(kPrefix + std::to_string(::getpid()) + "-") {}
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  ~Network() {
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) remove_netns(*it);
  }
  std::string ns(const std::string& role) const { return prefix_ + role; }

  // Returns "" on success, else the failing command and its output; `not_permitted` tells
  // that the very first `ip netns add` was refused for lack of privileges.
  std::string create(bool& not_permitted) {
    not_permitted = false;
    const std::string br = ns("br");
    auto r = run_command("ip netns add " + br);
    if (r.exit_code != 0) {
      not_permitted = r.output.find("Operation not permitted") != std::string::npos ||
                      r.output.find("Permission denied") != std::string::npos;
      return "ip netns add " + br + ": " + r.output;
    }
    created_.push_back(br);
    std::vector<std::string> cmds = {"ip -n " + br + " link add br0 type bridge", "ip -n " + br + " link set br0 up"};
    for (const auto& n : nodes()) {
      const std::string h = ns(n.role);
      r = run_command("ip netns add " + h);
      if (r.exit_code != 0) return "ip netns add " + h + ": " + r.output;
      created_.push_back(h);
      for (const std::string& c :
           {"ip -n " + br + " link add v-" + n.role + " type veth peer name veth0 netns " + h,
            "ip -n " + br + " link set v-" + n.role + " master br0", "ip -n " + br + " link set v-" + n.role + " up",
            // IPv4 only: no IPv6 neighbour/router traffic in the counters.
            "ip netns exec " + h + " sh -c 'echo 1 > /proc/sys/net/ipv6/conf/all/disable_ipv6; echo 1 > /proc/sys/net/ipv6/conf/veth0/disable_ipv6'",
            "ip -n " + h + " addr add " + n.address + "/24 dev veth0", "ip -n " + h + " link set veth0 up",
            "ip -n " + h + " link set lo up",
            // Multicast could go over the links: so that only the client mode keeps it off.
            "ip -n " + h + " route add 224.0.0.0/4 dev veth0"})
        cmds.push_back(c);
    }
    for (const auto& c : cmds) {
      r = run_command(c);
      if (r.exit_code != 0) return c + ": " + r.output;
    }
    // Ready when every bridge port forwards.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    for (;;) {
      r = run_command("bridge -n " + br + " link show");
      size_t forwarding = 0;
      for (size_t at = 0; (at = r.output.find("state forwarding", at)) != std::string::npos; ++at) ++forwarding;
      if (forwarding == nodes().size()) return "";
      if (std::chrono::steady_clock::now() > deadline) return "bridge ports not forwarding: " + r.output;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // Packet counters of a namespace's veth0 (/sys/class/net/veth0/statistics seen from inside).
  Counters counters(const std::string& role) const {
    const auto r = run_command("ip netns exec " + ns(role) +
                               " sh -c 'cd /sys/class/net/veth0/statistics && cat rx_packets tx_packets'");
    Counters c;
    std::istringstream in(r.output);
    if (!(in >> c.rx >> c.tx)) c.rx = c.tx = -1;
    return c;
  }
  std::map<std::string, Counters> all_counters() const {
    std::map<std::string, Counters> m;
    for (const auto& n : nodes()) m[n.role] = counters(n.role);
    return m;
  }
  // Whether a UDP socket is bound to `port` inside the namespace.
  bool listening(const std::string& role, int port) const {
    const auto r = run_command("ip netns exec " + ns(role) + " ss -Hlun sport = :" + std::to_string(port));
    return r.exit_code == 0 && r.output.find(":" + std::to_string(port)) != std::string::npos;
  }

 private:
  std::string prefix_;
  std::vector<std::string> created_;
};

// A raw capture of every frame that enters the bridge from a host or server (AF_PACKET in
// the bridge's namespace, on its ports): counts UDP datagrams, and RTPS datagrams sent to a
// multicast group (SIMPLE discovery's 239.255.0.1). veth devices keep no multicast counter.
class BridgeCapture {
 public:
  explicit BridgeCapture(const std::string& netns) {
    const int self = ::open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
    const int target = ::open(("/run/netns/" + netns).c_str(), O_RDONLY | O_CLOEXEC);
    if (self >= 0 && target >= 0 && ::setns(target, CLONE_NEWNET) == 0) {  // this thread only
      fd_ = ::socket(AF_PACKET, SOCK_RAW | SOCK_CLOEXEC, htons(ETH_P_ALL));  // every interface there
      bridge_ = static_cast<int>(::if_nametoindex("br0"));
      if (::setns(self, CLONE_NEWNET) != 0) std::abort();  // never stay in the wrong namespace
    }
    if (self >= 0) ::close(self);
    if (target >= 0) ::close(target);
    if (fd_ < 0) return;
    int size = 16 << 20;  // past net.core.rmem_max (we are root): no frame dropped under load
    if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) != 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    thread_ = std::thread([this] { run(); });
  }
  BridgeCapture(const BridgeCapture&) = delete;
  BridgeCapture& operator=(const BridgeCapture&) = delete;
  ~BridgeCapture() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0 && bridge_ > 0; }
  long udp() const { return udp_; }
  long multicast_rtps() const { return multicast_rtps_; }

 private:
  void run() {
    std::vector<uint8_t> buf(1 << 16);
    while (!stop_) {
      pollfd pfd{fd_, POLLIN, 0};
      if (::poll(&pfd, 1, 50) != 1) continue;
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      // Each frame once: as it enters a port from its sender (not flooded copies, not br0).
      if (n < 14 + 20 + 8 || from.sll_pkttype == PACKET_OUTGOING || from.sll_ifindex == bridge_) continue;
      const uint8_t* f = buf.data();
      if (f[12] != 0x08 || f[13] != 0x00) continue;  // IPv4
      const size_t ihl = static_cast<size_t>(f[14] & 0x0f) * 4;
      if (f[14 + 9] != 17 || static_cast<size_t>(n) < 14 + ihl + 8) continue;  // UDP
      ++udp_;
      const uint8_t* payload = f + 14 + ihl + 8;
      const bool rtps = static_cast<size_t>(n) >= 14 + ihl + 8 + 4 && std::memcmp(payload, "RTPS", 4) == 0;
      if (rtps && (f[14 + 16] & 0xf0) == 0xe0) ++multicast_rtps_;
    }
  }
  int fd_ = -1, bridge_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<long> udp_{0}, multicast_rtps_{0};
  std::thread thread_;
};

class SeveralHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "omni_hosts_" + std::to_string(::getpid());
    run_command("rm -rf '" + dir_ + "' && mkdir -p '" + dir_ + "'");
    remove_stale_namespaces();
    bool not_permitted = false;
    const std::string error = net_.create(not_permitted);
    if (not_permitted)
      GTEST_SKIP() << "network namespaces are not permitted here (needs root / CAP_SYS_ADMIN): " << error;
    ASSERT_EQ(error, "") << "cannot build the test network";
    capture_ = std::make_unique<BridgeCapture>(net_.ns("br"));
    ASSERT_TRUE(capture_->ok()) << "cannot capture on the bridge (AF_PACKET): " << std::strerror(errno);
  }

  std::unique_ptr<Proc> start_server(const std::string& role, int id, const std::string& address, int port) {
    // /usr/bin/python3: `fastdds` is a Python script (it runs fast-discovery-server as its child,
    // in the same process group, so killing the group kills the server).
    auto p = std::make_unique<Proc>("ip netns exec " + net_.ns(role) + " /usr/bin/python3 /usr/bin/fastdds discovery -i " +
                                        std::to_string(id) + " -l " + address + " -p " + std::to_string(port),
                                    dir_ + "/" + role + ".out");
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (!net_.listening(role, port) && Clock::now() < deadline && p->running())
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(net_.listening(role, port)) << role << " server did not start: " << p->output();
    return p;
  }

  // `omni launch bringup/paper_hosts.yaml` with each host in its namespace, logs into `log_dir`.
  std::unique_ptr<Proc> start_launch(const std::string& name, double max_speed, const std::string& servers = kServers) {
    const std::string log_dir = dir_ + "/" + name;
    run_command("mkdir -p '" + log_dir + "'");
    return std::make_unique<Proc>(
        "env ROS_DOMAIN_ID=" + std::to_string(claim_domain()) + " " + kOmni + " launch " + kLaunch + " --profile " +
            kProfile + " --arg controller=intelligent --arg h1=" + net_.ns("h1") + " --arg h2=" + net_.ns("h2") +
            " --arg h3=" + net_.ns("h3") + " --arg 'discovery_server=" + servers + "' --arg max_speed=" +
            std::to_string(max_speed) + " --log-dir '" + log_dir + "' --verbose",
        dir_ + "/" + name + ".out");
  }

  std::string direct_log() {
    const auto r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --controller intelligent --log " + dir_ +
                               "/direct.log");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return slurp(dir_ + "/direct.log");
  }

  void expect_same_log(const std::string& direct, const std::string& name) {
    const std::string log = dir_ + "/" + name + "/omni.log";
    EXPECT_TRUE(slurp(log) == direct) << log << " differs from the direct runner's log: "
                                      << run_command("cmp " + dir_ + "/direct.log " + log).output;
  }

  Network net_;  // declared first: destroyed after every process of the test
  std::unique_ptr<BridgeCapture> capture_;
  std::string dir_;
};

TEST_F(SeveralHosts, PaperScenarioOverThreeHostsSurvivesThePrimaryDiscoveryServer) {
  const std::string direct = direct_log();
  ASSERT_GT(direct.size(), 100000u);

  // 0. Control: without ROS_DISCOVERY_SERVER (empty), Fast DDS's SIMPLE discovery finds the
  //    other hosts by multicast over these links -- so they would carry it.
  {
    const long m0 = capture_->multicast_rtps(), u0 = capture_->udp();
    const auto t0 = Clock::now();
    auto launch = start_launch("multicast", 0.0, "");
    ASSERT_EQ(launch->wait(std::chrono::seconds(40)), 0) << launch->output();
    // The launch's start barrier (its processes share /omni) completes across the links.
    EXPECT_NE(launch->output().find("start barrier released"), std::string::npos) << launch->output();
    EXPECT_EQ(launch->output().find("starting anyway"), std::string::npos) << launch->output();
    const double took = seconds_since(t0);
    expect_same_log(direct, "multicast");
    const long m = capture_->multicast_rtps() - m0;
    std::printf("multicast control (no ROS_DISCOVERY_SERVER): the run took %.2f s; %ld UDP datagrams into the bridge, "
                "%ld of them RTPS to a multicast group\n",
                took, capture_->udp() - u0, m);
    EXPECT_GT(m, 0) << "SIMPLE discovery sent no multicast: the control shows nothing";
  }

  // 1. No server running: every participant is a client of the listed servers and finds
  //    nobody else -- no multicast discovery, though the links carry it.
  {
    const auto before = net_.all_counters();
    const long m0 = capture_->multicast_rtps();
    auto launch = start_launch("no_server", 0.0);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const long partial = file_size(dir_ + "/no_server/omni.log.tmp");
    EXPECT_TRUE(launch->running()) << launch->output();
    EXPECT_LT(file_size(dir_ + "/no_server/omni.log"), 0) << "the graph ran without a discovery server";
    EXPECT_LE(partial, 0) << "the controller logged steps without a discovery server";
    const auto after = net_.all_counters();
    for (const char* h : {"h1", "h2", "h3"}) {
      const long packets = after.at(h).rx - before.at(h).rx + after.at(h).tx - before.at(h).tx;
      std::printf("no server, 3 s: %s veth0 %ld packets\n", h, packets);
      EXPECT_LT(packets, 600) << h << ": more than discovery attempts went over the link without a server";
    }
    EXPECT_EQ(capture_->multicast_rtps() - m0, 0) << "RTPS multicast was sent with ROS_DISCOVERY_SERVER set";
    launch->signal(SIGTERM);
    EXPECT_NE(launch->wait(std::chrono::seconds(15)), -1) << "the launch did not stop on SIGTERM";
    // Discovery-server clients do not wait for peers at the start barrier (they could not
    // know them before their endpoints exist).
    EXPECT_EQ(launch->output().find("starting anyway"), std::string::npos) << launch->output();
  }

  // 2. Both servers; the primary is SIGKILLed once the controller's log is partly written.
  {
    auto s1 = start_server("s1", 0, "10.77.0.1", 11811);
    auto s2 = start_server("s2", 1, "10.77.0.2", 11812);
    ASSERT_TRUE(net_.listening("s1", 11811) && net_.listening("s2", 11812));
    const auto before = net_.all_counters();
    const long m0 = capture_->multicast_rtps(), u0 = capture_->udp();
    const auto t0 = Clock::now();
    // Paced at 20 sim seconds per wall second (the log does not depend on pacing), so the
    // kill lands well inside the 60 s scenario.
    auto launch = start_launch("redundant", 20.0);
    const std::string tmp = dir_ + "/redundant/omni.log.tmp", done = dir_ + "/redundant/omni.log";
    // The controller writes its log in 64 KiB blocks: the first one is about step 90 of 600.
    while (file_size(tmp) <= 0 && file_size(done) < 0 && launch->running() && seconds_since(t0) < 30)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const long written_at_kill = file_size(tmp);
    const bool finished_at_kill = file_size(done) >= 0;
    s1->kill_group(SIGKILL);
    const auto t_kill = Clock::now();
    const double kill_after = std::chrono::duration<double>(t_kill - t0).count();
    ASSERT_GT(written_at_kill, 0) << "the run never started: " << launch->output();
    ASSERT_FALSE(finished_at_kill) << "the run was over before the primary server was killed";
    EXPECT_FALSE(net_.listening("s1", 11811)) << "the primary discovery server still runs";
    const auto s1_counters = net_.counters("s1");

    const int code = launch->wait(std::chrono::seconds(40));
    const double total = seconds_since(t0), after_kill = seconds_since(t_kill);
    ASSERT_EQ(code, 0) << launch->output();
    EXPECT_EQ(launch->output().find("starting anyway"), std::string::npos) << launch->output();
    expect_same_log(direct, "redundant");
    const auto after = net_.all_counters();
    std::printf("primary server killed %.2f s into the run, the log %ld of %zu bytes written; the run completed "
                "%.2f s later (%.2f s in all)\n",
                kill_after, written_at_kill, direct.size(), after_kill, total);
    for (const char* h : {"h1", "h2", "h3"}) {
      const long rx = after.at(h).rx - before.at(h).rx, tx = after.at(h).tx - before.at(h).tx;
      std::printf("redundant run: %s veth0 rx %ld tx %ld packets\n", h, rx, tx);
      // 600 lockstep periods, each of which crosses every host's link at least once each way.
      EXPECT_GE(rx, 600) << h;
      EXPECT_GE(tx, 600) << h;
    }
    std::printf("redundant run: s1 veth0 rx %ld tx %ld packets until killed, s2 veth0 rx %ld tx %ld\n",
                s1_counters.rx - before.at("s1").rx, s1_counters.tx - before.at("s1").tx,
                after.at("s2").rx - before.at("s2").rx, after.at("s2").tx - before.at("s2").tx);
    EXPECT_GT(s1_counters.rx - before.at("s1").rx, 0) << "no client ever reached the primary server";
    EXPECT_GT(after.at("s2").rx - before.at("s2").rx, 0) << "no client ever reached the second server";
    std::printf("redundant run: %ld UDP datagrams into the bridge\n", capture_->udp() - u0);
    EXPECT_EQ(capture_->multicast_rtps() - m0, 0) << "RTPS multicast was sent with ROS_DISCOVERY_SERVER set";
    RecordProperty("primary_killed_after_s", std::to_string(kill_after));
    RecordProperty("completed_after_kill_s", std::to_string(after_kill));
  }

  // 3. Only the second server, from the start (the primary listed but down): discovery
  //    through it alone.
  {
    for (const auto t = Clock::now(); (net_.listening("s1", 11811) || net_.listening("s2", 11812)) && seconds_since(t) < 5;)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the servers of run 2 are gone
    ASSERT_FALSE(net_.listening("s1", 11811) || net_.listening("s2", 11812));
    auto s2 = start_server("s2", 1, "10.77.0.2", 11812);
    const long m0 = capture_->multicast_rtps(), u0 = capture_->udp();
    const auto t0 = Clock::now();
    auto launch = start_launch("second_only", 0.0);
    const int code = launch->wait(std::chrono::seconds(40));
    ASSERT_EQ(code, 0) << launch->output();
    EXPECT_EQ(launch->output().find("starting anyway"), std::string::npos) << launch->output();
    std::printf("second server only: the run took %.2f s; %ld UDP datagrams into the bridge\n", seconds_since(t0),
                capture_->udp() - u0);
    expect_same_log(direct, "second_only");
    EXPECT_EQ(capture_->multicast_rtps() - m0, 0) << "RTPS multicast was sent with ROS_DISCOVERY_SERVER set";
  }
}

}  // namespace

// The launch-file side, without namespaces: `hosts:` and `host:` validated by --check, and
// --host NAME selecting one host's processes.
namespace {
std::string write_launch(const std::string& name, const std::string& body) {
  const std::string path = ::testing::TempDir() + "omni_hosts_" + std::to_string(::getpid()) + "_" + name + ".yaml";
  std::ofstream(path) << body;
  return path;
}
const std::string kTwoHosts =
    "hosts:\n"
    "  robot: {netns: $(arg ns), env: {ROS_DISCOVERY_SERVER: \"10.77.0.1:11811\"}}\n"
    "  laptop: {}\n"
    "arguments:\n"
    "  ns: {default: \"\"}\n"
    "processes:\n"
    "  - {name: plant, type: component, plugin: plant, host: robot, parameters: [" + kPaper + "]}\n"
    "  - {name: observer, type: component, plugin: observer, host: laptop, parameters: [" + kPaper + "]}\n"
    "  - {name: controller, type: component, plugin: controller, parameters: [" + kPaper + "]}\n";
}  // namespace

TEST(LaunchHosts, CheckListsEachHostsProcessesAndHostSelectsThem) {
  // With a trajectory: without one, nobody would publish the controller's reference.
  const std::string f = write_launch("two", kTwoHosts + "  - {name: trajectory, type: component, plugin: trajectory, parameters: [" +
                                                kPaper + "]}\n");
  auto r = run_command(kOmni + " launch " + f + " --check");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("host laptop (this network namespace): observer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("host robot (this network namespace): plant"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ok (4 processes)"), std::string::npos) << r.output;
  r = run_command(kOmni + " launch " + f + " --check --arg ns=omni-robot --host robot");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("host robot (netns omni-robot): plant"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("observer"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ok (1 processes)"), std::string::npos) << r.output;
}

TEST(LaunchHosts, MistakesNameTheFileTheKeyAndTheAllowedNames) {
  struct Case {
    std::string name, body, args, expect;
  };
  std::string unknown = kTwoHosts;
  unknown.replace(unknown.find("host: laptop"), 12, "host: desk");
  std::string bad_ns = kTwoHosts;
  bad_ns.replace(bad_ns.find("$(arg ns)"), 9, "\"a b\"");
  std::string bad_key = kTwoHosts;
  bad_key.replace(bad_key.find("laptop: {}"), 10, "laptop: {address: 10.0.0.1}");
  const std::vector<Case> cases = {
      {"unknown", unknown, "", "key 'processes[1].host': 'desk' is not a host of this file (hosts: laptop, robot)"},
      {"bad_ns", bad_ns, "", "key 'hosts.robot.netns': 'a b' is neither an `ip netns` name"},
      {"bad_key", bad_key, "", "key 'hosts.laptop.address': line 3: unknown key (allowed: env, netns)"},
      {"no_hosts", "processes:\n  - {name: p, type: component, plugin: plant, host: h1, parameters: [" + kPaper + "]}\n", "",
       "key 'processes[0].host': 'h1' is not a host of this file (hosts: none: the file has no 'hosts:')"},
      {"select_unknown", kTwoHosts, " --host desk", "key 'hosts': --host desk is not a host of this file (hosts: laptop, robot)"},
  };
  for (const auto& c : cases) {
    const std::string f = write_launch(c.name, c.body);
    const auto r = run_command(kOmni + " launch " + f + " --check" + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(f + ": " + c.expect), std::string::npos) << c.name << ": " << r.output;
  }
  // A host nobody runs on, and a namespace that does not exist: refused before anything starts.
  const std::string f = write_launch("empty_host", kTwoHosts + "  - {name: trajectory, type: component, plugin: trajectory, parameters: [" + kPaper + "]}\n");
  auto r = run_command(kOmni + " launch " + write_launch("idle", "hosts: {idle: {}, robot: {}}\nprocesses:\n  - {name: p, type: component, plugin: plant, host: robot, parameters: [" + kPaper + "]}\n") + " --check --host idle");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--host idle: no process has 'host: idle'"), std::string::npos) << r.output;
  const std::string missing = "omni-hosts-missing-" + std::to_string(::getpid());
  r = run_command(kOmni + " launch " + f + " --arg ns=" + missing + " --host robot");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("key 'hosts.robot.netns': process 'plant': cannot open network namespace /run/netns/" + missing +
                          ": No such file or directory (create it with: ip netns add " + missing + ")"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("started"), std::string::npos) << r.output;
}
