// Conversions between the algorithm layer's Eigen types and the wire types.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

#include "builtin_interfaces/msg/Time.h"

namespace omni::wire {

inline std::array<double, 3> to_array(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }
inline Eigen::Vector3d to_vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

// Simulation time of a step as builtin_interfaces/Time (rounded to the nanosecond).
inline builtin_interfaces::msg::Time to_time(double seconds) {
  builtin_interfaces::msg::Time t;
  int64_t ns = std::llround(seconds * 1e9);
  t.sec(static_cast<int32_t>(ns / 1000000000));
  t.nanosec(static_cast<uint32_t>(ns % 1000000000));
  return t;
}
inline double to_seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }

}  // namespace omni::wire
