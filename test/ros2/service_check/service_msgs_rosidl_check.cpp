// Compiles against the C++ code Debian's rosidl generated from idl/rcl_interfaces and
// idl/lifecycle_msgs and checks that a ROS 2 node sees the fields, types and constants ROS 2
// defines (rcl_interfaces and lifecycle_msgs of Humble and Jazzy), which the omni-rbf services
// put on the wire through the fastddsgen build of the same files.
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "lifecycle_msgs/msg/state.hpp"
#include "lifecycle_msgs/msg/transition.hpp"
#include "lifecycle_msgs/msg/transition_event.hpp"
#include "lifecycle_msgs/srv/change_state.hpp"
#include "lifecycle_msgs/srv/get_available_states.hpp"
#include "lifecycle_msgs/srv/get_available_transitions.hpp"
#include "lifecycle_msgs/srv/get_state.hpp"
#include "rcl_interfaces/msg/parameter_event.hpp"
#include "rcl_interfaces/msg/parameter_type.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameter_types.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters_atomically.hpp"

#define SAME(expr, T) static_assert(std::is_same<std::decay_t<decltype(expr)>, T>::value, #expr " is not " #T)
using Strings = std::vector<std::string>;
namespace r = rcl_interfaces;
namespace l = lifecycle_msgs;

int main() {
  r::msg::ParameterValue v;
  SAME(v.type, uint8_t);
  SAME(v.bool_value, bool);
  SAME(v.integer_value, int64_t);
  SAME(v.double_value, double);
  SAME(v.string_value, std::string);
  SAME(v.byte_array_value, std::vector<unsigned char>);
  SAME(v.bool_array_value, std::vector<bool>);
  SAME(v.integer_array_value, std::vector<int64_t>);
  SAME(v.double_array_value, std::vector<double>);
  SAME(v.string_array_value, Strings);
  static_assert(r::msg::ParameterType::PARAMETER_NOT_SET == 0 && r::msg::ParameterType::PARAMETER_BOOL == 1 &&
                    r::msg::ParameterType::PARAMETER_INTEGER == 2 && r::msg::ParameterType::PARAMETER_DOUBLE == 3 &&
                    r::msg::ParameterType::PARAMETER_STRING == 4 && r::msg::ParameterType::PARAMETER_BYTE_ARRAY == 5 &&
                    r::msg::ParameterType::PARAMETER_BOOL_ARRAY == 6 && r::msg::ParameterType::PARAMETER_INTEGER_ARRAY == 7 &&
                    r::msg::ParameterType::PARAMETER_DOUBLE_ARRAY == 8 && r::msg::ParameterType::PARAMETER_STRING_ARRAY == 9,
                "ParameterType constants");
  r::msg::ParameterDescriptor d;
  SAME(d.name, std::string);
  SAME(d.type, uint8_t);
  SAME(d.description, std::string);
  SAME(d.additional_constraints, std::string);
  SAME(d.read_only, bool);
  SAME(d.dynamic_typing, bool);
  SAME(d.floating_point_range[0].from_value, double);
  SAME(d.floating_point_range[0].step, double);
  SAME(d.integer_range[0].from_value, int64_t);
  SAME(d.integer_range[0].step, uint64_t);
  r::msg::ParameterEvent e;
  SAME(e.stamp.sec, int32_t);
  SAME(e.node, std::string);
  SAME(e.new_parameters[0].value, r::msg::ParameterValue);
  SAME(e.changed_parameters[0].name, std::string);
  SAME(e.deleted_parameters[0], r::msg::Parameter);
  SAME(r::srv::GetParameters::Request().names, Strings);
  SAME(r::srv::GetParameters::Response().values[0], r::msg::ParameterValue);
  SAME(r::srv::GetParameterTypes::Response().types, std::vector<uint8_t>);
  SAME(r::srv::DescribeParameters::Response().descriptors[0], r::msg::ParameterDescriptor);
  SAME(r::srv::ListParameters::Request().depth, uint64_t);
  static_assert(r::srv::ListParameters::Request::DEPTH_RECURSIVE == 0, "DEPTH_RECURSIVE");
  SAME(r::srv::ListParameters::Response().result.names, Strings);
  SAME(r::srv::ListParameters::Response().result.prefixes, Strings);
  SAME(r::srv::SetParameters::Request().parameters[0], r::msg::Parameter);
  SAME(r::srv::SetParameters::Response().results[0].successful, bool);
  SAME(r::srv::SetParameters::Response().results[0].reason, std::string);
  SAME(r::srv::SetParametersAtomically::Response().result, r::msg::SetParametersResult);

  static_assert(l::msg::State::PRIMARY_STATE_UNKNOWN == 0 && l::msg::State::PRIMARY_STATE_UNCONFIGURED == 1 &&
                    l::msg::State::PRIMARY_STATE_INACTIVE == 2 && l::msg::State::PRIMARY_STATE_ACTIVE == 3 &&
                    l::msg::State::PRIMARY_STATE_FINALIZED == 4 && l::msg::State::TRANSITION_STATE_CONFIGURING == 10 &&
                    l::msg::State::TRANSITION_STATE_ERRORPROCESSING == 15,
                "State constants");
  static_assert(l::msg::Transition::TRANSITION_CONFIGURE == 1 && l::msg::Transition::TRANSITION_ACTIVATE == 3 &&
                    l::msg::Transition::TRANSITION_DEACTIVATE == 4 &&
                    l::msg::Transition::TRANSITION_ACTIVE_SHUTDOWN == 7 &&
                    l::msg::Transition::TRANSITION_ON_ACTIVATE_SUCCESS == 30 &&
                    l::msg::Transition::TRANSITION_CALLBACK_ERROR == 99,
                "Transition constants");
  SAME(l::msg::TransitionEvent().timestamp, uint64_t);
  SAME(l::msg::TransitionEvent().transition, l::msg::Transition);
  SAME(l::msg::TransitionEvent().goal_state, l::msg::State);
  SAME(l::srv::ChangeState::Request().transition.id, uint8_t);
  SAME(l::srv::ChangeState::Response().success, bool);
  SAME(l::srv::GetState::Response().current_state, l::msg::State);
  SAME(l::srv::GetAvailableStates::Response().available_states[0], l::msg::State);
  SAME(l::srv::GetAvailableTransitions::Response().available_transitions[0].start_state, l::msg::State);
  // An empty request gets rosidl's placeholder member, as the IDL here declares it.
  SAME(l::srv::GetState::Request().structure_needs_at_least_one_member, uint8_t);
  std::printf("rcl_interfaces and lifecycle_msgs: fields, types and constants as ROS 2 defines them\n");
  return 0;
}
