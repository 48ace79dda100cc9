// State observers: the robot measures only its pose; the controllers need q_dot.
//
// Ideal: pass the true q, q_dot through (the paper's simulation, Sec. 4.1).
// Sliding mode (the robot experiment, Sec. 4.2 and the authors' code): per coordinate a
// sliding-mode differentiator  x_hat_dot = -mu sat((x_hat - x) / xi)  whose output
// v = x_hat_dot is passed through a first-order filter  v_f_dot = v - v_f  (unit gains),
// both integrated by RK4 over one observer period with the measurement held.
#pragma once

#include <Eigen/Dense>

namespace omni::observer {

using Vec3 = Eigen::Vector3d;

struct SlidingModeParams {
  double mu = 5.0;              // differentiator gain (m/s or rad/s)
  double xi = 0.5;              // boundary layer width of sat()
  double filter_gain = 1.0;     // v_f_dot = filter_gain * (v - v_f)
  int substeps = 1;             // RK4 steps per observer period
};

struct SlidingModeState {
  Vec3 x_hat = Vec3::Zero();
  Vec3 v_filtered = Vec3::Zero();
  bool initialised = false;
};

struct Estimate {
  Vec3 q = Vec3::Zero();
  Vec3 q_dot = Vec3::Zero();
};

// One observer period of length dt with measurement `measured` held constant.
// The first call initialises x_hat on the measurement and v_f at zero.
Estimate step(const SlidingModeParams& p, SlidingModeState& state, const Vec3& measured, double dt);

// The ideal observer: the truth, unchanged.
inline Estimate ideal(const Vec3& q, const Vec3& q_dot) { return {q, q_dot}; }

}  // namespace omni::observer
