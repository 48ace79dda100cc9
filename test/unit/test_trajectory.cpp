#include <gtest/gtest.h>

#include <cmath>

#include "omni/trajectory/trajectory.hpp"

using namespace omni::trajectory;

namespace {
void expect_derivatives_consistent(const TrajectoryParams& p, double t0, double t1, double tol) {
  const double h = 1e-5;
  for (double t = t0; t < t1; t += 0.37) {
    const auto a = evaluate(p, t - h), b = evaluate(p, t + h), c = evaluate(p, t);
    EXPECT_LT(((b.q - a.q) / (2 * h) - c.q_dot).norm(), tol) << kind_name(p.kind) << " t " << t;
    EXPECT_LT(((b.q_dot - a.q_dot) / (2 * h) - c.q_ddot).norm(), tol) << kind_name(p.kind) << " t " << t;
  }
}
}  // namespace

TEST(Trajectory, PaperCircle) {
  TrajectoryParams p;  // defaults: the paper's circle
  const double a = M_PI / 15, r = 0.5;
  for (double t : {0.0, 1.3, 17.0, 59.9}) {
    const auto ref = evaluate(p, t);
    EXPECT_NEAR(ref.q(0), r * std::cos(a * t), 1e-15);
    EXPECT_NEAR(ref.q(1), -r * std::sin(a * t), 1e-15);
    EXPECT_NEAR(ref.q(2), -(a * t + M_PI / 2), 1e-14);
  }
  // Values logged by the authors at t = 0 (reference-data, row 1).
  const auto ref0 = evaluate(p, 0.0);
  EXPECT_NEAR(ref0.q_dot(1), -0.104720, 1e-6);
  EXPECT_NEAR(ref0.q_dot(2), -0.209440, 1e-6);
  EXPECT_NEAR(ref0.q_ddot(0), -0.021932, 1e-6);
  expect_derivatives_consistent(p, 0.0, 60.0, 1e-8);
}

TEST(Trajectory, LemniscateDerivatives) {
  TrajectoryParams p;
  p.kind = Kind::Lemniscate;
  p.lemniscate.heading_rate = 0.1;
  expect_derivatives_consistent(p, 0.0, 60.0, 1e-8);
  // Figure eight: crosses the centre twice per period.
  EXPECT_NEAR(evaluate(p, 0.0).q.head<2>().norm(), 0.0, 1e-15);
  EXPECT_NEAR(evaluate(p, M_PI / p.lemniscate.angular_rate).q.head<2>().norm(), 0.0, 1e-12);
}

TEST(Trajectory, RoundedPolygonIsContinuousAndBounded) {
  TrajectoryParams p;
  p.kind = Kind::RoundedPolygon;
  auto& g = p.polygon;
  const double perimeter = g.sides * (g.side_length + g.corner_radius * 2 * M_PI / g.sides);
  const double period = perimeter / g.speed;
  const double dt = 1e-3;
  double max_jump = 0, max_acc = 0;
  for (double t = 0; t < 2 * period; t += dt) {
    const auto a = evaluate(p, t), b = evaluate(p, t + dt);
    max_jump = std::max(max_jump, (b.q - a.q).norm());
    EXPECT_NEAR(a.q_dot.head<2>().norm(), g.speed, 1e-12);  // constant speed
    max_acc = std::max(max_acc, a.q_ddot.norm());
  }
  EXPECT_LT(max_jump, g.speed * dt * 1.0001);  // no jumps in position
  EXPECT_NEAR(max_acc, g.speed * g.speed / g.corner_radius, 1e-12);
  // Closed: one perimeter later the robot is back.
  EXPECT_LT((evaluate(p, 3.0).q - evaluate(p, 3.0 + period).q).norm(), 1e-9);
  // Velocity is continuous across the straight/arc transitions (derivative check away from them).
  const auto start = evaluate(p, 0.0);
  EXPECT_NEAR(start.q_dot(1), 0.0, 1e-12);  // side 0 runs along +x
  EXPECT_GT(start.q_dot(0), 0.0);
}

// The run-time speed (TimeWarp): speed 1 is the path's own timing bit for bit; a change keeps
// the path continuous (no jump in q_d) and scales q_d_dot by s and q_d_ddot by s^2, which a
// finite difference of the warped reference confirms; speed 0 holds the reference.
TEST(Trajectory, TimeWarpScalesThePathAndKeepsItContinuous) {
  for (Kind kind : {Kind::Circle, Kind::Lemniscate, Kind::RoundedPolygon, Kind::PointToPoint, Kind::CircleSweep}) {
    TrajectoryParams p;
    p.kind = kind;
    const TimeWarp unit;
    for (double t : {0.0, 0.1, 7.3, 59.9}) {
      const auto a = evaluate(p, t), b = evaluate(p, unit, t);
      EXPECT_TRUE(a.q == b.q && a.q_dot == b.q_dot && a.q_ddot == b.q_ddot) << kind_name(kind) << " t " << t;
    }
    TimeWarp w;
    w.set_speed(10.0, 0.5);
    EXPECT_DOUBLE_EQ(w.tau(10.0), 10.0);
    EXPECT_DOUBLE_EQ(w.tau(20.0), 15.0);
    w.set_speed(20.0, 1.7);  // from t = 20 on (a warp runs forward)
    EXPECT_DOUBLE_EQ(w.tau(20.0), 15.0);
    EXPECT_DOUBLE_EQ(w.tau(30.0), 32.0);
    // Continuous at the change (a step of 1e-9 s moves the path by ~1e-9 at most).
    TimeWarp before;
    before.set_speed(10.0, 0.5);
    EXPECT_LT((evaluate(p, before, 20.0).q - evaluate(p, w, 20.0 + 1e-9).q).norm(), 1e-7) << kind_name(kind);
    const double h = 1e-5;
    for (double t : {21.0, 25.5, 33.3}) {
      const auto a = evaluate(p, w, t - h), b = evaluate(p, w, t + h), c = evaluate(p, w, t);
      EXPECT_LT(((b.q - a.q) / (2 * h) - c.q_dot).norm(), 1e-6) << kind_name(kind) << " t " << t;
      EXPECT_LT(((b.q_dot - a.q_dot) / (2 * h) - c.q_ddot).norm(), 1e-5) << kind_name(kind) << " t " << t;
      const auto own = evaluate(p, w.tau(t));
      EXPECT_LT((c.q_dot - 1.7 * own.q_dot).norm(), 1e-12);
      EXPECT_LT((c.q_ddot - 1.7 * 1.7 * own.q_ddot).norm(), 1e-12);
    }
    TimeWarp hold;
    hold.set_speed(5.0, 0.0);
    EXPECT_TRUE(evaluate(p, hold, 5.0).q == evaluate(p, hold, 50.0).q) << kind_name(kind);
    EXPECT_EQ(evaluate(p, hold, 50.0).q_dot.norm(), 0.0);
  }
}
