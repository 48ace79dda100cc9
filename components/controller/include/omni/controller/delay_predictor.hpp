// Delay compensation (docs/robot.md "Delay-aware control"): the pose at the step's time
// from a pose measured `age` earlier, a Smith-predictor step built from the commands this
// controller already sent:
//
//   q(t_k) = q(t_a) + integral_{t_a}^{t_k + lead} q_dot_m(t) dt,   q_dot_m = T_r(phi_a) omega_m  (Eq. 10)
//
// t_a the pose's acquisition time (its stamp), omega_m the model wheel speeds: the set point
// of step j (rpm_j / gear_ratio) acts from t_j + lead (the command's own way to the robot),
// the wheels follow it with a first-order lag (motor_lag); phi_a the measured heading
// (constant over the horizon: at most max_horizon). The prediction adds only what happened
// after the measurement, so what the model does not know (friction, slip) costs an error
// of (model velocity error) x horizon, not a drift. Algorithm layer: no DDS, no clock.
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>

#include "omni/sim/robot_model.hpp"

namespace omni::control {

struct DelayPredictorParams {
  model::RobotParams robot;
  double gear_ratio = 16.0;   // motor rpm per wheel rpm
  double motor_lag = 0.1;     // s: the wheels' first-order response to a set point
  double max_horizon = 0.5;   // s: never predicted further than this
};

class DelayPredictor {
 public:
  explicit DelayPredictor(DelayPredictorParams p = {}) : p_(p) {}

  // A new measurement (stamp, q): a repeat of the newest (same stamp) adds nothing.
  void measured(double stamp, const model::Vec3& q) {
    if (have_ && stamp <= stamp_ + 1e-9) return;
    q_ = q;
    stamp_ = stamp;
    have_ = true;
  }
  // The motor rpm set points commanded at step time t.
  void commanded(double t, const model::Vec3& rpm) {
    commands_.push_back({t, rpm * (2.0 * M_PI / 60.0 / p_.gear_ratio)});
    while (commands_.size() > 2 && commands_[1].t < t - kHistory) commands_.pop_front();
  }

  // The pose at step time t from the newest measurement, with the command's way to the
  // robot `lead` (s).
  model::Vec3 predict(double t, double lead) const {
    if (!have_) return model::Vec3::Zero();
    const double horizon = std::min(std::max(0.0, t - stamp_) + std::max(0.0, lead), p_.max_horizon);
    if (horizon <= 0.0 || commands_.empty()) return q_;
    return q_ + model_integral(stamp_, stamp_ + horizon, lead);
  }

 private:
  static constexpr double kHistory = 2.0;  // s of commands kept
  static constexpr double kStep = 0.005;   // s: the model's integration step

  // The wheel speed set point in effect at time t (the command of the newest step j with
  // t_j + lead <= t; 0 before the first).
  model::Vec3 set_point(double t, double lead) const {
    model::Vec3 w = model::Vec3::Zero();
    for (const auto& c : commands_) {
      if (c.t + lead > t + 1e-12) break;
      w = c.omega;
    }
    return w;
  }
  // integral_{from}^{to} q_dot_m dt, the model run from 5 lags before `from` (it has
  // forgotten its start by then).
  model::Vec3 model_integral(double from, double to, double lead) const {
    const double start = from - 5.0 * p_.motor_lag - kStep;
    model::Vec3 w = set_point(start, lead);
    const double a = p_.motor_lag > 0.0 ? std::min(1.0, kStep / p_.motor_lag) : 1.0;
    double t = start;
    for (; t + kStep <= from; t += kStep) w += a * (set_point(t, lead) - w);
    model::Vec3 sum_w = model::Vec3::Zero();
    for (; t < to - 1e-12; t += kStep) {
      const double h = std::min(kStep, to - t);
      w += a * (h / kStep) * (set_point(t, lead) - w);
      sum_w += w * h;
    }
    return model::wheel_to_body(p_.robot, q_(2)) * sum_w;  // T_r(phi) is linear in omega
  }

  struct Command {
    double t;
    model::Vec3 omega;  // wheel speed set points, rad/s
  };
  DelayPredictorParams p_;
  std::deque<Command> commands_;
  bool have_ = false;
  double stamp_ = 0.0;
  model::Vec3 q_ = model::Vec3::Zero();
};

}  // namespace omni::control
