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

ReferencePoint evaluate(const TrajectoryParams& p, double t) {
  switch (p.kind) {
    case Kind::Circle: return evaluate(p.circle, t);
    case Kind::Lemniscate: return evaluate(p.lemniscate, t);
    case Kind::RoundedPolygon: return evaluate(p.polygon, t);
  }
  return {};
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Circle: return "circle";
    case Kind::Lemniscate: return "lemniscate";
    case Kind::RoundedPolygon: return "rounded_polygon";
  }
  return "?";
}

bool parse_kind(const std::string& name, Kind& out) {
  if (name == "circle") { out = Kind::Circle; return true; }
  if (name == "lemniscate") { out = Kind::Lemniscate; return true; }
  if (name == "rounded_polygon") { out = Kind::RoundedPolygon; return true; }
  return false;
}

}  // namespace omni::trajectory
