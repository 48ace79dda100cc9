// omni launch --check and the checks run_launch makes before anything starts: every
// container valid, node names unique, every input published by some component, every
// parameter-file section and "/**" key used.
#include "omni/bringup/launch.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

namespace omni::bringup {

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
  std::map<std::string, std::vector<std::string>> commanding;  // process -> its nodes publishing a wheel_command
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
      for (const auto& out : t.outputs) {
        published.emplace(resolve(ns, out), node);
        const std::string topic = resolve(ns, out);
        if (topic.size() >= 14 && topic.compare(topic.size() - 14, 14, "/wheel_command") == 0)
          commanding[p.name].push_back(node);
      }
    }
  // With commanders: each is one process with one component that commands, and no other
  // process commands (its commands would be dropped as foreign: it carries no commander's token).
  if (!d.commanders.empty()) {
    for (const auto& c : d.commanders) {
      const auto it = commanding.find(c.process);
      if (it == commanding.end())
        throw LaunchError(d.file + ": key 'commanders': process '" + c.process + "' publishes no wheel_command");
      if (it->second.size() > 1) {
        std::string list;
        for (const auto& n : it->second) list += (list.empty() ? "" : ", ") + n;
        throw LaunchError(d.file + ": key 'commanders': process '" + c.process + "' holds " + std::to_string(it->second.size()) +
                          " nodes that publish wheel_command (" + list +
                          "), which would share its token: give each commander a process of its own");
      }
    }
    for (const auto& [process, nodes] : commanding) {
      const bool named = std::any_of(d.commanders.begin(), d.commanders.end(),
                                     [&](const LaunchCommander& c) { return c.process == process; });
      if (!named)
        throw LaunchError(d.file + ": key 'commanders': process '" + process + "' publishes wheel_command (" + nodes.front() +
                          ") but is not one of the commanders: its commands would be dropped as foreign");
    }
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

}  // namespace omni::bringup
