// A teleoperator's input, for every component that follows one (the plant simulator's
// teleoperation, the teleop commander): geometry_msgs/Twist on /<ns>/cmd_vel (REP 103 robot
// frame) and the `teleop.*` keys that shape it.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>

#include "omni/core/messages.hpp"
#include "omni/scenario/params.hpp"
#include "omni/sim/teleop.hpp"

namespace omni::runtime {

// teleop.timeout, teleop.gain, teleop.max_linear_speed, teleop.max_angular_speed.
struct TeleopKeys {
  sim::TeleopLimits limits;
  double timeout = 0.5;  // s (graph time) without a Twist: the teleoperator is gone
  double gain = 5.0;     // 1/s: the torque plant's velocity servo (sim::teleop_torque)
};

inline TeleopKeys load_teleop_keys(const params::ParameterSet& p) {
  using params::Range;
  TeleopKeys t;
  t.timeout = p.get_double("teleop.timeout", Range::open_closed(0.0, 60.0), t.timeout);
  t.gain = p.get_double("teleop.gain", Range::open_closed(0.0, 100.0), t.gain);
  t.limits.max_linear_speed = p.get_double("teleop.max_linear_speed", Range::open_closed(0.0, 5.0), t.limits.max_linear_speed);
  t.limits.max_angular_speed =
      p.get_double("teleop.max_angular_speed", Range::open_closed(0.0, 20.0), t.limits.max_angular_speed);
  return t;
}

// The newest Twist: a non-finite one is dropped and counted, never used; the speed is
// limited (sim::limit_twist) and counted when it was.
class TwistInput {
 public:
  using Clock = std::chrono::steady_clock;
  explicit TwistInput(const sim::TeleopLimits& limits = {}) : limits_(limits) {}

  void on_twist(const geometry_msgs::msg::Twist& t) {
    const model::Vec3 v(t.linear().x(), t.linear().y(), t.angular().z());
    if (!v.allFinite() || !std::isfinite(t.linear().z()) || !std::isfinite(t.angular().x()) ||
        !std::isfinite(t.angular().y())) {
      ++non_finite_;  // counted, never used
      return;
    }
    bool limited = false;
    twist_ = sim::limit_twist(limits_, v, &limited);
    if (limited) ++limited_;
    ++accepted_;
    have_ = true;
    at_ = Clock::now();
  }

  // A Twist came no longer than `timeout` (wall clock) before `now`.
  bool fresh(Clock::time_point now, std::chrono::nanoseconds timeout) const { return have_ && now - at_ <= timeout; }
  bool have() const { return have_; }
  const model::Vec3& twist() const { return twist_; }  // robot frame: vx, vy, omega
  uint64_t accepted() const { return accepted_; }
  uint64_t non_finite() const { return non_finite_; }
  uint64_t limited() const { return limited_; }

 private:
  sim::TeleopLimits limits_;
  model::Vec3 twist_ = model::Vec3::Zero();
  bool have_ = false;
  Clock::time_point at_{};
  uint64_t accepted_ = 0, non_finite_ = 0, limited_ = 0;
};

}  // namespace omni::runtime
