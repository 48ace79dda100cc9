#include <gtest/gtest.h>

#include <cmath>

#include "omni/observer/observer.hpp"

using namespace omni::observer;

TEST(SlidingModeObserver, StartsOnMeasurementAtRest) {
  SlidingModeParams p;
  SlidingModeState s;
  const auto e = step(p, s, Vec3(1, 2, 3), 0.1);
  EXPECT_EQ(e.q, Vec3(1, 2, 3));
  EXPECT_EQ(e.q_dot, Vec3::Zero());
  EXPECT_EQ(s.x_hat, Vec3(1, 2, 3));
}

TEST(SlidingModeObserver, TracksARampVelocity) {
  // A constant velocity is recovered in steady state (differentiator in its boundary layer,
  // unit filter); the measurement is held over each period, so a small ripple remains.
  SlidingModeParams p;
  p.substeps = 10;
  SlidingModeState s;
  const Vec3 v(0.1, -0.05, 0.2);
  Estimate e;
  for (int k = 0; k <= 300; ++k) e = step(p, s, v * (k * 0.1), 0.1);
  EXPECT_LT((e.q_dot - v).norm(), 0.02 * v.norm());
}

TEST(SlidingModeObserver, SaturatedDifferentiatorIsRateLimited) {
  // Far outside the boundary layer x_hat moves at mu: a step of 10 m is followed at 5 m/s.
  SlidingModeParams p;
  p.substeps = 4;
  SlidingModeState s;
  step(p, s, Vec3::Zero(), 0.1);
  step(p, s, Vec3(10, 0, 0), 0.1);
  EXPECT_NEAR(s.x_hat(0), p.mu * 0.1, 1e-12);
}

TEST(IdealObserver, PassesTruthThrough) {
  const auto e = ideal(Vec3(1, 2, 3), Vec3(4, 5, 6));
  EXPECT_EQ(e.q, Vec3(1, 2, 3));
  EXPECT_EQ(e.q_dot, Vec3(4, 5, 6));
}
