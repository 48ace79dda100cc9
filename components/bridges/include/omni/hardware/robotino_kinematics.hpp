// Wheel speed set points <-> Robotino body velocities, and the bridge's motion limits.
//
// The controller commands motor rpm (clamped +-3600); Robotino's REST API takes body
// velocities in the robot frame ([vx, vy, omega], m/s, rad/s). Through the gearbox
// (omega_wheel = rpm / gear * 2 pi / 60) and Eq. 10, q_dot = T_r(phi) omega_wheel in the
// inertial frame; rotated into the robot frame, v = R(-phi) q_dot. (T_r(phi) = R(phi) T_r(0),
// so v = T_r(0) omega_wheel for every phi; tests check both ways against the appendix.)
#pragma once

#include "omni/hardware/hardware_interface.hpp"
#include "omni/sim/robot_model.hpp"

namespace omni::hardware {

struct DriveKinematics {
  model::RobotParams robot;
  double gear_ratio = 16.0;       // motor rpm / wheel rpm (Robotino 16:1)
  double max_motor_rpm = 3600.0;  // the controller's clamp; applied again here
};

// Motor rpm set points -> robot-frame body velocity [vx, vy, omega] at heading phi.
Vec3 rpm_to_robot_velocity(const DriveKinematics& k, const Vec3& motor_rpm, double phi);
// Robot-frame body velocity -> motor rpm set points (the inverse; no clamp).
Vec3 robot_velocity_to_rpm(const DriveKinematics& k, const Vec3& robot_velocity, double phi);

// Conservative limits enforced in the bridge before anything reaches the robot.
struct MotionLimits {
  double max_linear_speed = 0.3;    // m/s, |(vx, vy)|
  double max_angular_speed = 1.0;   // rad/s, |omega|
  double max_linear_accel = 0.5;    // m/s^2, |d(vx, vy)/dt|
  double max_angular_accel = 2.0;   // rad/s^2
};

// Speed limits (the xy vector is scaled, keeping its direction) and then acceleration
// limits from `previous` over `dt` robot seconds. Sets *limited when it changed anything.
Vec3 limit_velocity(const MotionLimits& l, const Vec3& wanted, const Vec3& previous, double dt, bool* limited);

}  // namespace omni::hardware
