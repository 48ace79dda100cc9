#include "omni/hardware/robotino_kinematics.hpp"

#include <algorithm>
#include <cstdio>

#include "omni/sim/plant.hpp"

namespace omni::hardware {

Vec3 rpm_to_robot_velocity(const DriveKinematics& k, const Vec3& motor_rpm, double phi) {
  Vec3 omega;
  for (int i = 0; i < 3; ++i) {
    const double rpm = std::clamp(motor_rpm(i), -k.max_motor_rpm, k.max_motor_rpm);
    omega(i) = sim::motor_rpm_to_wheel_speed(rpm, k.gear_ratio);
  }
  const Vec3 q_dot = model::wheel_to_body(k.robot, phi) * omega;  // Eq. 10, inertial frame
  return model::rotate(-phi, q_dot);                               // into the robot frame
}

Vec3 robot_velocity_to_rpm(const DriveKinematics& k, const Vec3& robot_velocity, double phi) {
  const Vec3 q_dot = model::rotate(phi, robot_velocity);
  const Vec3 omega = model::body_to_wheel(k.robot, phi) * q_dot;
  Vec3 rpm;
  for (int i = 0; i < 3; ++i) rpm(i) = sim::wheel_speed_to_motor_rpm(omega(i), k.gear_ratio);
  return rpm;
}

Vec3 limit_velocity(const MotionLimits& l, const Vec3& wanted, const Vec3& previous, double dt, bool* limited) {
  Vec3 v = wanted;
  bool cut = false;
  const double speed = std::hypot(v(0), v(1));
  if (speed > l.max_linear_speed) {
    v.head<2>() *= l.max_linear_speed / speed;
    cut = true;
  }
  if (std::abs(v(2)) > l.max_angular_speed) {
    v(2) = std::copysign(l.max_angular_speed, v(2));
    cut = true;
  }
  if (dt > 0.0) {
    const Eigen::Vector2d dv = v.head<2>() - previous.head<2>();
    const double max_dv = l.max_linear_accel * dt;
    if (dv.norm() > max_dv) {
      v.head<2>() = previous.head<2>() + dv * (max_dv / dv.norm());
      cut = true;
    }
    const double dw = v(2) - previous(2), max_dw = l.max_angular_accel * dt;
    if (std::abs(dw) > max_dw) {
      v(2) = previous(2) + std::copysign(max_dw, dw);
      cut = true;
    }
  }
  if (limited) *limited = cut;
  return v;
}

std::string HardwareStatus::summary() const {
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "fault %s, %llu reads ok, %llu writes ok, %llu timeouts, %llu http errors, %llu connection errors, %llu malformed, "
                "%llu non-finite, %llu odometry seq gaps, %llu stale reads (%llu too old), %llu limited, %llu zero commands; "
                "round trip %.1f +- %.1f ms, request timeout %.0f ms, pose age limit %.0f ms",
                fault_name(fault), (unsigned long long)reads_ok, (unsigned long long)writes_ok,
                (unsigned long long)timeouts, (unsigned long long)http_errors,
                (unsigned long long)connection_errors, (unsigned long long)malformed,
                (unsigned long long)non_finite, (unsigned long long)seq_gaps, (unsigned long long)stale_reads,
                (unsigned long long)too_old, (unsigned long long)limited, (unsigned long long)zero_commands, round_trip_ms,
                round_trip_dev_ms, request_timeout_ms, 1e3 * pose_age_limit);
  return buf;
}

}  // namespace omni::hardware
