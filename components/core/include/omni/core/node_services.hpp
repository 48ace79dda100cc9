// The ROS 2 services of a component's node, as an rclcpp node and an rclcpp_lifecycle node
// serve them (omni/core/service.hpp lays them on the wire):
//
//   parameters  /<ns>/<node>/describe_parameters, get_parameters, get_parameter_types,
//               list_parameters, set_parameters, set_parameters_atomically; every change
//               published on /parameter_events (rcl_interfaces/msg/ParameterEvent)
//   lifecycle   /<ns>/<node>/change_state, get_state, get_available_states,
//               get_available_transitions, get_transition_graph; every transition published
//               on /<ns>/<node>/transition_event (lifecycle_msgs/msg/TransitionEvent)
//
// Parameters are the node's ParameterSet: each key its component read, with the type, range
// and allowed values its reader declared (ParameterSet::declarations), read-only unless the
// component declared it changeable at run time (Node::declare_runtime_parameters). A set is
// validated by the component's own validator (ComponentInfo::validate, what the file loader
// runs), so a refusal carries the loader's text; an accepted change waits for the component's
// next period boundary (Node::apply_parameter_changes). set_parameters_atomically applies all
// of its values or none. Unknown names, wrong types and non-finite values are refused and
// counted (bad_requests), and never reach the component.
//
// Lifecycle: ROS 2's state and transition ids and labels (rcl_lifecycle's default state
// machine). A container configures its components once at start, so at run time it takes
// activate (3), deactivate (4) and shutdown (5, 6, 7, by the current state); configure (1)
// and cleanup (2), and any transition not valid from the current state, are refused with
// success = false, as rclcpp_lifecycle refuses an invalid one. A request may name its
// transition by label instead of id (the label wins, as in rclcpp_lifecycle).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "omni/core/component.hpp"
#include "omni/core/service.hpp"

namespace omni::core {

struct NodeServicesHooks {
  // ComponentInfo::validate: throws params::ConfigError (the loader's text) for a bad set.
  std::function<void(const params::ParameterSet&)> validate;
  // Takes a lifecycle transition (by id) on the executor; false and *error if refused.
  std::function<bool(uint8_t id, std::string* error)> transition;
};

class NodeServices {
 public:
  // `events`: the process's /parameter_events publisher (one per Context, listed for every
  // node). Throws std::runtime_error if the endpoints cannot be created.
  NodeServices(Node& node, NodeServicesHooks hooks,
               std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> events);
  ~NodeServices();
  NodeServices(const NodeServices&) = delete;
  NodeServices& operator=(const NodeServices&) = delete;

  // Validates "key=value" (YAML value) for a scripted change, as a live set would be;
  // throws params::ConfigError naming `origin` and the key when refused.
  params::ParameterSet check_scripted(const params::ParameterSet& base, const std::string& key,
                                      const std::string& value_text, const std::string& origin) const;

  // Publishes a TransitionEvent pair (primary -> transition state -> goal) for a transition
  // the container took itself (configure at start, shutdown at the end).
  void publish_transition(uint8_t id, uint8_t start_state, uint8_t goal_state);

  uint64_t bad_requests() const;  // unknown name, wrong type, non-finite value
  uint64_t refused() const;       // every refused set (bad requests, read-only, out of range)
  std::string summary() const;    // one line for the end of the run ("" when nothing was refused)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The lifecycle_msgs ids and labels of rcl_lifecycle's default state machine.
const char* lifecycle_state_label(uint8_t state_id);
const char* lifecycle_transition_label(uint8_t transition_id);
// {transition id, start state id, goal state id} of every transition of that machine.
struct LifecycleTransition {
  uint8_t id, start, goal;
};
const std::vector<LifecycleTransition>& lifecycle_transition_graph();

}  // namespace omni::core
