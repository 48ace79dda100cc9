// my_pid: a PID controller built outside the omni tree, as a component library. The law of
// `controller.type: pid`, with the same keys: per coordinate v = -Kp e - Ki int(e) - Kd e_dot
// (+ q_d_ddot - f with pid.feedforward), mapped to wheel torques as in Eq. 18:
// tau = M_hat T_r^-1 v. The runtime's controller host does the rest: inputs, outputs, the
// lockstep protocol, watchdogs, diagnostics and the run log (omni/runtime/controller_host.hpp).
#include <omni/controller/controller.hpp>
#include <omni/runtime/controller_host.hpp>
#include <omni/scenario/scenario.hpp>
#include <omni/sim/robot_model.hpp>

namespace {

using omni::model::Vec3;
using omni::params::ParameterSet;
using omni::params::Range;

struct PidConfig {
  omni::control::ControllerParams model;  // robot, M_hat, lambda, limits, torque to speed
  Vec3 kp{1.0, 1.0, 1.0}, ki{0.5, 0.5, 0.5}, kd{2.0, 2.0, 2.0}, integral_limit{10.0, 10.0, 10.0};
  bool feedforward = true;
};

Vec3 gains(const ParameterSet& p, const std::string& key, Range range, const Vec3& fallback) {
  const auto v = p.get_doubles(key, 3, range, std::vector<double>{fallback(0), fallback(1), fallback(2)});
  return Vec3(v[0], v[1], v[2]);
}

// One loader for on_configure and `omni launch --check`: every key validated here.
PidConfig load_config(const ParameterSet& p) {
  p.get_string("type", {"pid"}, "pid");  // a file written for controller.type: pid reads the same
  PidConfig c;
  c.model = omni::scenario::load_controller_model(p);
  c.kp = gains(p, "pid.kp", Range::closed(0.0, 1e4), c.kp);
  c.ki = gains(p, "pid.ki", Range::closed(0.0, 1e4), c.ki);
  c.kd = gains(p, "pid.kd", Range::closed(0.0, 1e4), c.kd);
  c.integral_limit = gains(p, "pid.integral_limit", Range::open_closed(0.0, 1e6), c.integral_limit);
  c.feedforward = p.get_bool("pid.feedforward", c.feedforward);
  return c;
}

class Pid final : public omni::runtime::ControlLaw {
 public:
  explicit Pid(const PidConfig& c) : c_(c), model_(c.model) {}

  omni::control::ControllerOutput step(const omni::trajectory::ReferencePoint& ref,
                                       const omni::observer::Estimate& est, double dt) override {
    omni::control::ControllerOutput out;
    out.error = est.q - ref.q;  // q~ = q - q_d
    out.error_dot = est.q_dot - ref.q_dot;
    out.combined_error = out.error_dot + c_.model.lambda.cwiseProduct(out.error);  // s (Eq. 20), logged
    const Vec3 f = omni::model::drift_term_fast(est.q_dot);  // T_r_dot T_r^-1 q_dot
    out.d_hat = c_.ki.cwiseProduct(integral_);  // the integral action: its estimate of d
    Vec3 v = -c_.kp.cwiseProduct(out.error) - out.d_hat - c_.kd.cwiseProduct(out.error_dot);
    if (c_.feedforward) v += ref.q_ddot - f;
    out.torque = model_.torque_map * omni::model::rotate(-est.q(2), v);  // Eq. 18's mapping
    integral_ = (integral_ + dt * out.error).cwiseMax(-c_.integral_limit).cwiseMin(c_.integral_limit);
    out.torque = out.torque.cwiseMax(-c_.model.torque_limit).cwiseMin(c_.model.torque_limit);
    out.wheel_speed_rpm = omni::control::torque_to_speed(c_.model.torque_to_speed, filter_, out.torque, dt);
    return out;
  }

 private:
  PidConfig c_;
  omni::control::Controller model_;  // M_hat T_r(0)^-1 from the robot and inertia_scale
  Vec3 integral_ = Vec3::Zero(), filter_ = Vec3::Zero();
};

}  // namespace

OMNI_REGISTER_CONTROL_LAW(Pid, load_config, "my_pid", "controller",
                          "PID controller (an example component library): reference + state_estimate -> wheel_command");
