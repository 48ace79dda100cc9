// Move-to-start: before the trajectory clock starts, the hardware bridge drives the robot
// from wherever it stands onto the reference's start pose q_d(0), slowly and smoothly.
//
// The path is a minimum-jerk (quintic) blend of x, y and phi together,
//   p(t) = q0 + (q1 - q0) s(t/T),  s(u) = 10 u^3 - 15 u^4 + 6 u^5,
// which starts and ends at rest with zero acceleration. Its peak speed is 1.875 D/T and
// its peak acceleration 5.7735 D/T^2 (D the distance in x/y, or the angle), so T is the
// smallest duration that keeps both under the move's limits. The command closes the loop
// on odometry with a proportional correction,
//   v = p_dot(t) + gain (p(t) - q)       (inertial frame)
// then clamped to max_speed (|(vx, vy)|) and max_rate (|omega|); after T it is the
// correction alone, until q is within tolerance of q1. Pure arithmetic: no clock, no I/O.
#pragma once

#include "omni/hardware/hardware_interface.hpp"

namespace omni::hardware {

struct MoveToStartParams {
  bool enabled = false;
  double max_speed = 0.1;          // m/s, |(vx, vy)| of every command
  double max_rate = 0.3;           // rad/s, |omega| of every command
  double max_accel = 0.2;          // m/s^2, peak of the planned path
  double max_angular_accel = 0.6;  // rad/s^2, peak of the planned path
  double gain = 2.0;               // 1/s, proportional correction on odometry
  double tolerance = 0.01;         // m: arrived when |(x, y) - (x1, y1)| is below this ...
  double angle_tolerance = 0.02;   // rad: ... and |phi - phi1| below this
  double timeout = 120.0;          // robot s: not arrived by then -> stop, latch a fault
};

class MoveToStart {
 public:
  MoveToStart() = default;
  MoveToStart(const MoveToStartParams& params, const Vec3& from, const Vec3& to);
  double duration() const { return duration_; }
  const Vec3& from() const { return from_; }
  const Vec3& goal() const { return to_; }
  // The planned pose and velocity at `t` s after the start (held at the goal after T).
  Vec3 pose(double t) const;
  Vec3 velocity(double t) const;
  // The inertial-frame velocity to command at `t` with the robot measured at `q`.
  Vec3 command(double t, const Vec3& q) const;
  bool arrived(const Vec3& q) const;

 private:
  MoveToStartParams params_;
  Vec3 from_ = Vec3::Zero(), to_ = Vec3::Zero();
  double duration_ = 0.0;
};

}  // namespace omni::hardware
