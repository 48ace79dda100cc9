#include "omni/observer/observer.hpp"

#include <algorithm>

namespace omni::observer {

namespace {
inline double sat(double v) { return std::clamp(v, -1.0, 1.0); }

struct Derivative {
  Vec3 x_hat_dot;
  Vec3 v_dot;
};

Derivative derivative(const SlidingModeParams& p, const Vec3& x_hat, const Vec3& v_f, const Vec3& x) {
  Derivative d;
  for (int i = 0; i < 3; ++i) {
    const double v = -p.mu * sat((x_hat(i) - x(i)) / p.xi);  // sliding-mode differentiator
    d.x_hat_dot(i) = v;
    d.v_dot(i) = p.filter_gain * (v - v_f(i));  // first-order filter of its output
  }
  return d;
}
}  // namespace

Estimate step(const SlidingModeParams& p, SlidingModeState& s, const Vec3& measured, double dt) {
  if (!s.initialised) {
    s.x_hat = measured;
    s.v_filtered.setZero();
    s.initialised = true;
    return {measured, s.v_filtered};
  }
  const double h = dt / p.substeps;
  for (int n = 0; n < p.substeps; ++n) {
    const Vec3 x0 = s.x_hat, v0 = s.v_filtered;
    const auto k1 = derivative(p, x0, v0, measured);
    const auto k2 = derivative(p, x0 + 0.5 * h * k1.x_hat_dot, v0 + 0.5 * h * k1.v_dot, measured);
    const auto k3 = derivative(p, x0 + 0.5 * h * k2.x_hat_dot, v0 + 0.5 * h * k2.v_dot, measured);
    const auto k4 = derivative(p, x0 + h * k3.x_hat_dot, v0 + h * k3.v_dot, measured);
    s.x_hat = x0 + (h / 6.0) * (k1.x_hat_dot + 2.0 * k2.x_hat_dot + 2.0 * k3.x_hat_dot + k4.x_hat_dot);
    s.v_filtered = v0 + (h / 6.0) * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  }
  return {measured, s.v_filtered};
}

}  // namespace omni::observer
