// Launch files: the YAML parser (arguments, hosts, processes, containers) and --host.
#include "omni/bringup/launch.hpp"

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

#include "omni/core/component_library.hpp"
#include "omni/core/security.hpp"
#include "omni/scenario/timing.hpp"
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
// `library: PATH` (relative to the launch file): a component library, loaded now so that its
// components' node names and parameters are known to this parser and to --check, and passed
// to the process (--load).
void add_library(const std::string& file, const Resolver& res, const YAML::Node& n, const std::string& key,
                 core::ContainerOptions& out) {
  if (!n) return;
  std::string path = res.resolve(scalar(n, file, key), key);
  if (path.empty()) fail(file, key, "expected the path of a component library");
  if (path[0] != '/') path = dirname_of(file) + "/" + path;
  try {
    core::load_component_library(path);
  } catch (const core::ComponentLibraryError& e) {
    fail(file, key, e.what());
  }
  if (std::find(out.libraries.begin(), out.libraries.end(), path) == out.libraries.end()) out.libraries.push_back(path);
}

void add_container_entry(const std::string& file, const std::map<std::string, std::string>& args, const YAML::Node& e,
                         const std::string& cw, long process_copy, long process_copies, core::ContainerOptions& out) {
  if (!e.IsMap()) fail(file, cw, "expected {plugin: NAME, node: NAME, namespace: /NS} or a group {components: [...], namespace: /NS}");
  only_keys(e, {"plugin", "node", "library", "namespace", "overrides", "repeat", "spread", "components"}, file, cw);
  const bool group = static_cast<bool>(e["components"]);
  if (group && (e["plugin"] || e["node"] || e["library"]))
    fail(file, cw + ".plugin", "a group lists 'components'; 'plugin', 'node' and 'library' belong to its components");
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
        only_keys(comps[j], {"plugin", "node", "library"}, file, w);
        if (!comps[j]["plugin"]) fail(file, w + ".plugin", "missing");
        add_library(file, res, comps[j]["library"], w + ".library", out);
        core::ComponentSpec spec;
        spec.plugin = res.resolve(scalar(comps[j]["plugin"], file, w + ".plugin"), w + ".plugin");
        if (comps[j]["node"]) spec.node_name = res.resolve(scalar(comps[j]["node"], file, w + ".node"), w + ".node");
        specs.push_back(spec);
      }
    } else {
      core::ComponentSpec spec;
      add_library(file, res, e["library"], cw + ".library", out);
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
  only_keys(root, {"arguments", "commanders", "hosts", "processes"}, file, "");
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
                  "respawn_limit", "components", "plugin", "node", "library", "enclave", "host", "repeat", "scheduling"},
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
      add_library(file, res, p["library"], where + ".library", lp.options);
      core::ComponentSpec spec;
      spec.plugin = res.resolve(scalar(p["plugin"], file, where + ".plugin"), where + ".plugin");
      if (p["node"]) spec.node_name = res.resolve(scalar(p["node"], file, where + ".node"), where + ".node");
      lp.options.components.push_back(spec);
    }
    d.processes.push_back(lp);
    }  // copies
  }

  // Commanders: the processes whose wheel commands the robot takes, by priority.
  if (const YAML::Node cs = root["commanders"]) {
    const std::string shape = "expected a list of {process: NAME, priority: INTEGER, hold: SECONDS}";
    if (!cs.IsSequence() || cs.size() == 0) fail(file, "commanders", params::line_of(cs) + ": " + shape);
    for (size_t i = 0; i < cs.size(); ++i) {
      const YAML::Node c = cs[i];
      const std::string where = "commanders[" + std::to_string(i) + "]";
      if (!c.IsMap()) fail(file, where, params::line_of(c) + ": " + shape);
      only_keys(c, {"process", "priority", "hold"}, file, where);
      LaunchCommander lc;
      if (!c["process"]) fail(file, where + ".process", params::line_of(c) + ": missing");
      lc.process = res.resolve(scalar(c["process"], file, where + ".process"), where + ".process");
      if (!process_names.count(lc.process)) {
        std::string list;
        for (const auto& n : process_names) list += (list.empty() ? "" : ", ") + n;
        fail(file, where + ".process", params::line_of(c["process"]) + ": '" + lc.process + "' is not a process of this file (processes: " + list + ")");
      }
      if (!c["priority"]) fail(file, where + ".priority", params::line_of(c) + ": missing");
      {
        const std::string key = where + ".priority";
        const std::string text = res.resolve(scalar(c["priority"], file, key), key);
        try {
          lc.priority = static_cast<int>(integer_in(file, key, text, -1000, 1000));
        } catch (const LaunchError&) {
          fail(file, key, params::line_of(c["priority"]) + ": expected an integer in [-1000, 1000], not '" + text + "'");
        }
      }
      if (c["hold"]) {
        const std::string key = where + ".hold";
        const std::string text = res.resolve(scalar(c["hold"], file, key), key);
        const std::string expected = params::line_of(c["hold"]) + ": expected a number of seconds in [0, 60], not '" + text + "'";
        try {
          size_t used = 0;
          lc.hold = std::stod(text, &used);
          if (used != text.size()) throw std::invalid_argument(text);
        } catch (const std::exception&) {
          fail(file, key, expected);
        }
        if (!(lc.hold >= 0.0 && lc.hold <= 60.0)) fail(file, key, expected);
      }
      // The namespaces a process's nodes live in: commanders of one robot share one.
      const auto namespaces = [&](const std::string& name) {
        std::set<std::string> out;
        for (const auto& lp : d.processes)
          if (lp.name == name)
            for (const auto& spec : lp.options.components) out.insert(core::component_namespace(lp.options, spec));
        return out;
      };
      const std::set<std::string> mine = namespaces(lc.process);
      for (const auto& o : d.commanders) {
        if (o.process == lc.process) fail(file, where + ".process", params::line_of(c["process"]) + ": '" + lc.process + "' is named twice");
        const std::set<std::string> theirs = namespaces(o.process);
        const bool shared = std::any_of(mine.begin(), mine.end(), [&](const std::string& ns) { return theirs.count(ns) != 0; });
        if (shared && o.priority == lc.priority)
          fail(file, where + ".priority", params::line_of(c["priority"]) + ": priority " + std::to_string(lc.priority) +
               " is also '" + o.process + "''s: the priorities of one robot's commanders must differ");
      }
      d.commanders.push_back(lc);
    }
  }
  return d;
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

}  // namespace omni::bringup
