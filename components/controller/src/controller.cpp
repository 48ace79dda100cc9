#include "omni/controller/controller.hpp"

#include <algorithm>
#include <cmath>

namespace omni::control {

const char* kind_name(ControllerKind k) {
  return k == ControllerKind::Conventional ? "conventional" : "intelligent";
}

bool parse_kind(const std::string& name, ControllerKind& out) {
  if (name == "conventional" || name == "computed_torque") { out = ControllerKind::Conventional; return true; }
  if (name == "intelligent") { out = ControllerKind::Intelligent; return true; }
  return false;
}

RbfNetwork make_network(const RbfShape& shape, double gamma) {
  RbfNetwork net;
  net.neurons = shape.neurons;
  for (int j = 0; j < shape.neurons; ++j) {
    net.centre[j] = gamma * shape.centre_over_gamma[j];
    net.inverse_width[j] = 1.0 / (gamma * shape.width_over_gamma[j]);
  }
  return net;
}

void activations(const RbfNetwork& net, double s, std::array<double, kMaxNeurons>& out) {
  for (int j = 0; j < net.neurons; ++j) {
    const double z = (s - net.centre[j]) * net.inverse_width[j];
    out[j] = std::exp(-0.5 * z * z);  // Gaussian neuron (Sec. 4.1)
  }
}

Controller::Controller(const ControllerParams& p)
    : params(p),
      model_inertia(p.inertia_scale * model::inertia_matrix(p.robot)),
      model_inertia_inverse(model_inertia.inverse()),
      torque_map(model_inertia * model::wheel_to_body(p.robot, 0.0).inverse()) {
  for (int i = 0; i < 3; ++i) networks[i] = make_network(p.shape, p.gamma(i));
}

void update_weights(std::array<double, kMaxNeurons>& w, int neurons,
                    const std::array<double, kMaxNeurons>& psi, double s, double eta, double mu,
                    double dt, bool projection) {
  double norm2 = 0.0;
  const double k = dt * eta * s;  // Euler step of w_dot = eta s psi (Eq. 24, inner case)
  for (int j = 0; j < neurons; ++j) {
    w[j] += k * psi[j];
    norm2 += w[j] * w[j];
  }
  if (projection && norm2 > mu * mu) {
    // Outside the ball W = {w : ||w|| <= mu}: bring w back radially onto its boundary.
    const double scale = mu / std::sqrt(norm2);
    for (int j = 0; j < neurons; ++j) w[j] *= scale;
  }
}

Vec3 torque_to_speed(const TorqueToSpeedParams& p, Vec3& filter_state, const Vec3& torque, double dt) {
  Vec3 rpm;
  if (p.mode == TorqueToSpeedParams::Mode::Gain) {
    rpm = p.gain * torque;
  } else {
    // y_dot = a tau - b y, tau held over dt: exact zero-order-hold solution.
    const double decay = std::exp(-p.filter_pole * dt);
    const Vec3 target = (p.filter_input_gain / p.filter_pole) * torque;
    filter_state = target + (filter_state - target) * decay;
    rpm = filter_state * (p.gain * p.filter_pole / p.filter_input_gain);
  }
  for (int i = 0; i < 3; ++i) rpm(i) = std::clamp(rpm(i), -p.clamp_rpm, p.clamp_rpm);
  return rpm;
}

ControllerOutput step(const Controller& c, ControllerState& state,
                      const trajectory::ReferencePoint& ref, const observer::Estimate& est,
                      double dt) {
  const ControllerParams& p = c.params;
  ControllerOutput out;
  out.error = est.q - ref.q;              // q~ = q - q_d
  out.error_dot = est.q_dot - ref.q_dot;
  out.combined_error = out.error_dot + p.lambda.cwiseProduct(out.error);  // Eq. 20

  std::array<std::array<double, kMaxNeurons>, 3> psi;
  if (p.kind == ControllerKind::Intelligent) {
    for (int i = 0; i < 3; ++i) {
      const RbfNetwork& net = c.networks[i];
      activations(net, out.combined_error(i), psi[i]);
      double d = 0.0;
      for (int j = 0; j < net.neurons; ++j) d += state.weights[i][j] * psi[i][j];  // Eq. 22
      out.d_hat(i) = d;
    }
  }

  // f = T_r_dot T_r^-1 q_dot and T_r^-1 = T_r(0)^-1 R(-phi): closed forms of robot_model.hpp.
  const Vec3 f = model::drift_term_fast(est.q_dot);
  const Vec3 v = -f - out.d_hat + ref.q_ddot - 2.0 * p.lambda.cwiseProduct(out.error_dot) -
                 p.lambda.cwiseProduct(p.lambda).cwiseProduct(out.error);
  out.torque = c.torque_map * model::rotate(-est.q(2), v);  // Eq. 18: M_hat T_r^-1 v

  if (p.kind == ControllerKind::Intelligent) {
    for (int i = 0; i < 3; ++i) {
      const int n = c.networks[i].neurons;
      update_weights(state.weights[i], n, psi[i], out.combined_error(i), p.eta(i),
                     p.weight_bound(i), dt, p.projection);  // Eq. 24
      double norm2 = 0.0;
      for (int j = 0; j < n; ++j) norm2 += state.weights[i][j] * state.weights[i][j];
      out.weight_norm(i) = std::sqrt(norm2);
    }
  }
  out.wheel_speed_rpm = torque_to_speed(p.torque_to_speed, state.filter_output, out.torque, dt);
  return out;
}

}  // namespace omni::control
