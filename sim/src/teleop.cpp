#include "omni/sim/teleop.hpp"

#include <algorithm>
#include <cmath>

#include "omni/sim/robot_model.hpp"

namespace omni::sim {

Vec3 limit_twist(const TeleopLimits& l, const Vec3& v, bool* limited) {
  Vec3 out = v;
  const double speed = std::hypot(v(0), v(1));
  if (speed > l.max_linear_speed) out.head<2>() *= l.max_linear_speed / speed;
  out(2) = std::clamp(v(2), -l.max_angular_speed, l.max_angular_speed);
  if (limited) *limited = out != v;
  return out;
}

Vec3 teleop_motor_rpm(const WheelSpeedPlant& plant, const Vec3& v) {
  const Vec3 omega = plant.body_to_wheel0 * v;  // Eq. 10 inverted (robot frame)
  Vec3 rpm;
  for (int i = 0; i < 3; ++i)
    rpm(i) = std::clamp(wheel_speed_to_motor_rpm(omega(i), plant.params.gear_ratio), -plant.params.max_motor_rpm,
                        plant.params.max_motor_rpm);
  return rpm;
}

Vec3 teleop_torque(const TorquePlant& plant, const PlantState& s, const Vec3& v, double gain) {
  const Vec3 wanted = gain * (model::rotate(s.q(2), v) - s.q_dot);
  // Eq. 17: q_ddot = f + R(phi) T_r(0) M^-1 tau + d.
  const Vec3 rest = wanted - model::drift_term_fast(s.q_dot) - friction_acceleration(plant.params.friction, s.q_dot);
  return plant.body_input.inverse() * model::rotate(-s.q(2), rest);
}

}  // namespace omni::sim
