#include "omni/trajectory/trajectory.hpp"

#include <cmath>

namespace omni::trajectory {

ReferencePoint evaluate(const CircleParams& p, double t) {
  const double a = p.angular_rate, r = p.radius;
  const double c = std::cos(a * t), s = std::sin(a * t);
  ReferencePoint ref;
  ref.q = Vec3(p.center_x + r * c, p.center_y - r * s, -(a * t + p.heading_offset));
  ref.q_dot = Vec3(-r * a * s, -r * a * c, -a);
  ref.q_ddot = Vec3(-r * a * a * c, r * a * a * s, 0.0);
  return ref;
}

ReferencePoint evaluate(const LemniscateParams& p, double t) {
  const double w = p.angular_rate, A = p.amplitude;
  const double s1 = std::sin(w * t), c1 = std::cos(w * t);
  const double s2 = std::sin(2.0 * w * t), c2 = std::cos(2.0 * w * t);
  ReferencePoint ref;
  ref.q = Vec3(p.center_x + A * s1, p.center_y + 0.5 * A * s2, p.heading_initial + p.heading_rate * t);
  ref.q_dot = Vec3(A * w * c1, A * w * c2, p.heading_rate);
  ref.q_ddot = Vec3(-A * w * w * s1, -2.0 * A * w * w * s2, 0.0);
  return ref;
}

ReferencePoint evaluate(const RoundedPolygonParams& p, double t) {
  // The path is the Minkowski sum of a regular polygon (side a, vertices V_k on a circle)
  // and a disc of radius rc: straight sides offset by rc along their outward normal,
  // joined by arcs of angle 2 pi / N around each vertex. Counter-clockwise.
  const int n = p.sides;
  const double a = p.side_length, rc = p.corner_radius, v = p.speed;
  const double turn = 2.0 * M_PI / n;
  const double arc = rc * turn;
  const double segment = a + arc;
  const double perimeter = n * segment;
  const double circum = a / (2.0 * std::sin(M_PI / n));
  double sigma = std::fmod(v * t, perimeter);
  if (sigma < 0) sigma += perimeter;
  int k = static_cast<int>(sigma / segment);
  if (k >= n) k = n - 1;
  const double u = sigma - k * segment;
  // Vertex angles start at -pi/2 - turn/2 so that side 0 is the bottom side, running +x.
  const double theta0 = -M_PI / 2.0 - turn / 2.0;
  auto vertex = [&](int i) {
    const double th = theta0 + turn * i;
    return Eigen::Vector2d(circum * std::cos(th), circum * std::sin(th));
  };
  const Eigen::Vector2d vk = vertex(k), vk1 = vertex(k + 1);
  const Eigen::Vector2d dir = (vk1 - vk) / a;
  const Eigen::Vector2d normal(dir.y(), -dir.x());  // outward for a CCW polygon
  Eigen::Vector2d pos, vel, acc;
  if (u < a) {
    pos = vk + u * dir + rc * normal;
    vel = v * dir;
    acc.setZero();
  } else {
    const double psi = std::atan2(normal.y(), normal.x()) + (u - a) / rc;
    const Eigen::Vector2d radial(std::cos(psi), std::sin(psi));
    pos = vk1 + rc * radial;
    vel = v * Eigen::Vector2d(-radial.y(), radial.x());
    acc = -(v * v / rc) * radial;
  }
  ReferencePoint ref;
  ref.q = Vec3(p.center_x + pos.x(), p.center_y + pos.y(), p.heading_initial + p.heading_rate * t);
  ref.q_dot = Vec3(vel.x(), vel.y(), p.heading_rate);
  ref.q_ddot = Vec3(acc.x(), acc.y(), 0.0);
  return ref;
}

ReferencePoint evaluate(const PointToPointParams& p, double t) {
  const Vec3 delta = p.goal - p.start;
  const double length = delta.norm();
  ReferencePoint ref;
  ref.q = p.start;
  if (length == 0.0) return ref;
  const Vec3 dir = delta / length;
  const double v = p.max_speed, a = p.max_acceleration;
  // Trapezoid: accelerate for t_a, cruise for t_c, decelerate for t_a (triangle if t_c < 0).
  double t_a = v / a, peak = v;
  if (a * t_a * t_a > length) {  // the two ramps alone would overshoot: triangle profile
    t_a = std::sqrt(length / a);
    peak = a * t_a;
  }
  const double t_c = (length - a * t_a * t_a) / peak;
  const double tau = t - p.start_time;
  double sigma = 0.0, sigma_dot = 0.0, sigma_ddot = 0.0;
  if (tau <= 0.0) {
    sigma = 0.0;
  } else if (tau < t_a) {
    sigma = 0.5 * a * tau * tau;
    sigma_dot = a * tau;
    sigma_ddot = a;
  } else if (tau < t_a + t_c) {
    sigma = 0.5 * a * t_a * t_a + peak * (tau - t_a);
    sigma_dot = peak;
  } else if (tau < 2.0 * t_a + t_c) {
    const double r = 2.0 * t_a + t_c - tau;  // time left
    sigma = length - 0.5 * a * r * r;
    sigma_dot = a * r;
    sigma_ddot = -a;
  } else {
    sigma = length;
  }
  ref.q = p.start + sigma * dir;
  ref.q_dot = sigma_dot * dir;
  ref.q_ddot = sigma_ddot * dir;
  return ref;
}

ReferencePoint evaluate(const CircleSweepParams& p, double t) {
  const double a0 = p.initial_rate, a1 = p.final_rate, T = p.sweep_time, r = p.radius;
  double theta, rate, accel;
  if (t <= T) {
    const double alpha = (a1 - a0) / T;
    theta = a0 * t + 0.5 * alpha * t * t;
    rate = a0 + alpha * t;
    accel = alpha;
  } else {
    theta = 0.5 * (a0 + a1) * T + a1 * (t - T);
    rate = a1;
    accel = 0.0;
  }
  const double c = std::cos(theta), s = std::sin(theta);
  ReferencePoint ref;
  ref.q = Vec3(p.center_x + r * c, p.center_y - r * s, -(theta + p.heading_offset));
  ref.q_dot = Vec3(-r * rate * s, -r * rate * c, -rate);
  ref.q_ddot = Vec3(-r * accel * s - r * rate * rate * c, -r * accel * c + r * rate * rate * s, -accel);
  return ref;
}

ReferencePoint evaluate(const TrajectoryParams& p, double t) {
  switch (p.kind) {
    case Kind::Circle: return evaluate(p.circle, t);
    case Kind::Lemniscate: return evaluate(p.lemniscate, t);
    case Kind::RoundedPolygon: return evaluate(p.polygon, t);
    case Kind::PointToPoint: return evaluate(p.point_to_point, t);
    case Kind::CircleSweep: return evaluate(p.circle_sweep, t);
  }
  return {};
}

ReferencePoint evaluate(const TrajectoryParams& p, const TimeWarp& warp, double t) {
  ReferencePoint r = evaluate(p, warp.tau(t));
  const double s = warp.speed();
  r.q_dot *= s;
  r.q_ddot *= s * s;
  return r;
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Circle: return "circle";
    case Kind::Lemniscate: return "lemniscate";
    case Kind::RoundedPolygon: return "rounded_polygon";
    case Kind::PointToPoint: return "point_to_point";
    case Kind::CircleSweep: return "circle_sweep";
  }
  return "?";
}

bool parse_kind(const std::string& name, Kind& out) {
  if (name == "circle") { out = Kind::Circle; return true; }
  if (name == "lemniscate") { out = Kind::Lemniscate; return true; }
  if (name == "rounded_polygon") { out = Kind::RoundedPolygon; return true; }
  if (name == "point_to_point") { out = Kind::PointToPoint; return true; }
  if (name == "circle_sweep") { out = Kind::CircleSweep; return true; }
  return false;
}

}  // namespace omni::trajectory
