// A container process: loads components by plugin name into one Context (one DDS
// participant, one executor; co-located components talk intra-process), configures and
// activates them, spins until they all finish or SIGINT/SIGTERM arrives.
//
// Components of one container may live in different namespaces (ComponentSpec::ns): a
// fleet of robots in one process, /robot_0/controller, /robot_1/controller, ... Each
// robot's topics resolve in its own namespace, so co-located components of the same robot
// hand messages over intra-process, and robots never see each other's topics. Overrides
// ("node.key=value", "*.key=value") may be scoped to one namespace with a leading
// namespace: "/robot_3/trajectory.circle.center=[4.5, 0]", "/robot_3/*.duration=30".
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "omni/core/component.hpp"

namespace omni::core {

struct ComponentSpec {
  std::string plugin;     // registered name ("controller")
  std::string node_name;  // "" -> the plugin's default node name
  std::string ns;         // "" -> ContainerOptions::ns
};

struct ContainerOptions {
  std::string name = "omni_container";  // participant name
  std::string ns = "/omni";             // namespace of every component without its own
  std::vector<std::string> param_files;
  // "node.key=value" (that node in every namespace), "*.key=value" (every node), and the
  // same scoped to one namespace: "/ns/node.key=value", "/ns/*.key=value". Later and more
  // specific wins: *.key < /ns/*.key < node.key < /ns/node.key.
  std::vector<std::string> overrides;
  std::vector<ComponentSpec> components;
  // Component libraries to load first (component_library.hpp); a plugin that is neither
  // built in nor in one of them is looked up in OMNI_COMPONENT_PATH's indexes.
  std::vector<std::string> libraries;
  std::string log_dir;
  std::string profile_file;  // Fast DDS XML ("" -> OMNI_FASTDDS_PROFILE or defaults)
  bool autostart = true;     // activate right after configure
  // A component that has received nothing on any of its inputs this long after activation
  // says what it waits for ("/omni/controller: waiting for /omni/reference (no publisher
  // yet), ..."), again 10 times as long after (at most every 10 s), and says when its inputs
  // arrive. 0: never. Its own subscriptions count, not the container's lifecycle topics.
  std::chrono::milliseconds wait_notice{1000};
  // Scripted parameter changes: {step, "node.key=value"} (or "/ns/node.key=value"), applied at
  // the start of that control step as a live set_parameters would be (node_services.hpp).
  std::vector<std::pair<long, std::string>> set_at;
  // Every node serves ROS 2's parameter and lifecycle services (node_services.hpp). -1: env
  // OMNI_NODE_SERVICES ("on" or "off"), else on.
  int node_services = -1;
};

// The namespace a component runs in: its own, else the container's.
const std::string& component_namespace(const ContainerOptions& options, const ComponentSpec& spec);

// The parameters of node `node_name` in namespace `ns` from the container's files and
// overrides (the first form: in the container's namespace).
params::ParameterSet node_parameters(const ContainerOptions& options, const std::string& node_name);
params::ParameterSet node_parameters(const ContainerOptions& options, const std::string& ns, const std::string& node_name);

// A namespaced override "/ns/node.key=value": {"/ns", "node.key=value"}; any other: {"", override}.
// Throws params::ConfigError for a malformed one.
std::pair<std::string, std::string> split_override_namespace(const std::string& override_text);

// Loads options.libraries and, for every plugin not registered, the library
// OMNI_COMPONENT_PATH indexes it under. Throws std::invalid_argument naming the file and the
// symbol (component_library.hpp).
void load_libraries(const ContainerOptions& options);

// Validates everything without touching DDS: loads the libraries (load_libraries), plugins exist, namespaces are valid ROS
// names, node names unique per namespace, namespaced overrides name a namespace of the
// container, each
// component's parameters pass its validator. Throws params::ConfigError or
// std::invalid_argument with a message naming what is wrong. A launch passes `validated` to
// collect the components' parameter sets: it refuses "/**" keys no node reads and sections
// that name no node over all of its processes at once (one container cannot: the other
// processes of its graph may read them).
void check_container(const ContainerOptions& options, std::vector<params::ParameterSet>* validated = nullptr);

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
