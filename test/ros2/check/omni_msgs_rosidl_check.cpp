// Compiles against the C and C++ code that Debian's rosidl generated from
// idl/omni_msgs/msg/*.idl and checks, at compile time and at run time, that a
// ROS 2 node sees the same field names, types and array sizes as the omni-rbf
// components (which use the fastddsgen build of the same files).
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>

#include "omni_msgs/msg/controller_status.h"
#include "omni_msgs/msg/controller_status.hpp"
#include "omni_msgs/msg/ground_truth.hpp"
#include "omni_msgs/msg/measured_pose.hpp"
#include "omni_msgs/msg/reference.h"
#include "omni_msgs/msg/reference.hpp"
#include "omni_msgs/msg/state_estimate.hpp"
#include "omni_msgs/msg/wheel_command.hpp"

using A3 = std::array<double, 3>;
#define SAME(expr, T) static_assert(std::is_same<decltype(expr), T>::value, #expr " is not " #T)

namespace m = omni_msgs::msg;
using Time = builtin_interfaces::msg::Time;

// Every omni_msgs message starts with stamp + seq (DESIGN.md wire contract).
template <class Msg>
void check_header() {
  Msg msg;
  SAME(msg.stamp, Time);
  SAME(msg.stamp.sec, int32_t);
  SAME(msg.stamp.nanosec, uint32_t);
  SAME(msg.seq, uint64_t);
}

static int failures = 0;
static void expect(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what);
    ++failures;
  }
}

int main() {
  check_header<m::Reference>();
  check_header<m::MeasuredPose>();
  check_header<m::StateEstimate>();
  check_header<m::WheelCommand>();
  check_header<m::ControllerStatus>();
  check_header<m::GroundTruth>();

  m::Reference ref;
  SAME(ref.t, double);
  SAME(ref.q, A3);
  SAME(ref.q_dot, A3);
  SAME(ref.q_ddot, A3);
  m::MeasuredPose pose;
  SAME(pose.q, A3);
  m::StateEstimate est;
  SAME(est.q, A3);
  SAME(est.q_dot, A3);
  m::WheelCommand cmd;
  SAME(cmd.torque, A3);
  SAME(cmd.wheel_speed_rpm, A3);
  SAME(cmd.mode, uint8_t);
  m::ControllerStatus st;
  SAME(st.t, double);
  SAME(st.q_err, A3);
  SAME(st.q_err_dot, A3);
  SAME(st.s, A3);
  SAME(st.d_hat, A3);
  SAME(st.weight_norm, A3);
  SAME(st.mode, uint8_t);
  SAME(st.fault, uint8_t);
  SAME(st.deadline_misses, uint32_t);
  SAME(st.dropped_samples, uint32_t);
  SAME(st.hardware_fault, uint8_t);
  SAME(st.hardware_errors, uint32_t);
  m::GroundTruth gt;
  SAME(gt.q, A3);
  SAME(gt.q_dot, A3);
  SAME(gt.disturbance, A3);

  // Run time: default construction zero-fills (rosidl semantics), values
  // round-trip, and the type names are what ROS 2 tools print.
  expect(ref.q[0] == 0.0 && ref.q_ddot[2] == 0.0 && ref.seq == 0, "Reference zero-initialised");
  ref.stamp.sec = 12;
  ref.stamp.nanosec = 500000000u;
  ref.seq = 42;
  ref.q = {1.0, 2.0, 0.5};
  expect(ref.q[2] == 0.5 && ref.seq == 42, "Reference fields assignable");
  expect(ref == ref && !(ref != ref), "Reference equality operators");
  expect(std::string(rosidl_generator_traits::name<m::Reference>()) == "omni_msgs/msg/Reference",
         "Reference type name");
  expect(std::string(rosidl_generator_traits::data_type<m::ControllerStatus>()) ==
             "omni_msgs::msg::ControllerStatus",
         "ControllerStatus data type");
  // Fixed-size arrays only: every type is plain (rosidl's has_fixed_size is
  // what rmw implementations use to decide on zero-copy / loaned messages).
  static_assert(rosidl_generator_traits::has_fixed_size<m::Reference>::value &&
                    rosidl_generator_traits::has_fixed_size<m::MeasuredPose>::value &&
                    rosidl_generator_traits::has_fixed_size<m::StateEstimate>::value &&
                    rosidl_generator_traits::has_fixed_size<m::WheelCommand>::value &&
                    rosidl_generator_traits::has_fixed_size<m::ControllerStatus>::value &&
                    rosidl_generator_traits::has_fixed_size<m::GroundTruth>::value,
                "every omni_msgs type is fixed-size");
  const std::string yaml = m::to_yaml(ref);
  expect(yaml.find("seq: 42") != std::string::npos && yaml.find("sec: 12") != std::string::npos,
         "to_yaml shows the fields");

  // C API (what rclc / the C typesupport use).
  // rosidl's C __init sets default values only (none here): primitive fields keep what the
  // memory held, so the struct is value-initialised first (it was read uninitialised once).
  omni_msgs__msg__Reference c_ref{};
  expect(omni_msgs__msg__Reference__init(&c_ref), "C init");
  static_assert(sizeof(c_ref.q) / sizeof(c_ref.q[0]) == 3, "C q[3]");
  static_assert(sizeof(c_ref.q_ddot) / sizeof(c_ref.q_ddot[0]) == 3, "C q_ddot[3]");
  c_ref.q[1] = 3.0;
  expect(c_ref.q[1] == 3.0 && c_ref.stamp.sec == 0, "C fields");
  omni_msgs__msg__Reference__fini(&c_ref);
  omni_msgs__msg__ControllerStatus c_st{};
  expect(omni_msgs__msg__ControllerStatus__init(&c_st), "C ControllerStatus init");
  static_assert(sizeof(c_st.d_hat) / sizeof(c_st.d_hat[0]) == 3, "C d_hat[3]");
  omni_msgs__msg__ControllerStatus__fini(&c_st);

  std::printf("%s\n%s", failures ? "omni_msgs rosidl check FAILED" : "omni_msgs rosidl check passed",
              yaml.c_str());
  return failures ? 1 : 0;
}
