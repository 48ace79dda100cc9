#include "omni/bringup/launch.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "omni/scenario/timing.hpp"
#include "omni/core/security.hpp"
#include "omni/scenario/yaml_file.hpp"

namespace omni::bringup {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& message) {
  throw LaunchError(file + (key.empty() ? "" : ": key '" + key + "'") + ": " + message);
}

std::string dirname_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

struct Resolver {
  const std::string& file;
  const std::map<std::string, std::string>& args;
  long index = -1;  // the copy of a process with `repeat:`; -1: none
  std::string resolve(const std::string& text, const std::string& key) const {
    std::string out;
    size_t i = 0;
    while (i < text.size()) {
      const auto start = text.find("$(", i);
      if (start == std::string::npos) {
        out += text.substr(i);
        break;
      }
      out += text.substr(i, start - i);
      const auto end = text.find(')', start);
      if (end == std::string::npos) fail(file, key, "unterminated substitution in '" + text + "'");
      const std::string inner = text.substr(start + 2, end - start - 2);
      const auto space = inner.find(' ');
      const std::string verb = inner.substr(0, space);
      const std::string name = space == std::string::npos ? "" : inner.substr(space + 1);
      if (verb == "arg") {
        auto it = args.find(name);
        if (it == args.end()) fail(file, key, "$(arg " + name + ") names no declared argument");
        out += it->second;
      } else if (verb == "env") {
        const char* v = std::getenv(name.c_str());
        out += v ? v : "";
      } else if (verb == "dirname" && name.empty()) {
        out += dirname_of(file);
      } else if (verb == "index") {
        if (index < 0) fail(file, key, "$(index) is only defined in a process with repeat:");
        if (name.empty()) {
          out += std::to_string(index);
        } else {  // $(index SCALE): the index times SCALE, e.g. an offset per robot
          double scale = 0.0;
          try {
            size_t used = 0;
            scale = std::stod(name, &used);
            if (used != name.size()) throw std::invalid_argument(name);
          } catch (const std::exception&) {
            fail(file, key, "$(index SCALE) needs a number, not '" + name + "'");
          }
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(index) * scale);
          out += buf;
        }
      } else {
        fail(file, key,
             "unknown substitution $(" + inner + ") (known: $(arg NAME), $(env NAME), $(dirname), $(index), $(index SCALE))");
      }
      i = end + 1;
    }
    return out;
  }
  std::string path(const std::string& text, const std::string& key) const {
    const std::string p = resolve(text, key);
    if (p.empty() || p[0] == '/') return p;
    return dirname_of(file) + "/" + p;
  }
};

std::string scalar(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) fail(file, key, "expected a string");
  return n.Scalar();
}

// An integer in [lo, hi] (the whole text), else a failure naming the file, the key and the range.
long integer_in(const std::string& file, const std::string& key, const std::string& text, long lo, long hi) {
  const std::string expected = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not '" + text + "'";
  long x = 0;
  try {
    size_t used = 0;
    x = std::stol(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    fail(file, key, expected);
  }
  if (x < lo || x > hi) fail(file, key, expected);
  return x;
}

std::vector<std::string> string_list(const YAML::Node& n, const std::string& file, const std::string& key) {
  std::vector<std::string> out;
  if (!n) return out;
  if (!n.IsSequence()) fail(file, key, "expected a list of strings");
  for (size_t i = 0; i < n.size(); ++i) out.push_back(scalar(n[i], file, key + "[" + std::to_string(i) + "]"));
  return out;
}

void only_keys(const YAML::Node& n, const std::set<std::string>& allowed, const std::string& file,
               const std::string& where) {
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) fail(file, where, "a key must be plain text, not a list or map");
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(file, where.empty() ? k : where + "." + k, params::line_of(kv.first) + ": unknown key (allowed: " + list + ")");
    }
  }
}

// A host name or an `ip netns` name: letters, digits, '_', '-', '.' (not "." or "..").
bool plain_name(const std::string& s) {
  if (s.empty() || s == "." || s == "..") return false;
  for (const char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

std::string host_list(const std::map<std::string, LaunchHost>& hosts) {
  std::string list;
  for (const auto& [name, h] : hosts) list += (list.empty() ? "" : ", ") + name;
  return list.empty() ? std::string("none: the file has no 'hosts:'") : list;
}

// A namespace must be a valid absolute ROS namespace ("/robot_3").
void check_namespace(const std::string& file, const std::string& key, const std::string& ns) {
  try {
    core::dds_topic_name(ns, "x");
  } catch (const std::invalid_argument& e) {
    fail(file, key, "'" + ns + "' is not a valid ROS namespace (" + e.what() + ")");
  }
}

// One entry of a container's `components:` list, added to `out`: a component
//   {plugin: NAME, node: NAME, namespace: /ns, overrides: ["key=value"], repeat: N, spread: S}
// or a group of components sharing a namespace (a robot)
//   {components: [{plugin: ...}, ...], namespace: /ns, overrides: ["node.key=value", "*.key=value"],
//    repeat: N, spread: S}
// repeat: N makes N copies, numbered by $(index) (inside the entry, $(index) is the entry's copy,
// not the process's). spread: blocks | round_robin deals the N copies out over the copies of a
// process with repeat: K (blocks: copy p gets [p N / K, (p + 1) N / K); round_robin: i with
// i mod K = p) instead of giving each process all N. An entry's overrides hold only in its
// namespace (they become "/ns/node.key=value").
void add_container_entry(const std::string& file, const std::map<std::string, std::string>& args, const YAML::Node& e,
                         const std::string& cw, long process_copy, long process_copies, core::ContainerOptions& out) {
  if (!e.IsMap()) fail(file, cw, "expected {plugin: NAME, node: NAME, namespace: /NS} or a group {components: [...], namespace: /NS}");
  only_keys(e, {"plugin", "node", "namespace", "overrides", "repeat", "spread", "components"}, file, cw);
  const bool group = static_cast<bool>(e["components"]);
  if (group && (e["plugin"] || e["node"]))
    fail(file, cw + ".plugin", "a group lists 'components'; 'plugin' and 'node' belong to its components");
  if (!group && !e["plugin"]) fail(file, cw + ".plugin", "missing");
  long copies = 1;
  const bool repeated = static_cast<bool>(e["repeat"]);
  const Resolver outer{file, args, process_copy};
  if (repeated) {
    const std::string key = cw + ".repeat";
    copies = integer_in(file, key, outer.resolve(scalar(e["repeat"], file, key), key), 1, 100000);
  }
  enum class Spread { All, Blocks, RoundRobin } spread = Spread::All;
  if (e["spread"]) {
    const std::string key = cw + ".spread";
    const std::string sv = outer.resolve(scalar(e["spread"], file, key), key);
    if (sv == "blocks") spread = Spread::Blocks;
    else if (sv == "round_robin") spread = Spread::RoundRobin;
    else fail(file, key, "'" + sv + "' is not blocks|round_robin");
    if (!repeated) fail(file, key, "spread: deals out the copies of repeat:, and this entry has no repeat:");
  }
  const long k = std::max(1L, process_copies), p = std::max(0L, process_copy);
  for (long i = 0; i < copies; ++i) {
    if (spread == Spread::Blocks && !(i >= p * copies / k && i < (p + 1) * copies / k)) continue;
    if (spread == Spread::RoundRobin && i % k != p) continue;
    const Resolver res{file, args, repeated ? i : process_copy};
    std::string ns;
    if (e["namespace"]) {
      ns = res.resolve(scalar(e["namespace"], file, cw + ".namespace"), cw + ".namespace");
      check_namespace(file, cw + ".namespace", ns);
    }
    const std::string& scope = ns.empty() ? out.ns : ns;
    std::vector<core::ComponentSpec> specs;
    if (group) {
      const YAML::Node comps = e["components"];
      if (!comps.IsSequence() || comps.size() == 0) fail(file, cw + ".components", "expected a non-empty list");
      for (size_t j = 0; j < comps.size(); ++j) {
        const std::string w = cw + ".components[" + std::to_string(j) + "]";
        if (!comps[j].IsMap()) fail(file, w, "expected {plugin: NAME, node: NAME}");
        only_keys(comps[j], {"plugin", "node"}, file, w);
        if (!comps[j]["plugin"]) fail(file, w + ".plugin", "missing");
        core::ComponentSpec spec;
        spec.plugin = res.resolve(scalar(comps[j]["plugin"], file, w + ".plugin"), w + ".plugin");
        if (comps[j]["node"]) spec.node_name = res.resolve(scalar(comps[j]["node"], file, w + ".node"), w + ".node");
        specs.push_back(spec);
      }
    } else {
      core::ComponentSpec spec;
      spec.plugin = res.resolve(scalar(e["plugin"], file, cw + ".plugin"), cw + ".plugin");
      if (e["node"]) spec.node_name = res.resolve(scalar(e["node"], file, cw + ".node"), cw + ".node");
      specs.push_back(spec);
    }
    for (auto& spec : specs) {
      spec.ns = ns;
      out.components.push_back(spec);
    }
    for (const auto& o : string_list(e["overrides"], file, cw + ".overrides")) {
      const std::string v = res.resolve(o, cw + ".overrides");
      const auto eq = v.find('=');
      if (group) {  // node.key=value or *.key=value, in this group's namespace
        const auto dot = v.find('.');
        if (v.empty() || v[0] == '/' || dot == std::string::npos || eq == std::string::npos || eq < dot)
          fail(file, cw + ".overrides", "'" + v + "': a group's override is node.key=value or *.key=value (it holds in the group's namespace)");
        out.overrides.push_back(scope + "/" + v);
      } else {  // key=value for this component
        if (v.empty() || eq == std::string::npos || eq == 0)
          fail(file, cw + ".overrides", "'" + v + "': a component's override is key=value (it holds for this component only)");
        const auto* info = core::find_component(specs.front().plugin);
        const std::string node = !specs.front().node_name.empty() ? specs.front().node_name
                                 : info != nullptr                 ? info->default_node_name
                                                                   : specs.front().plugin;
        out.overrides.push_back(scope + "/" + node + "." + v);
      }
    }
  }
}

}  // namespace

std::string netns_path(const std::string& netns) {
  return !netns.empty() && netns[0] == '/' ? netns : "/run/netns/" + netns;
}

LaunchDescription load_launch(const std::string& file, const std::vector<std::string>& arguments) {
  YAML::Node root;
  try {
    root = params::load_yaml_file(file, "launch file");  // bounded: yaml_file.hpp
  } catch (const params::ConfigError& e) {
    throw LaunchError(e.what());
  }
  if (!root.IsMap()) fail(file, "", "a launch file is a map with 'arguments' and 'processes'");
  only_keys(root, {"arguments", "hosts", "processes"}, file, "");
  LaunchDescription d;
  d.file = file;

  // Arguments: declared names, defaults, choices; then the command line.
  if (root["arguments"]) {
    if (!root["arguments"].IsMap()) fail(file, "arguments", "expected a map of argument names");
    for (const auto& kv : root["arguments"]) {
      LaunchArgument a;
      a.name = scalar(kv.first, file, "arguments");
      const std::string key = "arguments." + a.name;
      const YAML::Node spec = kv.second;
      if (spec.IsMap()) {
        only_keys(spec, {"default", "choices", "description"}, file, key);
        if (spec["default"]) {
          a.default_value = scalar(spec["default"], file, key + ".default");
          a.has_default = true;
        }
        a.choices = string_list(spec["choices"], file, key + ".choices");
        if (spec["description"]) a.description = scalar(spec["description"], file, key + ".description");
      } else if (spec.IsScalar()) {
        a.default_value = spec.Scalar();
        a.has_default = true;
      } else if (!spec.IsNull()) {
        fail(file, key, "expected {default, choices, description} or a default value");
      }
      d.arguments.push_back(a);
    }
  }
  std::map<std::string, std::string> given;
  for (const auto& text : arguments) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) fail(file, "", "a launch argument is name=value, got '" + text + "'");
    given[text.substr(0, eq)] = text.substr(eq + 1);
  }
  for (const auto& [name, value] : given) {
    bool declared = false;
    for (const auto& a : d.arguments) declared = declared || a.name == name;
    if (!declared) {
      std::string list;
      for (const auto& a : d.arguments) list += (list.empty() ? "" : ", ") + a.name;
      fail(file, "arguments." + name, "no such launch argument (declared: " + (list.empty() ? std::string("none") : list) + ")");
    }
  }
  for (const auto& a : d.arguments) {
    auto it = given.find(a.name);
    std::string value;
    if (it != given.end()) value = it->second;
    else if (a.has_default) value = a.default_value;
    else fail(file, "arguments." + a.name, "required argument not given (--arg " + a.name + "=VALUE)");
    if (!a.choices.empty()) {
      bool ok = false;
      std::string list;
      for (const auto& c : a.choices) {
        ok = ok || c == value;
        list += (list.empty() ? "" : "|") + c;
      }
      if (!ok) fail(file, "arguments." + a.name, "'" + value + "' is not one of " + list);
    }
    d.argument_values[a.name] = value;
  }
  const Resolver res{file, d.argument_values};

  // Hosts: which machine (here: network namespace) runs a process, and what it adds to its
  // environment (e.g. ROS_DISCOVERY_SERVER).
  if (const YAML::Node hosts = root["hosts"]) {
    if (!hosts.IsMap() || hosts.size() == 0)
      fail(file, "hosts", "expected a map of host names, each {netns: NAME, env: {NAME: value}}");
    for (const auto& kv : hosts) {
      LaunchHost h;
      h.name = scalar(kv.first, file, "hosts");
      const std::string key = "hosts." + h.name;
      if (!plain_name(h.name)) fail(file, key, "a host name is letters, digits, '_', '-' and '.'");
      const YAML::Node spec = kv.second;
      if (!spec.IsNull() && !spec.IsMap()) fail(file, key, "expected {netns: NAME, env: {NAME: value}} or nothing");
      if (spec.IsMap()) {
        only_keys(spec, {"netns", "env"}, file, key);
        if (spec["netns"]) {
          h.netns = res.resolve(scalar(spec["netns"], file, key + ".netns"), key + ".netns");
          if (!h.netns.empty() && !(h.netns.size() > 1 && h.netns[0] == '/') && !plain_name(h.netns))
            fail(file, key + ".netns", "'" + h.netns + "' is neither an `ip netns` name (letters, digits, '_', '-', '.') "
                 "nor an absolute path such as /proc/PID/ns/net");
        }
        if (spec["env"]) {
          if (!spec["env"].IsMap()) fail(file, key + ".env", "expected a map NAME: value");
          for (const auto& e : spec["env"])
            h.env[scalar(e.first, file, key + ".env")] = res.resolve(scalar(e.second, file, key + ".env"), key + ".env");
        }
      }
      d.hosts[h.name] = h;
    }
  }

  const YAML::Node procs = root["processes"];
  if (!procs || !procs.IsSequence() || procs.size() == 0) fail(file, "processes", "expected a non-empty list of processes");
  std::set<std::string> process_names;
  const Resolver& file_resolver = res;
  for (size_t i = 0; i < procs.size(); ++i) {
    const YAML::Node p = procs[i];
    const std::string where = "processes[" + std::to_string(i) + "]";
    if (!p.IsMap()) fail(file, where, "expected a map");
    only_keys(p, {"name", "type", "namespace", "parameters", "overrides", "env", "on_exit", "respawn", "respawn_delay",
                  "respawn_limit", "components", "plugin", "node", "enclave", "host", "repeat", "scheduling"},
              file, where);
    // repeat: N makes N copies of the process (a fleet: one per robot), numbered by $(index).
    long copies = 1;
    const bool repeated = static_cast<bool>(p["repeat"]);
    if (repeated) {
      const std::string key = where + ".repeat";
      copies = integer_in(file, key, file_resolver.resolve(scalar(p["repeat"], file, key), key), 1, 10000);
    }
    for (long copy = 0; copy < copies; ++copy) {
    const Resolver res{file, d.argument_values, repeated ? copy : -1};
    LaunchProcess lp;
    if (!p["name"]) fail(file, where + ".name", "missing");
    const std::string raw_name = scalar(p["name"], file, where + ".name");
    lp.name = res.resolve(raw_name, where + ".name");
    if (repeated && raw_name.find("$(index") == std::string::npos) lp.name += "_" + std::to_string(copy);
    if (!process_names.insert(lp.name).second) fail(file, where + ".name", "duplicate process name '" + lp.name + "'");
    const std::string type = p["type"] ? scalar(p["type"], file, where + ".type") : "container";
    if (type != "container" && type != "component") fail(file, where + ".type", "'" + type + "' is not container|component");
    lp.container = type == "container";
    lp.options.name = lp.name;
    if (p["namespace"]) {
      lp.options.ns = res.resolve(scalar(p["namespace"], file, where + ".namespace"), where + ".namespace");
      check_namespace(file, where + ".namespace", lp.options.ns);
    }
    for (const auto& f : string_list(p["parameters"], file, where + ".parameters"))
      lp.options.param_files.push_back(res.path(f, where + ".parameters"));
    if (lp.options.param_files.empty()) fail(file, where + ".parameters", "at least one parameter file is required");
    for (const auto& o : string_list(p["overrides"], file, where + ".overrides"))
      lp.options.overrides.push_back(res.resolve(o, where + ".overrides"));
    if (p["env"]) {
      if (!p["env"].IsMap()) fail(file, where + ".env", "expected a map NAME: value");
      for (const auto& kv : p["env"])
        lp.env[scalar(kv.first, file, where + ".env")] = res.resolve(scalar(kv.second, file, where + ".env"), where + ".env");
    }
    if (p["host"]) {
      lp.host = res.resolve(scalar(p["host"], file, where + ".host"), where + ".host");
      const auto h = d.hosts.find(lp.host);
      if (h == d.hosts.end())
        fail(file, where + ".host", "'" + lp.host + "' is not a host of this file (hosts: " + host_list(d.hosts) + ")");
      lp.netns = h->second.netns;
      for (const auto& [k, v] : h->second.env) lp.env.emplace(k, v);  // the process's own env wins
    }
    if (p["on_exit"]) {
      const std::string e = scalar(p["on_exit"], file, where + ".on_exit");
      if (e != "shutdown" && e != "continue") fail(file, where + ".on_exit", "'" + e + "' is not shutdown|continue");
      lp.on_exit = e == "shutdown" ? OnExit::Shutdown : OnExit::Continue;
    }
    if (p["respawn"]) {
      const std::string r = scalar(p["respawn"], file, where + ".respawn");
      if (r != "never" && r != "on_failure") fail(file, where + ".respawn", "'" + r + "' is not never|on_failure");
      lp.respawn = r == "on_failure";
    }
    if (p["respawn_delay"]) {
      const std::string key = where + ".respawn_delay";
      const std::string text = scalar(p["respawn_delay"], file, key);
      const std::string expected = params::line_of(p["respawn_delay"]) + ": expected a number of seconds in [0, 60], not '" + text + "'";
      try {
        size_t used = 0;
        lp.respawn_delay = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);  // "0.5abc": trailing garbage
      } catch (const std::exception&) {
        fail(file, key, expected);
      }
      if (!(lp.respawn_delay >= 0.0 && lp.respawn_delay <= 60.0)) fail(file, key, expected);
    }
    if (p["respawn_limit"]) {
      const std::string key = where + ".respawn_limit";
      lp.respawn_limit = static_cast<int>(integer_in(file, key, scalar(p["respawn_limit"], file, key), 1, 1000));
    }
    if (const YAML::Node sch = p["scheduling"]) {
      const std::string sw = where + ".scheduling";
      if (!sch.IsMap()) fail(file, sw, "expected a map {fifo_priority: 1-99, threads: executor|all, cpus: [CPU, ...]}");
      only_keys(sch, {"fifo_priority", "threads", "cpus"}, file, sw);
      auto integer = [&](const YAML::Node& n, const std::string& key, int lo, int hi) {
        return static_cast<int>(integer_in(file, key, res.resolve(scalar(n, file, key), key), lo, hi));
      };
      if (sch["fifo_priority"]) lp.fifo_priority = integer(sch["fifo_priority"], sw + ".fifo_priority", 1, 99);
      if (sch["threads"]) {
        const std::string key = sw + ".threads";
        const std::string threads = res.resolve(scalar(sch["threads"], file, key), key);
        if (threads != "executor" && threads != "all")
          fail(file, key, "'" + threads + "' is not one of executor, all");
        if (lp.fifo_priority == 0) fail(file, key, "needs fifo_priority (1-99) beside it");
        lp.fifo_all_threads = threads == "all";
      }
      if (const YAML::Node cpus = sch["cpus"]) {
        if (!cpus.IsSequence() || cpus.size() == 0) fail(file, sw + ".cpus", "expected a non-empty list of CPU numbers");
        for (size_t c = 0; c < cpus.size(); ++c)
          lp.cpus.push_back(integer(cpus[c], sw + ".cpus[" + std::to_string(c) + "]", 0, CPU_SETSIZE - 1));
      }
    }
    if (p["enclave"]) {
      lp.enclave = res.resolve(scalar(p["enclave"], file, where + ".enclave"), where + ".enclave");
      try {
        core::security::validate_enclave_name(lp.enclave);
      } catch (const core::security::SecurityError& e) {
        fail(file, where + ".enclave", e.what());
      }
    }
    if (lp.container) {
      if (p["plugin"] || p["node"]) fail(file, where + ".plugin", "a container lists 'components'; 'plugin' is for type: component");
      const YAML::Node comps = p["components"];
      if (!comps || !comps.IsSequence() || comps.size() == 0) fail(file, where + ".components", "expected a non-empty list");
      for (size_t j = 0; j < comps.size(); ++j)
        add_container_entry(file, d.argument_values, comps[j], where + ".components[" + std::to_string(j) + "]",
                            repeated ? copy : -1, copies, lp.options);
      if (lp.options.components.empty())
        fail(file, where + ".repeat", "copy " + std::to_string(copy) + " of " + std::to_string(copies) +
             " gets no components: an entry with spread: has fewer copies than this process has (repeat: " +
             std::to_string(copies) + "); allowed: at most as many processes as copies");
    } else {
      if (p["components"]) fail(file, where + ".components", "a component process names one 'plugin'");
      if (!p["plugin"]) fail(file, where + ".plugin", "missing");
      core::ComponentSpec spec;
      spec.plugin = res.resolve(scalar(p["plugin"], file, where + ".plugin"), where + ".plugin");
      if (p["node"]) spec.node_name = res.resolve(scalar(p["node"], file, where + ".node"), where + ".node");
      lp.options.components.push_back(spec);
    }
    d.processes.push_back(lp);
    }  // copies
  }
  return d;
}

void check_launch(const LaunchDescription& d) {
  std::set<std::string> fq_names, node_names;
  std::vector<params::ParameterSet> sets;
  for (const auto& p : d.processes) {
    try {
      core::check_container(p.options, &sets);
    } catch (const params::ConfigError& e) {
      throw LaunchError(d.file + ": process '" + p.name + "': " + e.what());
    } catch (const std::exception& e) {
      throw LaunchError(d.file + ": process '" + p.name + "': " + e.what());
    }
    for (const auto& c : p.options.components) {
      const auto* info = core::find_component(c.plugin);
      const std::string node = c.node_name.empty() ? info->default_node_name : c.node_name;
      const std::string& ns = core::component_namespace(p.options, c);
      const std::string fq = (ns == "/" ? "" : ns) + "/" + node;
      if (!fq_names.insert(fq).second)
        throw LaunchError(d.file + ": process '" + p.name + "': node " + fq + " is already started by another process");
      node_names.insert(node);
    }
  }
  if (d.one_host_only) return;
  // Every input of every component has a publisher somewhere in the launch.
  struct Need {
    std::string topic, node, process;
  };
  std::vector<Need> needs;
  std::map<std::string, std::string> published;  // topic -> its first publisher (a node)
  const auto resolve = [](const std::string& ns, const std::string& topic) {
    if (!topic.empty() && topic[0] == '/') return topic;
    return (ns == "/" || ns.empty() ? std::string() : ns) + "/" + topic;
  };
  size_t index = 0;
  std::string undeclared;
  for (const auto& p : d.processes)
    for (const auto& c : p.options.components) {
      const auto* info = core::find_component(c.plugin);
      const params::ParameterSet& ps = sets.at(index++);
      if (!info->topics) {  // a plugin (a user's own) that declares no topics
        undeclared += (undeclared.empty() ? "" : ", ") + c.plugin;
        continue;
      }
      const std::string& ns = core::component_namespace(p.options, c);
      const std::string node = resolve(ns, c.node_name.empty() ? info->default_node_name : c.node_name);
      const core::ComponentTopics t = info->topics(ps);
      for (const auto& in : t.inputs) needs.push_back({resolve(ns, in), node, p.name});
      for (const auto& out : t.outputs) published.emplace(resolve(ns, out), node);
    }
  for (const auto& n : needs) {
    if (published.count(n.topic)) continue;
    const std::string relative = n.topic.substr(n.topic.rfind('/') + 1);
    std::string who;  // the plugins that publish a topic of that name with their defaults
    for (const auto& [name, info] : core::component_registry()) {
      if (!info.topics) continue;
      try {
        for (const auto& out : info.topics(params::ParameterSet{}).outputs)
          if (out == relative || out == "/" + relative) who += (who.empty() ? "" : ", ") + name;
      } catch (const std::exception&) {
      }
    }
    const std::string what = d.file + ": process '" + n.process + "': node " + n.node + " waits for " + n.topic +
                             ", which no component of this launch publishes" +
                             (who.empty() ? std::string() : " (published by: " + who + ")");
    // A plugin that declares no topics (OMNI_REGISTER_COMPONENT_TOPICS) may publish it.
    if (!undeclared.empty()) {
      std::fprintf(stderr, "omni launch: warning: %s, unless %s (declaring no topics) does\n", what.c_str(),
                   undeclared.c_str());
      continue;
    }
    throw LaunchError(what + "; the graph could never start");
  }
  // Over the whole launch: every section of every parameter file addresses a node, and every
  // "/**" key is read by some node.
  try {
    for (const auto& p : d.processes) params::check_node_sections(p.options.param_files, node_names);
    std::vector<const params::ParameterSet*> all;
    for (const auto& s : sets) all.push_back(&s);
    params::ParameterSet::check_wildcards_used(all);
  } catch (const params::ConfigError& e) {
    throw LaunchError(d.file + ": " + e.what());
  }
}

LaunchDescription select_host(const LaunchDescription& launch, const std::string& host) {
  if (launch.hosts.count(host) == 0)
    throw LaunchError(launch.file + ": key 'hosts': --host " + host + " is not a host of this file (hosts: " +
                      host_list(launch.hosts) + ")");
  LaunchDescription d = launch;
  d.processes.clear();
  d.one_host_only = true;
  for (const auto& p : launch.processes)
    if (p.host == host) d.processes.push_back(p);
  if (d.processes.empty())
    throw LaunchError(launch.file + ": key 'hosts': --host " + host + ": no process has 'host: " + host + "'");
  return d;
}

std::string process_enclave(const LaunchProcess& p) {
  if (!p.enclave.empty()) return p.enclave;
  std::vector<std::string> nodes;
  for (const auto& c : p.options.components) {
    const auto* info = core::find_component(c.plugin);
    nodes.push_back(!c.node_name.empty() || info == nullptr ? c.node_name : info->default_node_name);
  }
  return core::security::default_enclave(
      nodes.size() == 1 ? core::component_namespace(p.options, p.options.components.front()) : p.options.ns, p.name, nodes);
}

namespace {
std::string absolute_path(const std::string& path) {
  char buf[PATH_MAX];
  return ::realpath(path.c_str(), buf) != nullptr ? std::string(buf) : path;
}

// --secure: every enclave the launch needs exists and passes the checks each process
// makes (security.hpp) before anything starts; then each process gets ROS 2's variables.
void secure_launch(LaunchDescription& d, const LaunchOptions& o) {
  const auto need = [&o](const std::string& who, const std::string& enclave) {
    try {
      core::security::check_enclave(o.secure, enclave);
    } catch (const core::security::SecurityError& e) {
      throw LaunchError("--secure " + o.secure + ": " + who + " needs enclave " + enclave + ": " + e.what());
    }
  };
  for (const auto& p : d.processes) need("process '" + p.name + "'", process_enclave(p));
  if (!o.record.empty()) need("the recorder (--record)", kRecorderEnclave);
  const std::string keystore = absolute_path(o.secure);
  for (auto& p : d.processes) {
    p.env["ROS_SECURITY_ENABLE"] = "true";
    p.env["ROS_SECURITY_STRATEGY"] = "Enforce";
    p.env["ROS_SECURITY_KEYSTORE"] = keystore;
    p.env["ROS_SECURITY_ENCLAVE_OVERRIDE"] = process_enclave(p);
  }
}
}  // namespace

std::vector<std::string> process_command(const LaunchProcess& p, const LaunchOptions& o, bool respawned) {
  std::vector<std::string> cmd = {o.self_exe, "container", "--name", p.name, "--ns", p.options.ns};
  for (const auto& f : p.options.param_files) { cmd.push_back("--params"); cmd.push_back(f); }
  for (const auto& s : p.options.overrides) { cmd.push_back("--set"); cmd.push_back(s); }
  for (const auto& c : p.options.components) {
    cmd.push_back("--component");
    cmd.push_back((c.node_name.empty() ? c.plugin : c.plugin + ":" + c.node_name) + (c.ns.empty() ? "" : "@" + c.ns));
  }
  if (!o.log_dir.empty()) { cmd.push_back("--log-dir"); cmd.push_back(o.log_dir); }
  if (!o.profile_file.empty()) { cmd.push_back("--profile"); cmd.push_back(o.profile_file); }
  if (respawned) cmd.push_back("--resume");
  return cmd;
}

namespace {
struct Child {
  const LaunchProcess* process = nullptr;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  int respawns = 0;
  bool respawn_pending = false;
  std::chrono::steady_clock::time_point respawn_at;
};

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "ended";
}

// The launcher has only its main thread (fork without exec is safe only then: a child
// would inherit a lock some other thread held).
bool single_threaded() {
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr) return false;
  int n = 0;
  while (const dirent* e = ::readdir(tasks))
    if (e->d_name[0] != '.') ++n;
  ::closedir(tasks);
  return n == 1;
}

// The namespaces of a process's components (its robots' topics).
std::set<std::string> namespaces_of(const LaunchProcess& p) {
  std::set<std::string> out;
  for (const auto& c : p.options.components) out.insert(core::component_namespace(p.options, c));
  return out;
}

// The start barrier of a launch (components/core/src/launch_barrier.cpp): every process
// creates its endpoints only once it knows every other process's participant, and once
// every other process knows it. Otherwise an endpoint announced to a peer that does not yet
// know its sender is dropped there, and Fast DDS repairs it only ~65 ms later (README,
// "Scaling study"). Each process writes one byte on `ready` and closes it when it knows its
// peers (or exits); the launcher closes `go` when `ready` reads EOF.
// Only processes that share a namespace (a robot's topics) wait for each other: the
// robots of a fleet, one per process, start as soon as each is up.
struct StartBarrier {
  std::string token;
  int ready[2] = {-1, -1};
  int go[2] = {-1, -1};
  std::vector<std::string> peers;  // per process: its peers' indices, comma-separated ("": none, no barrier)
};

pid_t spawn(const LaunchProcess& p, const LaunchOptions& o, const sigset_t& original_mask, bool respawned = false,
            const StartBarrier* barrier = nullptr, size_t index = 0) {
  const auto cmd = process_command(p, o, respawned);
  const bool in_process = o.run_in_child && single_threaded();
  std::fflush(nullptr);  // nothing buffered is written twice, by the launcher and by its child
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // The child dies with the launcher even if the launcher is killed outright.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    ::setpgid(0, 0);
    ::sigprocmask(SIG_SETMASK, &original_mask, nullptr);
    if (!p.netns.empty()) {  // its host's network namespace (as `ip netns exec`, network only)
      const int fd = ::open(netns_path(p.netns).c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) {
        std::fprintf(stderr, "omni launch: process '%s' cannot enter network namespace %s of host '%s': %s\n",
                     p.name.c_str(), netns_path(p.netns).c_str(), p.host.c_str(), std::strerror(errno));
        ::_exit(127);
      }
      ::close(fd);
    }
    for (const auto& [k, v] : p.env) ::setenv(k.c_str(), v.c_str(), 1);
    ::unsetenv("OMNI_LAUNCH_BARRIER");
    if (barrier != nullptr) {
      ::close(barrier->ready[0]);  // the launcher's ends (a child that does not exec keeps its fds)
      ::close(barrier->go[1]);
      if (barrier->peers[index].empty()) {  // it waits for nobody, and nobody waits for it
        ::close(barrier->ready[1]);
        ::close(barrier->go[0]);
      } else {
        ::fcntl(barrier->ready[1], F_SETFD, 0);  // these two survive exec
        ::fcntl(barrier->go[0], F_SETFD, 0);
        const std::string v = barrier->token + ":" + std::to_string(index) + ":" + barrier->peers[index] + ":" +
                              std::to_string(barrier->ready[1]) + ":" + std::to_string(barrier->go[0]);
        ::setenv("OMNI_LAUNCH_BARRIER", v.c_str(), 1);
      }
    }
    if (!p.cpus.empty()) {  // every thread the process makes inherits the mask
      cpu_set_t set;
      CPU_ZERO(&set);
      for (int c : p.cpus) CPU_SET(c, &set);
      if (::sched_setaffinity(0, sizeof set, &set) != 0)
        std::fprintf(stderr, "omni launch: warning: process '%s': CPU affinity not applied: %s\n", p.name.c_str(),
                     std::strerror(errno));
    }
    if (p.fifo_priority > 0 && p.fifo_all_threads) {
      // The whole process, from before exec: every thread it makes (Fast DDS's receive,
      // event and discovery threads, the executor) inherits SCHED_FIFO.
      sched_param sp{};
      sp.sched_priority = p.fifo_priority;
      if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
        std::fprintf(stderr,
                     "omni launch: warning: process '%s': SCHED_FIFO priority %d for all its threads not permitted "
                     "(%s; needs CAP_SYS_NICE or RLIMIT_RTPRIO >= %d): running at normal priority\n",
                     p.name.c_str(), p.fifo_priority, std::strerror(errno), p.fifo_priority);
      else
        std::fprintf(stderr, "omni launch: process '%s': all threads run SCHED_FIFO priority %d\n", p.name.c_str(),
                     p.fifo_priority);
    }
    if (p.fifo_priority > 0) ::setenv("OMNI_SCHED_FIFO_PRIORITY", std::to_string(p.fifo_priority).c_str(), 1);
    if (in_process) {
      // The same command, already loaded: run it here and exit as its process would
      // (static destructors and stdio flushed by exit()).
      const int status = o.run_in_child(std::vector<std::string>(cmd.begin() + 1, cmd.end()));
      std::exit(status);
    }
    std::vector<char*> argv;
    for (const auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "omni launch: cannot start %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}
}  // namespace

namespace {
// A launch whose simulator (a plant component) runs in lockstep: its recording's log time is
// sim time (omni record --use-sim-time). Realtime graphs and hardware keep the wall clock.
bool lockstep_simulation(const LaunchDescription& d) {
  for (const auto& p : d.processes) {
    for (const auto& c : p.options.components) {
      if (c.plugin != "plant") continue;
      try {
        const auto params = core::node_parameters(p.options, core::component_namespace(p.options, c),
                                                  c.node_name.empty() ? c.plugin : c.node_name);
        if (scenario::load_timing(params).mode == scenario::TimeMode::Lockstep) return true;
      } catch (const std::exception&) {
        // validated before the launch starts; an unreadable one is reported there
      }
    }
  }
  return false;
}

// --record: starts `omni record FILE --ns <every namespace>` (with --use-sim-time for a
// lockstep simulation) and waits (up to 10 s) until it has created its readers (it writes
// their number on a pipe). Returns its pid.
pid_t start_recorder(const LaunchDescription& d, const LaunchOptions& o, const sigset_t& original_mask,
                     size_t& readers) {
  std::vector<std::string> cmd = {o.self_exe, "record", o.record, "--quiet"};
  std::set<std::string> namespaces;
  for (const auto& p : d.processes) namespaces.merge(namespaces_of(p));
  for (const auto& ns : namespaces) { cmd.push_back("--ns"); cmd.push_back(ns); }
  if (lockstep_simulation(d)) cmd.push_back("--use-sim-time");
  if (!o.profile_file.empty()) { cmd.push_back("--profile"); cmd.push_back(o.profile_file); }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  cmd.push_back("--ready-fd");
  cmd.push_back(std::to_string(fds[1]));
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the recorder closes its file when the launcher dies
    ::setpgid(0, 0);
    ::sigprocmask(SIG_SETMASK, &original_mask, nullptr);
    ::fcntl(fds[1], F_SETFD, 0);  // the ready pipe survives exec
    if (!o.secure.empty()) {  // checked by secure_launch()
      ::setenv("ROS_SECURITY_ENABLE", "true", 1);
      ::setenv("ROS_SECURITY_STRATEGY", "Enforce", 1);
      ::setenv("ROS_SECURITY_KEYSTORE", absolute_path(o.secure).c_str(), 1);
      ::setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", kRecorderEnclave, 1);
    }
    std::vector<char*> argv;
    for (const auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "omni launch: cannot start %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  ::close(fds[1]);
  pollfd pfd{fds[0], POLLIN, 0};
  char buf[32] = {0};
  const bool ready = ::poll(&pfd, 1, 10000) == 1 && ::read(fds[0], buf, sizeof buf - 1) > 0 &&
                     (readers = std::strtoul(buf, nullptr, 10)) > 0;
  ::close(fds[0]);
  if (!ready) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    throw LaunchError("--record " + o.record + ": the recorder did not start");
  }
  return pid;
}

// Every process of the graph creates its DDS writers only once it has discovered the
// recorder's readers (OMNI_WAIT_FOR_READERS, components/core/src/raw_transport.cpp): each
// writer is then matched with the recorder as it is created, and the recording holds the
// graph from its first message, whichever process a component runs in.
void wait_for_recorder(LaunchDescription& d, size_t readers) {
  for (auto& p : d.processes) p.env["OMNI_WAIT_FOR_READERS"] = "omni_record:" + std::to_string(readers);
}

// After the processes are started: waits until each has closed the ready pipe (it knows its
// peers, or it exited), at most 10 s; then lets them all go on. Also at once when a process
// has exited (its peers would wait for it in vain; the main loop reaps it) or SIGINT/SIGTERM
// is pending (the main loop then stops the launch).
void release_start_barrier(StartBarrier& b, bool verbose) {
  ::close(b.ready[1]);
  ::close(b.go[0]);
  const auto t0 = std::chrono::steady_clock::now();
  const auto deadline = t0 + std::chrono::seconds(10);
  bool eof = false;
  while (!eof) {
    sigset_t pending;
    sigpending(&pending);
    if (sigismember(&pending, SIGINT) || sigismember(&pending, SIGTERM)) break;
    siginfo_t ended{};
    if (::waitid(P_ALL, 0, &ended, WEXITED | WNOHANG | WNOWAIT) == 0 && ended.si_pid != 0) break;  // not reaped
    if (std::chrono::steady_clock::now() > deadline) {
      std::fprintf(stderr, "omni launch: not every process knew its peers within 10 s; letting them all start\n");
      break;
    }
    pollfd pfd{b.ready[0], POLLIN, 0};
    if (::poll(&pfd, 1, 20) <= 0) continue;
    char buf[64];
    const ssize_t got = ::read(b.ready[0], buf, sizeof buf);
    eof = got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN);
  }
  ::close(b.go[1]);  // EOF in every process: go
  ::close(b.ready[0]);
  if (verbose)
    std::fprintf(stderr, "omni launch: start barrier released %.1f ms after the processes were started\n",
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}
}  // namespace

int run_launch(const LaunchDescription& launch, const LaunchOptions& o) {
  check_launch(launch);  // nothing starts unless everything is valid
  for (const auto& p : launch.processes) {  // ... and every host's network namespace exists
    if (p.netns.empty()) continue;
    if (!o.record.empty())  // the recorder would sit in the launcher's namespace and wait for nobody
      throw LaunchError(launch.file + ": key 'hosts." + p.host + ".netns': --record records in the launcher's network "
                        "namespace, and process '" + p.name + "' runs in " + p.netns + " (run omni record on that host)");
    const int fd = ::open(netns_path(p.netns).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      throw LaunchError(launch.file + ": key 'hosts." + p.host + ".netns': process '" + p.name + "': cannot open network namespace " +
                        netns_path(p.netns) + ": " + std::strerror(errno) +
                        (p.netns[0] == '/' ? std::string() : " (create it with: ip netns add " + p.netns + ")"));
    ::close(fd);
  }
  const long cpus_here = ::sysconf(_SC_NPROCESSORS_CONF);
  for (size_t i = 0; i < launch.processes.size(); ++i)  // ... and every CPU a process is pinned to exists
    for (int c : launch.processes[i].cpus)
      if (c >= cpus_here)
        throw LaunchError(launch.file + ": process '" + launch.processes[i].name + "': scheduling.cpus names CPU " +
                          std::to_string(c) + ", and this machine has CPUs 0-" + std::to_string(cpus_here - 1));
  LaunchDescription d = launch;
  if (!o.secure.empty()) secure_launch(d, o);
  sigset_t stop_signals, original;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGCHLD);
  ::sigprocmask(SIG_BLOCK, &stop_signals, &original);

  pid_t recorder = -1;
  int recorder_status = 0;
  if (!o.record.empty()) {
    size_t readers = 0;
    try {
      recorder = start_recorder(d, o, original, readers);
    } catch (...) {
      ::sigprocmask(SIG_SETMASK, &original, nullptr);
      throw;
    }
    wait_for_recorder(d, readers);
    if (o.verbose) std::fprintf(stderr, "omni launch: recording into %s (pid %d)\n", o.record.c_str(), recorder);
  }

  // The commander token (docs/security.md "One commander per robot"): every process of the
  // launch gets the same OMNI_COMMAND_TOKEN; the controller's wheel_command samples carry it
  // and the plant or bridge accepts commands only with it (others: foreign_writer). Set in
  // the launcher's environment, it is passed on (the same secret on every host); else it is
  // derived from the launch file's text, so that the per-host launches of one file agree.
  {
    std::string token;
    if (const char* env = std::getenv("OMNI_COMMAND_TOKEN"); env != nullptr && *env != '\0') {
      token = env;
    } else {
      std::ifstream in(d.file, std::ios::binary);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      uint64_t h1 = 1469598103934665603ULL, h2 = 0x9e3779b97f4a7c15ULL;
      for (unsigned char c : text) {
        h1 = (h1 ^ c) * 1099511628211ULL;
        h2 = (h2 ^ c) * 0x100000001b3ULL + 0x7f4a7c15ULL;
      }
      char hex[33];
      std::snprintf(hex, sizeof hex, "%016llx%016llx", (unsigned long long)h1, (unsigned long long)h2);
      token = hex;
    }
    for (auto& p : d.processes) p.env["OMNI_COMMAND_TOKEN"] = token;
  }

  // The start barrier, between processes that share a namespace (a respawned process does
  // without: its peers are running, and they go on without waiting for it).
  StartBarrier barrier;
  bool use_barrier = false;
  {
    std::vector<std::set<std::string>> namespaces;
    for (const auto& p : d.processes) namespaces.push_back(namespaces_of(p));
    barrier.peers.resize(d.processes.size());
    for (size_t i = 0; i < d.processes.size(); ++i)
      for (size_t j = 0; j < d.processes.size(); ++j) {
        if (i == j || std::none_of(namespaces[i].begin(), namespaces[i].end(),
                                   [&](const std::string& ns) { return namespaces[j].count(ns) != 0; }))
          continue;
        barrier.peers[i] += (barrier.peers[i].empty() ? "" : ",") + std::to_string(j);
        use_barrier = true;
      }
  }
  if (use_barrier) {
    barrier.token = std::to_string(::getpid()) + "-" +
                    std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
    if (::pipe2(barrier.ready, O_CLOEXEC) != 0 || ::pipe2(barrier.go, O_CLOEXEC) != 0) {
      ::sigprocmask(SIG_SETMASK, &original, nullptr);
      throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
    }
  }
  std::vector<Child> children;
  for (size_t i = 0; i < d.processes.size(); ++i) {
    const auto& p = d.processes[i];
    Child c;
    c.process = &p;
    c.pid = spawn(p, o, original, false, use_barrier ? &barrier : nullptr, i);
    c.running = true;
    if (o.verbose)
      std::fprintf(stderr, "omni launch: started '%s' (pid %d)%s\n", p.name.c_str(), c.pid,
                   p.host.empty() ? "" : (" on host " + p.host + (p.netns.empty() ? "" : " (netns " + p.netns + ")")).c_str());
    children.push_back(c);
  }
  if (use_barrier) release_start_barrier(barrier, o.verbose);

  int exit_code = 0;
  bool stopping = false;
  auto stop_all = [&](int sig) {
    for (auto& c : children)
      if (c.running) ::kill(-c.pid, sig);  // the whole process group of the child
  };
  std::chrono::steady_clock::time_point kill_deadline;
  auto running = [&] {
    for (const auto& c : children)
      if (c.running || (c.respawn_pending && !stopping)) return true;
    return false;
  };
  while (running()) {
    // Reap whatever ended.
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      if (pid == recorder) {  // the recording was asked for: losing it stops the launch
        recorder = -1;
        recorder_status = status;
        std::fprintf(stderr, "omni launch: the recorder %s\n", describe_status(status).c_str());
        if (!stopping) {
          stopping = true;
          exit_code = 1;
          kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
          stop_all(SIGTERM);
        }
        continue;
      }
      for (auto& c : children) {
        if (c.pid != pid || !c.running) continue;
        c.running = false;
        c.status = status;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok || o.verbose || stopping)
          std::fprintf(stderr, "omni launch: process '%s' (pid %d) %s\n", c.process->name.c_str(), pid,
                       describe_status(status).c_str());
        if (!ok && !stopping && c.process->respawn && c.respawns < c.process->respawn_limit) {
          // Supervision: restart it after a back-off; the others go on.
          const double delay = std::min(8.0, c.process->respawn_delay * (1 << std::min(c.respawns, 10)));
          c.respawn_pending = true;
          c.respawn_at = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long>(delay * 1e6));
          std::fprintf(stderr, "omni launch: respawning '%s' in %.3g s (%d of at most %d)\n", c.process->name.c_str(),
                       delay, c.respawns + 1, c.process->respawn_limit);
        } else if (!ok && !stopping) {
          exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
          if (c.process->on_exit == OnExit::Shutdown) {
            std::fprintf(stderr, "omni launch: stopping the launch (on_exit: shutdown)\n");
            stopping = true;
            kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
            stop_all(SIGTERM);
          }
        }
      }
    }
    for (auto& c : children) {
      if (!c.respawn_pending || stopping || std::chrono::steady_clock::now() < c.respawn_at) continue;
      c.respawn_pending = false;
      ++c.respawns;
      c.pid = spawn(*c.process, o, original, true);
      c.running = true;
      std::fprintf(stderr, "omni launch: respawned '%s' (pid %d) with --resume\n", c.process->name.c_str(), c.pid);
    }
    if (!running()) break;
    if (stopping && std::chrono::steady_clock::now() > kill_deadline) {
      std::fprintf(stderr, "omni launch: processes still running 5 s after SIGTERM: SIGKILL\n");
      stop_all(SIGKILL);
      kill_deadline = std::chrono::steady_clock::now() + std::chrono::hours(1);
    }
    const timespec timeout{0, 100 * 1000 * 1000};
    const int sig = ::sigtimedwait(&stop_signals, nullptr, &timeout);
    if ((sig == SIGINT || sig == SIGTERM) && !stopping) {
      std::fprintf(stderr, "omni launch: %s: stopping every process\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
      stopping = true;
      exit_code = 128 + sig;
      kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      stop_all(SIGTERM);
    }
  }
  if (recorder > 0) {
    // Stopped last, after every process of the graph (which waited for the recorder's
    // acknowledgments before exiting): SIGINT makes it close the file cleanly.
    ::kill(recorder, SIGINT);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    pid_t r = 0;
    while ((r = ::waitpid(recorder, &recorder_status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (r == 0) {
      std::fprintf(stderr, "omni launch: the recorder did not stop within 10 s: SIGKILL (%s.active is incomplete)\n",
                   o.record.c_str());
      ::kill(recorder, SIGKILL);
      ::waitpid(recorder, &recorder_status, 0);
    }
  }
  if (!o.record.empty() && !(WIFEXITED(recorder_status) && WEXITSTATUS(recorder_status) == 0) && exit_code == 0)
    exit_code = 1;
  ::sigprocmask(SIG_SETMASK, &original, nullptr);
  return exit_code;
}

}  // namespace omni::bringup
