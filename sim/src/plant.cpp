#include "omni/sim/plant.hpp"

#include <algorithm>
#include <cmath>

namespace omni::sim {

TorquePlant::TorquePlant(const TorquePlantParams& p)
    : params(p),
      inertia_inverse(model::inertia_matrix(p.robot).inverse()),
      body_input(p.slip * (model::wheel_to_body(p.robot, 0.0) * inertia_inverse)),
      force_map(p.slip * model::wheel_to_body(p.robot, 0.0).inverse().transpose()),
      has_payload(p.payload.mass > 0.0) {}

Vec3 saturate_torque(const Vec3& torque, double limit) {
  if (limit <= 0.0) return torque;
  return torque.cwiseMax(-limit).cwiseMin(limit);
}

namespace {
// q_ddot with a payload (see PayloadParams): D(phi)^-1 (T_r^-T tau - c) + f + d.
Vec3 payload_acceleration(const TorquePlant& plant, const Vec3& q, const Vec3& q_dot, const Vec3& torque) {
  const auto& p = plant.params;
  const double mp = p.payload.mass;
  const Vec3 rho = model::rotate(q(2), Vec3(p.payload.offset_x, p.payload.offset_y, 0.0));
  const double m = p.robot.mass + mp;
  const double inertia = p.robot.mass * p.robot.body_radius * p.robot.body_radius / 2.0;  // Eq. 15
  Mat3 d;
  d << m, 0.0, -mp * rho(1), 0.0, m, mp * rho(0), -mp * rho(1), mp * rho(0),
      inertia + mp * (rho(0) * rho(0) + rho(1) * rho(1));
  const Vec3 bias(-mp * q_dot(2) * q_dot(2) * rho(0), -mp * q_dot(2) * q_dot(2) * rho(1), 0.0);
  const Vec3 force = model::rotate(q(2), plant.force_map * torque);  // T_r(phi)^-T tau = R(phi) T_r(0)^-T tau
  return model::drift_term_fast(q_dot) + d.inverse() * (force - bias) +
         friction_acceleration(p.friction, q_dot);
}
}  // namespace

Vec3 friction_acceleration(const FrictionParams& f, const Vec3& q_dot) {
  Vec3 d = -f.viscous.cwiseProduct(q_dot);  // -Xi q_dot (Sec. 4.1)
  for (int i = 0; i < 3; ++i) {
    if (f.coulomb(i) != 0.0) d(i) -= f.coulomb(i) * std::tanh(q_dot(i) / f.coulomb_smoothing);
  }
  return d;
}

Vec3 acceleration(const TorquePlant& plant, const Vec3& q, const Vec3& q_dot, const Vec3& torque) {
  if (plant.has_payload) return payload_acceleration(plant, q, q_dot, torque);
  // Eq. 17: q_ddot = f + T_r M^-1 tau + d, with T_r(phi) = R(phi) T_r(0) (robot_model.hpp).
  return model::drift_term_fast(q_dot) + model::rotate(q(2), plant.body_input * torque) +
         friction_acceleration(plant.params.friction, q_dot);
}

void rk4_step(const TorquePlant& plant, PlantState& s, const Vec3& torque, double h) {
  // Classical fourth-order Runge-Kutta on x = (q, q_dot), input held over the step.
  const Vec3 q0 = s.q, v0 = s.q_dot;
  const Vec3 k1q = v0;
  const Vec3 k1v = acceleration(plant, q0, v0, torque);
  const Vec3 k2q = v0 + 0.5 * h * k1v;
  const Vec3 k2v = acceleration(plant, q0 + 0.5 * h * k1q, k2q, torque);
  const Vec3 k3q = v0 + 0.5 * h * k2v;
  const Vec3 k3v = acceleration(plant, q0 + 0.5 * h * k2q, k3q, torque);
  const Vec3 k4q = v0 + h * k3v;
  const Vec3 k4v = acceleration(plant, q0 + h * k3q, k4q, torque);
  s.q = q0 + (h / 6.0) * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  s.q_dot = v0 + (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

Vec3 effective_disturbance(const TorquePlant& plant, const PlantState& s, const Vec3& torque,
                           const Mat3& model_inertia_inverse) {
  if (plant.has_payload || plant.params.slip != 1.0) {
    // The true acceleration minus what the controller's model predicts (Eq. 17 with M_hat).
    const Vec3 nominal = model::drift_term_fast(s.q_dot) +
                         model::wheel_to_body(plant.params.robot, s.q(2)) * (model_inertia_inverse * torque);
    return acceleration(plant, s.q, s.q_dot, torque) - nominal;
  }
  const Mat3 t_r = model::wheel_to_body(plant.params.robot, s.q(2));
  return t_r * ((plant.inertia_inverse - model_inertia_inverse) * torque) +
         friction_acceleration(plant.params.friction, s.q_dot);
}

WheelSpeedPlant::WheelSpeedPlant(const WheelSpeedPlantParams& p)
    : params(p),
      wheel_to_body0(model::wheel_to_body(p.robot, 0.0)),
      body_to_wheel0(wheel_to_body0.inverse()) {}

double motor_rpm_to_wheel_speed(double rpm, double gear_ratio) {
  return rpm / gear_ratio * (2.0 * M_PI / 60.0);
}
double wheel_speed_to_motor_rpm(double wheel_speed, double gear_ratio) {
  return wheel_speed * gear_ratio * (60.0 / (2.0 * M_PI));
}

namespace {
struct WheelDerivative {
  Vec3 q_dot;
  Vec3 omega_dot;
};
WheelDerivative wheel_derivative(const WheelSpeedPlant& plant, const Vec3& q, const Vec3& omega,
                                 const Vec3& omega_set) {
  const auto& p = plant.params;
  const Vec3 q_dot = p.slip * model::rotate(q(2), plant.wheel_to_body0 * omega);  // Eq. 10 (times slip)
  // Motor speed loop: first-order lag towards the set point, loaded by friction
  // expressed in q-space and mapped to the wheels (T_r^-1).
  const Vec3 load = plant.body_to_wheel0 * model::rotate(-q(2), p.load_friction.cwiseProduct(q_dot));
  return {q_dot, (omega_set - omega) / p.motor_time_constant - load};
}
}  // namespace

void rk4_step(const WheelSpeedPlant& plant, PlantState& s, const Vec3& motor_rpm_setpoint,
              double h) {
  const auto& p = plant.params;
  Vec3 omega_set;
  for (int i = 0; i < 3; ++i) {
    const double rpm = std::clamp(motor_rpm_setpoint(i), -p.max_motor_rpm, p.max_motor_rpm);
    omega_set(i) = motor_rpm_to_wheel_speed(rpm, p.gear_ratio);
  }
  const Vec3 q0 = s.q, w0 = s.wheel_speed;
  const auto k1 = wheel_derivative(plant, q0, w0, omega_set);
  const auto k2 = wheel_derivative(plant, q0 + 0.5 * h * k1.q_dot, w0 + 0.5 * h * k1.omega_dot, omega_set);
  const auto k3 = wheel_derivative(plant, q0 + 0.5 * h * k2.q_dot, w0 + 0.5 * h * k2.omega_dot, omega_set);
  const auto k4 = wheel_derivative(plant, q0 + h * k3.q_dot, w0 + h * k3.omega_dot, omega_set);
  s.q = q0 + (h / 6.0) * (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot);
  s.wheel_speed = w0 + (h / 6.0) * (k1.omega_dot + 2.0 * k2.omega_dot + 2.0 * k3.omega_dot + k4.omega_dot);
  s.q_dot = p.slip * model::rotate(s.q(2), plant.wheel_to_body0 * s.wheel_speed);
}

}  // namespace omni::sim
