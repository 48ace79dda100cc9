// A container process: loads components by plugin name into one Context (one DDS
// participant, one executor; co-located components talk intra-process), configures and
// activates them, spins until they all finish or SIGINT/SIGTERM arrives.
#pragma once

#include <string>
#include <vector>

#include "omni/core/component.hpp"

namespace omni::core {

struct ComponentSpec {
  std::string plugin;     // registered name ("controller")
  std::string node_name;  // "" -> the plugin's default node name
};

struct ContainerOptions {
  std::string name = "omni_container";  // participant name
  std::string ns = "/omni";             // namespace of every component in it
  std::vector<std::string> param_files;
  std::vector<std::string> overrides;   // "node.key=value"
  std::vector<ComponentSpec> components;
  std::string log_dir;
  std::string profile_file;  // Fast DDS XML ("" -> OMNI_FASTDDS_PROFILE or defaults)
  bool autostart = true;     // activate right after configure
};

// The parameters of one node from the container's files and overrides.
params::ParameterSet node_parameters(const ContainerOptions& options, const std::string& node_name);

// Validates everything without touching DDS: plugins exist, node names unique, each
// component's parameters pass its validator. Throws params::ConfigError or
// std::invalid_argument with a message naming what is wrong.
void check_container(const ContainerOptions& options);

// A lifecycle transition requested at run time, by lifecycle_msgs/msg/Transition id:
// 3 activate (inactive -> active), 4 deactivate (active -> inactive). Every container
// takes them on /<ns>/<node>/lifecycle (one topic per component, type
// lifecycle_msgs/msg/Transition), on its executor, so in order with the callbacks.
// Returns false and says why (*error) when the transition is not valid from the node's
// state or not one of those (configure and shutdown are the container's own).
bool apply_transition(Node& node, Component& component, uint8_t transition_id, std::string* error);

// Runs the container; returns the process exit code (0: every component finished;
// 128 + signal: interrupted; 2: configuration error).
int run_container(const ContainerOptions& options);

}  // namespace omni::core
