// Reference generators: q_d(t), q_d_dot(t), q_d_ddot(t), all analytic.
#pragma once

#include <Eigen/Dense>
#include <string>

namespace omni::trajectory {

using Vec3 = Eigen::Vector3d;

struct ReferencePoint {
  Vec3 q = Vec3::Zero();
  Vec3 q_dot = Vec3::Zero();
  Vec3 q_ddot = Vec3::Zero();
};

enum class Kind { Circle, Lemniscate, RoundedPolygon, PointToPoint, CircleSweep };

// The paper's circle (Sec. 4.1): q_d = [r cos(a t), -r sin(a t), -(a t + pi/2)],
// generalised by a centre and a heading offset (defaults give the paper's exactly).
struct CircleParams {
  double radius = 0.5;
  double angular_rate = 0.20943951023931953;  // a = pi/15 rad/s
  double center_x = 0.0, center_y = 0.0;
  double heading_offset = 1.5707963267948966;  // phi_d = -(a t + heading_offset)
};

// Lemniscate of Gerono (figure eight): x = A sin(w t), y = (A/2) sin(2 w t),
// heading phi_d = heading_initial + heading_rate * t.
struct LemniscateParams {
  double amplitude = 0.5;
  double angular_rate = 0.20943951023931953;
  double center_x = 0.0, center_y = 0.0;
  double heading_initial = 0.0;
  double heading_rate = 0.0;
};

// A regular polygon with circular arcs at its corners, run at constant speed along its
// arc length (position and velocity continuous, acceleration bounded: v^2 / corner_radius).
struct RoundedPolygonParams {
  int sides = 4;
  double side_length = 0.6;     // straight part of each side, m
  double corner_radius = 0.15;  // m
  double speed = 0.1;           // m/s
  double center_x = 0.0, center_y = 0.0;
  double heading_initial = 0.0;
  double heading_rate = 0.0;
};

// A straight move from `start` to `goal` in q = (x, y, phi), with a trapezoidal profile of
// the path length sigma along it (L = ||goal - start||, metres and radians alike): constant
// acceleration to max_speed, cruise, constant deceleration; a triangle when L is too short
// to reach max_speed. Holds `start` before start_time and `goal` after arrival.
struct PointToPointParams {
  Vec3 start = Vec3(0.0, 0.0, 0.0);
  Vec3 goal = Vec3(1.0, 0.5, 0.0);
  double max_speed = 0.2;         // along the path
  double max_acceleration = 0.1;  // along the path
  double start_time = 1.0;        // s
};

// The paper's circle with an angular rate that ramps linearly from initial_rate to
// final_rate over sweep_time, then stays: theta(t) = a0 t + (a1 - a0) t^2 / (2 T) for t <= T.
// q_d = [cx + r cos theta, cy - r sin theta, -(theta + heading_offset)].
struct CircleSweepParams {
  double radius = 0.5;
  double initial_rate = 0.20943951023931953;  // pi/15 rad/s (the paper's)
  double final_rate = 0.8377580409572781;     // 4 pi/15 rad/s
  double sweep_time = 60.0;                   // s
  double center_x = 0.0, center_y = 0.0;
  double heading_offset = 1.5707963267948966;
};

struct TrajectoryParams {
  Kind kind = Kind::Circle;
  // How fast the reference runs through its path: 1 the path's own timing, 0.5 half as fast,
  // 0 holds it where it is. Changeable at run time (TimeWarp).
  double speed = 1.0;
  CircleParams circle;
  LemniscateParams lemniscate;
  RoundedPolygonParams polygon;
  PointToPointParams point_to_point;
  CircleSweepParams circle_sweep;
};

// The path's own timing (speed 1).
ReferencePoint evaluate(const TrajectoryParams& p, double t);

// The path's time tau as a function of the run's time t, for a speed s that changes at
// control periods: tau = tau0 + s (t - t0) since the last change at t0. By the chain rule the
// reference is q_d(tau), s q_d'(tau), s^2 q_d''(tau) (s is constant between changes). With
// speed 1 and no change, tau = t exactly, so the reference is evaluate(p, t) bit for bit.
class TimeWarp {
 public:
  explicit TimeWarp(double speed = 1.0) : speed_(speed) {}
  double speed() const { return speed_; }
  double tau(double t) const { return tau0_ + speed_ * (t - t0_); }
  // From time t on, the path runs at `speed`: tau stays continuous at t.
  void set_speed(double t, double speed) {
    tau0_ = tau(t);
    t0_ = t;
    speed_ = speed;
  }

 private:
  double speed_;
  double t0_ = 0.0, tau0_ = 0.0;
};

// The reference at run time t through the warp (see TimeWarp).
ReferencePoint evaluate(const TrajectoryParams& p, const TimeWarp& warp, double t);
ReferencePoint evaluate(const CircleParams& p, double t);
ReferencePoint evaluate(const LemniscateParams& p, double t);
ReferencePoint evaluate(const RoundedPolygonParams& p, double t);
ReferencePoint evaluate(const PointToPointParams& p, double t);
ReferencePoint evaluate(const CircleSweepParams& p, double t);

const char* kind_name(Kind k);
bool parse_kind(const std::string& name, Kind& out);

}  // namespace omni::trajectory
