// The documented bounds of the wire types (the field comments of idl/*/msg/*.idl), checked on
// every sample that arrives from another participant (CountingPubSubType::deserialize). A
// sample that decodes to a value outside them is malformed: dropped and counted with the
// samples that do not decode, never handed to a callback. Finiteness and physical bounds are
// not checked here: they are the receiver's (runtime/input_guard.hpp, limits.*), since they
// depend on its parameters.
//
// A type without an overload has no bound beyond its encoding.
#pragma once

#include "omni/core/messages.hpp"

namespace omni::core::detail {

template <class T>
bool within_documented_bounds(const T&) {
  return true;
}

// A stamp (builtin_interfaces/Time inside a message): nanosec in [0, 1e9). A bare Time sample
// is not bounded: no control-path topic carries one, and the middleware's own tests send
// every bit pattern through it.
inline bool stamp_ok(const builtin_interfaces::msg::Time& t) { return t.nanosec() < 1000000000u; }
inline bool within_documented_bounds(const std_msgs::msg::Header& h) { return stamp_ok(h.stamp()); }

inline bool within_documented_bounds(const rosgraph_msgs::msg::Clock& c) { return stamp_ok(c.clock()); }
inline bool within_documented_bounds(const omni_msgs::msg::Reference& m) { return stamp_ok(m.stamp()); }
inline bool within_documented_bounds(const omni_msgs::msg::MeasuredPose& m) {
  return stamp_ok(m.stamp());
}
inline bool within_documented_bounds(const omni_msgs::msg::StateEstimate& m) {
  return stamp_ok(m.stamp());
}
inline bool within_documented_bounds(const omni_msgs::msg::GroundTruth& m) {
  return stamp_ok(m.stamp());
}
inline bool within_documented_bounds(const omni_msgs::msg::Trigger& m) { return stamp_ok(m.stamp()); }
// mode: 0 normal, 1 stop.
inline bool within_documented_bounds(const omni_msgs::msg::WheelCommand& m) {
  return stamp_ok(m.stamp()) && m.mode() <= 1;
}
// mode: 0 conventional, 1 intelligent; hardware_fault: 0..5 (fault is any code).
inline bool within_documented_bounds(const omni_msgs::msg::ControllerStatus& m) {
  return stamp_ok(m.stamp()) && m.mode() <= 1 && m.hardware_fault() <= 5;
}
// fault: 0..5; phase: 0..3 (watchdog_stop is a boolean: fastcdr refuses a byte other than 0, 1).
inline bool within_documented_bounds(const omni_msgs::msg::HardwareStatus& m) {
  return stamp_ok(m.stamp()) && m.fault() <= 5 && m.phase() <= 3;
}
// level: OK, WARN, ERROR, STALE (0..3).
inline bool within_documented_bounds(const diagnostic_msgs::msg::DiagnosticArray& m) {
  if (!within_documented_bounds(m.header())) return false;
  for (const auto& s : m.status())
    if (s.level() > diagnostic_msgs::msg::DiagnosticStatus_Constants::STALE) return false;
  return true;
}
inline bool within_documented_bounds(const tf2_msgs::msg::TFMessage& m) {
  for (const auto& t : m.transforms())
    if (!within_documented_bounds(t.header())) return false;
  return true;
}
inline bool within_documented_bounds(const nav_msgs::msg::Odometry& m) { return within_documented_bounds(m.header()); }
inline bool within_documented_bounds(const nav_msgs::msg::Path& m) {
  if (!within_documented_bounds(m.header())) return false;
  for (const auto& p : m.poses())
    if (!within_documented_bounds(p.header())) return false;
  return true;
}

}  // namespace omni::core::detail
