#include "omni/scenario/limits.hpp"

namespace omni::scenario {

InputLimits load_limits(const params::ParameterSet& p) {
  using params::Range;
  InputLimits l;
  l.max_position = p.get_double("limits.max_position", Range::open_closed(0.0, 1e9), l.max_position);
  l.max_angle = p.get_double("limits.max_angle", Range::open_closed(0.0, 1e12), l.max_angle);
  l.max_velocity = p.get_double("limits.max_velocity", Range::open_closed(0.0, 1e6), l.max_velocity);
  l.max_acceleration = p.get_double("limits.max_acceleration", Range::open_closed(0.0, 1e9), l.max_acceleration);
  l.max_torque = p.get_double("limits.max_torque", Range::open_closed(0.0, 1e9), l.max_torque);
  l.max_rpm = p.get_double("limits.max_rpm", Range::open_closed(0.0, 1e9), l.max_rpm);
  l.max_age = p.get_double("limits.max_age", Range::open_closed(0.0, 1e9), l.max_age);
  l.max_future = p.get_double("limits.max_future", Range::open_closed(0.0, 1e9), l.max_future);
  return l;
}

}  // namespace omni::scenario
