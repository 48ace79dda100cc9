// Plant models of the omnidirectional robot and their RK4 integration.
//
// Torque-driven plant (the paper's numerical study, Sec. 4.1): Eq. 17,
//   q_ddot = f + T_r M^-1 tau + d,   f = T_r_dot T_r^-1 q_dot,
// with the true inertia M in the plant and the friction of the study, d = -Xi q_dot
// (plus optional Coulomb friction). The inertia error Delta_M of the paper's
// d = Delta_M q_ddot - Xi q_dot arises because the controller uses M_hat != M.
//
// Wheel-speed-driven plant (the real Robotino): the robot takes motor rpm set points;
// its own speed loops follow them with a first-order lag, and the body moves by
// Eq. 10, q_dot = T_r(phi) omega.
//
// State lives in plain structs; the step functions are pure (Drake-style).
#pragma once

#include "omni/sim/robot_model.hpp"

namespace omni::sim {

using model::Mat3;
using model::Vec3;

struct FrictionParams {
  Vec3 viscous{5.0, 4.0, 12.0};  // Xi of Sec. 4.1, applied as -Xi q_dot
  Vec3 coulomb{0.0, 0.0, 0.0};   // optional -c sign(q_dot), smoothed over coulomb_smoothing
  double coulomb_smoothing = 1e-3;  // velocity (m/s, rad/s) over which sign() is smoothed by tanh
};

struct PlantState {
  Vec3 q = Vec3::Zero();      // x, y, phi (phi unwrapped)
  Vec3 q_dot = Vec3::Zero();
  Vec3 wheel_speed = Vec3::Zero();  // omega, rad/s: state of the wheel-speed plant only
};

// ---------------------------------------------------------------- torque plant
struct TorquePlantParams {
  model::RobotParams robot;
  FrictionParams friction;
};

// Precomputed constants of the torque plant (M^-1 is constant, see Appendix).
struct TorquePlant {
  TorquePlantParams params;
  Mat3 inertia_inverse;
  Mat3 body_input;  // T_r(0) M^-1: q_ddot = f + R(phi) body_input tau + d
  explicit TorquePlant(const TorquePlantParams& p);
};

// d of Eq. 17 as the plant applies it: the friction forces.
Vec3 friction_acceleration(const FrictionParams& f, const Vec3& q_dot);

// q_ddot of Eq. 17 for a given torque.
Vec3 acceleration(const TorquePlant& plant, const Vec3& q, const Vec3& q_dot, const Vec3& torque);

// One classical RK4 step of size h with the torque held constant.
void rk4_step(const TorquePlant& plant, PlantState& state, const Vec3& torque, double h);

// The lumped disturbance the controller's model sees (Eq. 17 written with M_hat):
// q_ddot = f + T_r M_hat^-1 tau + d_eff, so d_eff = T_r (M^-1 - M_hat^-1) tau + friction.
Vec3 effective_disturbance(const TorquePlant& plant, const PlantState& state, const Vec3& torque,
                           const Mat3& model_inertia_inverse);

// --------------------------------------------------------------- wheel-speed plant
struct WheelSpeedPlantParams {
  model::RobotParams robot;
  double gear_ratio = 16.0;        // motor rpm / wheel rpm (Robotino gearbox 16:1)
  double motor_time_constant = 0.1;  // s: lag of the robot's own motor speed loops
  double max_motor_rpm = 3600.0;   // the motor set point clamp of the robot
  // Friction felt by the speed loops, as an acceleration -load q_dot in q-space
  // (a stiff speed loop rejects most of the paper's friction: default 10 % of Xi).
  Vec3 load_friction{0.5, 0.4, 1.2};
};

struct WheelSpeedPlant {
  WheelSpeedPlantParams params;
  Mat3 wheel_to_body0;  // T_r(0); T_r(phi) = R(phi) T_r(0)
  Mat3 body_to_wheel0;  // T_r(0)^-1
  explicit WheelSpeedPlant(const WheelSpeedPlantParams& p);
};

// Wheel angular speed (rad/s) from a motor set point (rpm) through the gearbox.
double motor_rpm_to_wheel_speed(double rpm, double gear_ratio);
double wheel_speed_to_motor_rpm(double wheel_speed, double gear_ratio);

// One RK4 step of the wheel-speed plant with the rpm set points held constant.
// State: q, omega; q_dot is kept consistent (q_dot = T_r(phi) omega).
void rk4_step(const WheelSpeedPlant& plant, PlantState& state, const Vec3& motor_rpm_setpoint,
              double h);

}  // namespace omni::sim
