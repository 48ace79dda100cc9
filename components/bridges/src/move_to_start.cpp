#include "omni/hardware/move_to_start.hpp"

#include <algorithm>
#include <cmath>

namespace omni::hardware {
namespace {
// Peak of s'(u) = 30 u^2 (1 - u)^2 at u = 1/2, and of |s''(u)| = |60 u (1 - u)(1 - 2 u)| at
// u = 1/2 -+ sqrt(3)/6.
constexpr double kPeakSpeed = 1.875;
constexpr double kPeakAccel = 5.773502691896258;

double blend(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double blend_rate(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }
}  // namespace

MoveToStart::MoveToStart(const MoveToStartParams& params, const Vec3& from, const Vec3& to)
    : params_(params), from_(from), to_(to) {
  const double d = std::hypot(to(0) - from(0), to(1) - from(1)), a = std::abs(to(2) - from(2));
  // Plan below the limits (0.8 of them) so the correction has room before the clamp.
  const double v = 0.8 * params.max_speed, w = 0.8 * params.max_rate;
  duration_ = std::max({kPeakSpeed * d / v, kPeakSpeed * a / w, std::sqrt(kPeakAccel * d / params.max_accel),
                        std::sqrt(kPeakAccel * a / params.max_angular_accel), 0.0});
}

Vec3 MoveToStart::pose(double t) const {
  if (duration_ <= 0.0 || t >= duration_) return to_;
  return from_ + (to_ - from_) * blend(std::max(0.0, t) / duration_);
}

Vec3 MoveToStart::velocity(double t) const {
  if (duration_ <= 0.0 || t <= 0.0 || t >= duration_) return Vec3::Zero();
  return (to_ - from_) * (blend_rate(t / duration_) / duration_);
}

Vec3 MoveToStart::command(double t, const Vec3& q) const {
  Vec3 v = velocity(t) + params_.gain * (pose(t) - q);
  const double speed = std::hypot(v(0), v(1));
  if (speed > params_.max_speed) v.head<2>() *= params_.max_speed / speed;
  v(2) = std::clamp(v(2), -params_.max_rate, params_.max_rate);
  return v;
}

bool MoveToStart::arrived(const Vec3& q) const {
  return std::hypot(q(0) - to_(0), q(1) - to_(1)) < params_.tolerance && std::abs(q(2) - to_(2)) < params_.angle_tolerance;
}

}  // namespace omni::hardware
