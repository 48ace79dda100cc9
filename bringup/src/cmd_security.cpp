// omni security: keystores and enclaves for DDS Security, laid out like ROS 2's
// (`ros2 security create-keystore` / `create-enclave`, SROS2), made with Debian's openssl.
//
//   DIR/public/ca.cert.pem (+ identity_ca / permissions_ca links)   the keystore's CA
//   DIR/private/ca.key.pem (+ links)                                its key (ECDSA P-256)
//   DIR/enclaves/governance.xml, governance.p7s                     signed governance
//   DIR/enclaves/<enclave>/cert.pem, key.pem                        the enclave's identity
//   DIR/enclaves/<enclave>/permissions.xml, permissions.p7s         what it may publish/subscribe
//   DIR/enclaves/<enclave>/{identity_ca,permissions_ca}.cert.pem, governance.p7s (links)
//
// Unlike `ros2 security create-enclave` (which grants everything until a policy is
// given), an enclave here gets exactly the DDS topics its components publish and
// subscribe, from the table below (kept with the components' create_publisher /
// create_subscription calls; the secured graph tests fail if it misses one).
#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <ctime>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/launch.hpp"
#include "omni/core/component.hpp"
#include "omni/core/security.hpp"
#include "omni/core/transport.hpp"

namespace omni::cli {
namespace {

namespace sec = core::security;

// What each component publishes and subscribes (ROS names, relative ones in its
// namespace). The clock topic is /clock or, with clock_topic: clock, <ns>/clock. Every
// component also publishes /diagnostics and its container subscribes to
// <ns>/<node>/lifecycle for it (add_component()).
struct Topics {
  std::vector<std::string> publish, subscribe;
};
const std::map<std::string, Topics>& component_topics() {
  static const std::map<std::string, Topics> t = {
      {"trajectory", {{"reference"}, {"/clock", "clock"}}},
      {"plant", {{"measured_pose", "ground_truth", "/clock", "clock"}, {"wheel_command", "cmd_vel"}}},
      {"observer", {{"state_estimate"}, {"ground_truth", "measured_pose"}}},
      {"controller", {{"wheel_command", "controller_status"}, {"reference", "state_estimate", "hardware_status"}}},
      {"robot_bridge", {{"measured_pose", "hardware_status", "/clock", "clock"}, {"wheel_command", "estop", "reset_fault"}}},
      {"ros_adapter", {{"odom", "/tf", "reference_path"}, {"state_estimate", "reference"}}},
  };
  return t;
}

constexpr const char* kGraphTopic = "ros_discovery_info";  // ROS 2 graph presence (no rt/ prefix)

struct Grant {
  std::set<std::string> publish, subscribe;  // DDS topic names / expressions
};

std::string dds_name(const std::string& ns, const std::string& topic) {
  if (topic == kGraphTopic || topic.rfind("rt/", 0) == 0) return topic;  // already a DDS name
  return core::dds_topic_name(ns, topic);
}

void add_component(Grant& g, const std::string& plugin, const std::string& ns, const std::string& node = "") {
  const core::ComponentInfo* info = core::find_component(plugin);
  if (info == nullptr) throw std::invalid_argument("no component plugin '" + plugin + "'");
  const auto it = component_topics().find(plugin);
  if (it == component_topics().end())
    throw std::invalid_argument("no permission table for plugin '" + plugin +
                                "' (bringup/src/cmd_security.cpp); give --publish/--subscribe");
  for (const auto& t : it->second.publish) g.publish.insert(dds_name(ns, t));
  for (const auto& t : it->second.subscribe) g.subscribe.insert(dds_name(ns, t));
  g.publish.insert(dds_name(ns, "/diagnostics"));
  const std::string node_name = node.empty() ? info->default_node_name : node;
  g.subscribe.insert(dds_name(ns, node_name + "/lifecycle"));
  // Its node's ROS 2 services (node_services.hpp): requests in, replies out, on its own
  // service names only; its transition events and the parameter events.
  const std::string node_path = (ns == "/" || ns.empty() ? std::string() : ns) + "/" + node_name;
  g.subscribe.insert("rq" + node_path + "/*");
  g.publish.insert("rr" + node_path + "/*");
  g.publish.insert("rt" + node_path + "/transition_event");
  g.publish.insert("rt/parameter_events");
  g.publish.insert(kGraphTopic);
  g.subscribe.insert(kGraphTopic);
}

// A client of node NODE's ROS 2 services (omni-param, omni-lifecycle, a user's script):
// requests out, replies in, and the parameter events. NODE is relative to the namespace
// (controller: /<ns>/controller), absolute (/omni/controller), or * for every node of <ns>.
void add_service_client(Grant& g, const std::string& ns, const std::string& node) {
  if (node.empty() || node.find_first_of(" \t") != std::string::npos)
    throw std::invalid_argument("--call '" + node + "': expected a node name, /<ns>/<node>, or *");
  const std::string base = ns == "/" || ns.empty() ? std::string() : ns;
  const std::string path = node.front() == '/' ? node : base + "/" + node;
  g.publish.insert("rq" + path + "/*");
  g.subscribe.insert("rr" + path + "/*");
  g.subscribe.insert("rt/parameter_events");
  g.publish.insert(kGraphTopic);
  g.subscribe.insert(kGraphTopic);
}

void add_monitor(Grant& g, const std::string& ns) {
  g.subscribe.insert(ns == "/" || ns.empty() ? "rt/*" : "rt" + ns + "/*");
  g.subscribe.insert("rt/clock");
  g.subscribe.insert("rt/tf");
  g.subscribe.insert("rt/diagnostics");
  g.subscribe.insert(kGraphTopic);
  g.publish.insert(kGraphTopic);  // appearing in the ROS 2 graph; no robot data
}

// --- running openssl -----------------------------------------------------------

void run_openssl(const std::vector<std::string>& args) {
  std::vector<std::string> cmd = {"openssl"};
  cmd.insert(cmd.end(), args.begin(), args.end());
  int pipefd[2];
  if (::pipe(pipefd) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(pipefd[1], 1);
    ::dup2(pipefd[1], 2);
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    std::vector<char*> argv;
    for (auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execvp("openssl", argv.data());
    std::fprintf(stderr, "cannot run openssl: %s (Debian package openssl)\n", std::strerror(errno));
    ::_exit(127);
  }
  ::close(pipefd[1]);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(pipefd[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<size_t>(n));
  ::close(pipefd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string line;
    for (const auto& a : cmd) line += (line.empty() ? "" : " ") + a;
    throw std::runtime_error("'" + line + "' failed: " + out);
  }
}

// --- files ---------------------------------------------------------------------

bool exists(const std::string& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}

void mkdirs(const std::string& dir) {
  std::string cur;
  for (size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || (dir[i] == '/' && i > 0)) {
      cur = dir.substr(0, i);
      if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
        throw std::runtime_error("cannot create directory " + cur + ": " + std::strerror(errno));
    }
  }
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

void symlink_to(const std::string& target, const std::string& link) {
  ::unlink(link.c_str());
  if (::symlink(target.c_str(), link.c_str()) != 0)
    throw std::runtime_error("cannot create the link " + link + " -> " + target + ": " + std::strerror(errno));
}

std::string iso_utc(std::time_t t) {
  char buf[32];
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

// ROS 2's openssl -subj needs '/' inside a value escaped.
std::string subj_of(const std::string& cn) {
  std::string s = "/CN=";
  for (char c : cn) s += c == '/' ? std::string("\\/") : std::string(1, c);
  return s;
}

std::string serial() {
  std::random_device rd;
  const uint64_t v = (static_cast<uint64_t>(rd()) << 31) ^ rd();
  return std::to_string(v & 0x7fffffffffffffffULL);
}

std::string sign_smime(const std::string& keystore, const std::string& xml, const std::string& p7s) {
  run_openssl({"smime", "-sign", "-text", "-in", xml, "-out", p7s, "-signer", keystore + "/public/permissions_ca.cert.pem",
               "-inkey", keystore + "/private/permissions_ca.key.pem"});
  return p7s;
}

constexpr const char* kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

std::string governance_xml() {
  return std::string(
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<!-- omni security create-keystore: the SROS2 default governance. Only participants\n"
             "     with an identity from this keystore's CA join; discovery, liveliness and every\n"
             "     topic's data and metadata are encrypted (AES-GCM); whole RTPS messages are signed. -->\n"
             "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
             "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
             "  <domain_access_rules>\n"
             "    <domain_rule>\n"
             "      ") +
         kDomains +
         "\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string permissions_xml(const std::string& enclave, const Grant& g, int days) {
  const std::time_t now = std::time(nullptr);
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" + enclave + "\">\n"
      "      <subject_name>CN=" + enclave + "</subject_name>\n"
      "      <validity>\n"
      "        <not_before>" + iso_utc(now - 60) + "</not_before>\n"
      "        <not_after>" + iso_utc(now + static_cast<std::time_t>(days) * 86400) + "</not_after>\n"
      "      </validity>\n"
      "      <allow_rule>\n"
      "        " + kDomains + "\n";
  const auto block = [&x](const char* what, const std::set<std::string>& topics) {
    if (topics.empty()) return;
    x += std::string("        <") + what + ">\n          <topics>\n";
    for (const auto& t : topics) x += "            <topic>" + t + "</topic>\n";
    x += std::string("          </topics>\n        </") + what + ">\n";
  };
  block("publish", g.publish);
  block("subscribe", g.subscribe);
  x += "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x;
}

std::string relative_up(const std::string& enclave) {
  // From DIR/enclaves/<enclave> back to DIR.
  std::string up = "../";  // enclaves/ -> DIR
  if (enclave != "/")
    for (char c : enclave)
      if (c == '/') up += "../";
  return up;
}

bool is_keystore(const std::string& dir) {
  return exists(dir + "/public/ca.cert.pem") && exists(dir + "/private/ca.key.pem") &&
         exists(dir + "/enclaves/governance.p7s");
}

// --- commands ------------------------------------------------------------------

int create_keystore(const std::string& dir) {
  if (is_keystore(dir)) {
    std::printf("%s is already a keystore (its CA is kept)\n", dir.c_str());
    return kExitOk;
  }
  mkdirs(dir + "/public");
  mkdirs(dir + "/private");
  mkdirs(dir + "/enclaves");
  ::chmod((dir + "/private").c_str(), 0700);
  const std::string key = dir + "/private/ca.key.pem", cert = dir + "/public/ca.cert.pem";
  run_openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-pkeyopt",
               "ec_param_enc:named_curve", "-out", key});
  ::chmod(key.c_str(), 0600);
  run_openssl({"req", "-new", "-x509", "-sha256", "-key", key, "-out", cert, "-days", "3650", "-subj", "/CN=omni_rbf_keystore_CA"});
  for (const char* role : {"identity_ca", "permissions_ca"}) {
    symlink_to("ca.cert.pem", dir + "/public/" + role + ".cert.pem");
    symlink_to("ca.key.pem", dir + "/private/" + role + ".key.pem");
  }
  write_file(dir + "/enclaves/governance.xml", governance_xml());
  sign_smime(dir, dir + "/enclaves/governance.xml", dir + "/enclaves/governance.p7s");
  std::printf("created keystore %s (CA %s)\n", dir.c_str(), cert.c_str());
  return kExitOk;
}

void create_enclave(const std::string& ks, const std::string& enclave, const Grant& g, int days) {
  sec::validate_enclave_name(enclave);
  if (!is_keystore(ks))
    throw std::invalid_argument(ks + " is not a keystore (create it with: omni security create-keystore " + ks + ")");
  const std::string dir = ks + "/enclaves" + (enclave == "/" ? "" : enclave);
  mkdirs(dir);
  const std::string up = relative_up(enclave);
  const std::string key = dir + "/key.pem", csr = dir + "/req.csr", cert = dir + "/cert.pem";
  run_openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-pkeyopt",
               "ec_param_enc:named_curve", "-out", key});
  ::chmod(key.c_str(), 0600);
  run_openssl({"req", "-new", "-sha256", "-key", key, "-subj", subj_of(enclave), "-out", csr});
  run_openssl({"x509", "-req", "-sha256", "-in", csr, "-CA", ks + "/public/identity_ca.cert.pem", "-CAkey",
               ks + "/private/identity_ca.key.pem", "-set_serial", serial(), "-days", std::to_string(days), "-out", cert});
  ::unlink(csr.c_str());
  symlink_to(up + "public/identity_ca.cert.pem", dir + "/identity_ca.cert.pem");
  symlink_to(up + "public/permissions_ca.cert.pem", dir + "/permissions_ca.cert.pem");
  symlink_to(up + "enclaves/governance.p7s", dir + "/governance.p7s");
  write_file(dir + "/permissions.xml", permissions_xml(enclave, g, days));
  sign_smime(ks, dir + "/permissions.xml", dir + "/permissions.p7s");
  sec::check_enclave(ks, enclave);  // what every process checks before it joins
  std::printf("created enclave %s: publish %zu, subscribe %zu topics (%s/permissions.xml)\n", enclave.c_str(),
              g.publish.size(), g.subscribe.size(), dir.c_str());
}

std::string parent_of(const std::string& enclave) {
  const auto slash = enclave.rfind('/');
  return slash == 0 || slash == std::string::npos ? "/" : enclave.substr(0, slash);
}

struct EnclaveArgs {
  std::string dir, name, ns, launch_file;
  std::vector<std::string> components, pubs, subs, calls, launch_args;
  bool monitor = false;
  int days = 3650;
};

int create_enclave_cmd(const Options& o, const EnclaveArgs& a) {
  const auto& components = a.components;
  const bool monitor = a.monitor;
  const auto& pubs = a.pubs;
  const auto& subs = a.subs;
  const auto& calls = a.calls;
  const std::string& ns_opt = a.ns;
  const std::string& launch_file = a.launch_file;
  const auto& launch_args = a.launch_args;
  const int days = a.days;
  std::vector<std::string> pos{a.dir};
  if (!a.name.empty()) pos.push_back(a.name);
  if (days < 1 || days > 36500) o.fail("--days " + std::to_string(days) + ": expected an integer in [1, 36500]");
  if (!launch_file.empty()) {
    if (pos.size() != 1) o.fail("create-enclave --launch FILE takes the keystore DIR only");
    if (!components.empty() || monitor || !pubs.empty() || !subs.empty() || !calls.empty() || !ns_opt.empty())
      o.fail("--launch takes the components and namespaces from the launch file");
    const auto d = bringup::load_launch(launch_file, launch_args);
    bringup::check_launch(d);
    for (const auto& p : d.processes) {
      Grant g;
      for (const auto& c : p.options.components) add_component(g, c.plugin, core::component_namespace(p.options, c), c.node_name);
      create_enclave(pos[0], bringup::process_enclave(p), g, days);
    }
    Grant rec;  // omni launch --record: may subscribe to every topic (of any launch), publish none
    add_monitor(rec, "/");
    create_enclave(pos[0], bringup::kRecorderEnclave, rec, days);
    return kExitOk;
  }
  if (pos.size() != 2) o.fail("create-enclave needs the keystore DIR and the enclave NAME");
  const std::string& enclave = pos[1];
  sec::validate_enclave_name(enclave);
  const std::string ns = ns_opt.empty() ? parent_of(enclave) : ns_opt;
  const std::string last = enclave.substr(enclave.rfind('/') + 1);
  Grant g;
  for (const auto& c : components) add_component(g, c, ns);
  if (monitor) add_monitor(g, ns);
  for (const auto& t : pubs) g.publish.insert(dds_name(ns, t));
  for (const auto& t : subs) g.subscribe.insert(dds_name(ns, t));
  for (const auto& n : calls) add_service_client(g, ns, n);
  if (components.empty() && !monitor && calls.empty()) {
    std::string plugin;
    for (const auto& [name, info] : core::component_registry())
      if (component_topics().count(name) && (name == last || info.default_node_name == last)) plugin = name;
    if (!plugin.empty()) add_component(g, plugin, ns, last);
    else if (last == "monitor") add_monitor(g, ns);
    else if (pubs.empty() && subs.empty()) {
      std::string list;
      for (const auto& [name, t] : component_topics()) list += (list.empty() ? "" : ", ") + name;
      o.fail("cannot tell what enclave " + enclave + " may publish: name it /<ns>/<component> (" + list +
             ") or /<ns>/monitor, or give --component, --monitor, --publish, --subscribe or --call");
    }
  }
  create_enclave(pos[0], enclave, g, days);
  return kExitOk;
}

void list_enclaves(const std::string& base, const std::string& rel, std::vector<std::string>& out) {
  if (exists(base + rel + "/cert.pem")) out.push_back(rel.empty() ? "/" : rel);
  const std::string dir = base + rel;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n == "." || n == "..") continue;
      struct stat st;
      if (::lstat((dir + "/" + n).c_str(), &st) == 0 && S_ISDIR(st.st_mode)) list_enclaves(base, rel + "/" + n, out);
    }
    ::closedir(d);
  }
}

// Errors of the keystore, the launch file or a name: exit 2 naming the sub-command.
int reported(const std::string& verb, const std::function<int()>& f) {
  try {
    return f();
  } catch (const sec::SecurityError& e) {
    std::fprintf(stderr, "omni security %s: %s\n", verb.c_str(), e.what());
  } catch (const bringup::LaunchError& e) {
    std::fprintf(stderr, "omni security %s: %s\n", verb.c_str(), e.what());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "omni security %s: %s\n", verb.c_str(), e.what());
  }
  return kExitUsage;
}

Run define(Options& o) {
  o.description(
      "DDS Security keystores in the layout of ROS 2's `ros2 security` (SROS2): a CA (ECDSA prime256v1), signed "
      "governance (authentication required, discovery, liveliness and every topic's data encrypted with "
      "AES-GCM), and one enclave per process with its identity certificate (CN=NAME) and signed permissions. "
      "See docs/security.md.");
  auto dir = std::make_shared<std::string>();
  auto name = std::make_shared<std::string>();
  auto e = std::make_shared<EnclaveArgs>();

  Options keystore = o.subcommand("create-keystore", "a CA and signed governance in DIR");
  keystore.positional("DIR", *dir, "the keystore");

  Options enclave = o.subcommand("create-enclave", "an enclave: identity certificate and signed permissions");
  enclave.description(
      "Grants exactly the DDS topics of its components (rt/<ns>/<topic>, plus ros_discovery_info): NAME "
      "/<ns>/<component> (e.g. /omni/controller) is that component in <ns>; NAME /<ns>/monitor may only "
      "subscribe (every topic of <ns>, /clock, /tf, /diagnostics).");
  enclave.positional("DIR", e->dir, "the keystore");
  enclave.positional("NAME", e->name, "the enclave, /<ns>/<name> (not with --launch)", false);
  enclave.list("--component", e->components, "PLUGIN", "grant this component's topics (a container of several)");
  enclave.flag("--monitor", e->monitor, "may only subscribe");
  enclave.option("--ns", e->ns, "NAMESPACE", "the namespace of relative topic names (default: NAME's)");
  enclave.list("--publish", e->pubs, "TOPIC", "grant publishing TOPIC (relative names in the namespace)");
  enclave.list("--subscribe", e->subs, "TOPIC", "grant subscribing to TOPIC");
  enclave.list("--call", e->calls, "NODE",
               "grant calling NODE's ROS 2 services (rq/<node>/* out, rr/<node>/* in; NODE relative, absolute or *)");
  enclave.option("--launch", e->launch_file, "FILE",
                 "the enclave of every process of a launch file, as omni launch --secure chooses them, and "
                 "/omni_record for --record");
  enclave.list("--arg", e->launch_args, "NAME=VALUE", "a launch argument (with --launch)");
  enclave.option("--days", e->days, "N", "validity in days, 1-36500 (default 3650)");

  Options check = o.subcommand("check", "verify an enclave as every process does before it joins the domain");
  check.positional("DIR", *dir, "the keystore");
  check.positional("NAME", *name, "the enclave");

  Options list = o.subcommand("list", "the enclaves of a keystore");
  list.positional("DIR", *dir, "the keystore");
  o.require_subcommand();

  return [keystore, enclave, check, dir, name, e] {
    if (keystore.chosen()) return reported("create-keystore", [&] { return create_keystore(*dir); });
    if (enclave.chosen()) return reported("create-enclave", [&] { return create_enclave_cmd(enclave, *e); });
    if (check.chosen())
      return reported("check", [&] {
        const auto f = sec::check_enclave(*dir, *name);
        std::printf("enclave %s: ok (%s)\n", name->c_str(), f.dir.c_str());
        return kExitOk;
      });
    return reported("list", [&] {
      std::vector<std::string> found;
      list_enclaves(*dir + "/enclaves", "", found);
      for (const auto& en : found) std::printf("%s\n", en.c_str());
      return kExitOk;
    });
  };
}

const Register reg("security", "DDS Security keystores and enclaves (SROS2 layout)", define);

}  // namespace
}  // namespace omni::cli
