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
  long period = 0;  // control periods advanced so far: time-dependent conditions (step changes) key on it
};

// A point mass carried by the robot at `offset` (body frame, m) from the wheel centre.
// With the payload the true q-space inertia is configuration dependent (Newton-Euler on
// body + point mass, rho = R(phi) offset, J the 90 degree rotation):
//   D(phi) q_ddot + c = T_r^-T tau,
//   D = [[m, 0, -m_p rho_y], [0, m, m_p rho_x], [-m_p rho_y, m_p rho_x, I_r + m_p |rho|^2]],
//   c = -m_p phi_dot^2 [rho_x, rho_y, 0],    m = m_r + m_p, I_r = m_r R_r^2 / 2 (Eq. 15).
// For m_p = 0, D^-1 T_r^-T = T_r M^-1 (M = T_r^T D T_r): Eq. 17 exactly.
struct PayloadParams {
  double mass = 0.0;           // m_p, kg (0: no payload, the paper's plant)
  double offset_x = 0.0;       // body frame, m
  double offset_y = 0.0;
};

// ---------------------------------------------------------------- torque plant
struct TorquePlantParams {
  model::RobotParams robot;
  FrictionParams friction;
  PayloadParams payload;
  // Wheel slip: the fraction of the wheel force the floor transmits to the body
  // (1: rolling without slipping, the assumption behind Eq. 1).
  double slip = 1.0;
  double torque_limit = 0.0;  // |tau_i| the motors can deliver (0: unlimited)
};

// Precomputed constants of the torque plant (M^-1 is constant, see Appendix).
struct TorquePlant {
  TorquePlantParams params;
  Mat3 inertia_inverse;
  Mat3 body_input;  // slip T_r(0) M^-1: q_ddot = f + R(phi) body_input tau + d
  Mat3 force_map;   // slip T_r(0)^-T: generalised force R(phi) force_map tau (payload path)
  bool has_payload = false;
  explicit TorquePlant(const TorquePlantParams& p);
};

// The motors' torque limit: each |tau_i| clamped to `limit` (limit <= 0: unchanged).
Vec3 saturate_torque(const Vec3& torque, double limit);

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
  double slip = 1.0;  // wheel slip: q_dot = slip T_r(phi) omega (1: Eq. 10, no slip)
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
