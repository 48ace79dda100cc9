// Teleoperation of the simulated robot from a body velocity (geometry_msgs/Twist on
// /<ns>/cmd_vel, REP 103 robot frame: x forward, y left, z up). Pure functions: the plant
// component calls them once per control period with the newest command.
#pragma once

#include "omni/sim/plant.hpp"

namespace omni::sim {

struct TeleopLimits {
  double max_linear_speed = 0.5;   // m/s, |(vx, vy)|
  double max_angular_speed = 1.5;  // rad/s, |omega|
};

// Speed limits: the xy vector is scaled (keeping its direction), omega clamped. Sets
// *limited when anything changed.
Vec3 limit_twist(const TeleopLimits& limits, const Vec3& robot_velocity, bool* limited);

// Wheel-speed plant: motor set points (rpm) for a robot-frame velocity v. Eq. 10 with
// T_r(phi) = R(phi) T_r(0) and q_dot = R(phi) v gives omega = T_r(0)^-1 v, for every phi;
// then the gearbox. Clamped to the plant's max_motor_rpm as the robot would.
Vec3 teleop_motor_rpm(const WheelSpeedPlant& plant, const Vec3& robot_velocity);

// Torque plant: a velocity servo held over one control period. Wanted acceleration
// a = gain (R(phi) v - q_dot); Eq. 17 solved for tau with the plant's own drift term f
// and friction as feed-forward: tau = (T_r(0) M^-1)^-1 R(-phi) (a - f - d_friction).
Vec3 teleop_torque(const TorquePlant& plant, const PlantState& state, const Vec3& robot_velocity, double gain);

}  // namespace omni::sim
