// The algorithm-layer pieces of the scenario study: new trajectories (analytic derivatives
// against finite differences), plant conditions (payload, slip, torque limit), the seeded
// pose sensor, and the PID / sliding-mode controllers.
#include <gtest/gtest.h>

#include <cmath>

#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/steppers.hpp"
#include "omni/controller/controller.hpp"
#include "omni/sim/plant.hpp"
#include "omni/trajectory/trajectory.hpp"

using namespace omni;
using model::Vec3;

namespace {
template <typename P>
void expect_derivatives_match(const P& p, const std::vector<double>& times) {
  const double h = 1e-5;
  for (double t : times) {
    const auto a = trajectory::evaluate(p, t - h), b = trajectory::evaluate(p, t + h), c = trajectory::evaluate(p, t);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((b.q(i) - a.q(i)) / (2 * h), c.q_dot(i), 1e-7) << "t " << t << " i " << i;
      EXPECT_NEAR((b.q_dot(i) - a.q_dot(i)) / (2 * h), c.q_ddot(i), 1e-6) << "t " << t << " i " << i;
    }
  }
}
}  // namespace

TEST(StudyTrajectory, PointToPointTrapezoidDerivativesAndEnds) {
  trajectory::PointToPointParams p;  // (0,0,0) -> (1, 0.5, 0), v 0.2, a 0.1, start 1 s
  // Phases: ramp 1..3 s, cruise to 1 + 2 + (L - 0.4) / 0.2, ramp down 2 s.
  const double length = p.goal.norm(), t_end = 1.0 + 2.0 + (length - 0.4) / 0.2 + 2.0;
  expect_derivatives_match(p, {0.5, 1.7, 2.5, 4.0, t_end - 1.0, t_end - 0.3, t_end + 2.0});
  EXPECT_EQ(trajectory::evaluate(p, 0.0).q, p.start);
  EXPECT_NEAR((trajectory::evaluate(p, t_end + 1e-9).q - p.goal).norm(), 0.0, 1e-12);
  EXPECT_NEAR(trajectory::evaluate(p, 4.0).q_dot.norm(), p.max_speed, 1e-12);  // cruising
  // A move too short for max_speed: triangle profile, peak speed below the limit.
  p.goal = Vec3(0.1, 0.0, 0.0);
  double peak = 0;
  for (double t = 0; t < 5; t += 0.01) peak = std::max(peak, trajectory::evaluate(p, t).q_dot.norm());
  EXPECT_LT(peak, p.max_speed);
  EXPECT_NEAR(peak, std::sqrt(0.1 * 0.1), 2e-3);  // a t_a with t_a = sqrt(L / a)
  expect_derivatives_match(p, {1.3, 1.9, 2.2});
}

TEST(StudyTrajectory, CircleSweepDerivativesAndRate) {
  trajectory::CircleSweepParams p;
  p.sweep_time = 20.0;
  expect_derivatives_match(p, {0.3, 5.0, 12.0, 19.5, 25.0, 40.0});
  EXPECT_NEAR(trajectory::evaluate(p, 0.0).q_dot(2), -p.initial_rate, 1e-15);
  EXPECT_NEAR(trajectory::evaluate(p, 30.0).q_dot(2), -p.final_rate, 1e-15);
  // With equal rates it is the paper's circle.
  p.final_rate = p.initial_rate;
  const trajectory::CircleParams circle;
  for (double t : {0.0, 7.0, 33.0}) {
    EXPECT_NEAR((trajectory::evaluate(p, t).q - trajectory::evaluate(circle, t).q).norm(), 0.0, 1e-12);
  }
}

TEST(StudyPlant, PayloadOfVanishingMassIsThePaperPlant) {
  sim::TorquePlantParams a;
  sim::TorquePlantParams b = a;
  b.payload.mass = 1e-9;
  b.payload.offset_x = 0.1;
  const sim::TorquePlant pa(a), pb(b);
  const Vec3 q(0.2, -0.1, 0.7), q_dot(0.1, -0.2, 0.3), tau(0.3, -0.2, 0.1);
  EXPECT_FALSE(pa.has_payload);
  EXPECT_TRUE(pb.has_payload);
  EXPECT_NEAR((sim::acceleration(pa, q, q_dot, tau) - sim::acceleration(pb, q, q_dot, tau)).norm(), 0.0, 1e-8);
}

TEST(StudyPlant, OffsetPayloadCouplesTranslationAndRotation) {
  sim::TorquePlantParams p;
  p.friction.viscous.setZero();
  p.payload.mass = 5.0;
  p.payload.offset_x = 0.15;
  sim::TorquePlantParams bare_params;
  bare_params.friction = p.friction;  // the same robot without the payload
  const sim::TorquePlant plant(p), bare(bare_params);
  // A torque that spins the bare robot in place (pure phi_ddot) also pushes the loaded one
  // sideways: the payload sits off the centre.
  const Vec3 spin = model::inertia_matrix(p.robot) * model::body_to_wheel(p.robot, 0.0) * Vec3(0, 0, 1.0);
  const Vec3 a_bare = sim::acceleration(bare, Vec3::Zero(), Vec3::Zero(), spin);
  const Vec3 a_load = sim::acceleration(plant, Vec3::Zero(), Vec3::Zero(), spin);
  EXPECT_NEAR(a_bare(1), 0.0, 1e-12);
  EXPECT_GT(std::fabs(a_load(1)), 1e-3);
  EXPECT_LT(std::fabs(a_load(2)), std::fabs(a_bare(2)));  // more inertia: slower spin-up
  // Spinning at phi_dot: the centripetal pull of the payload on the centre (bias term c).
  const Vec3 a_spin = sim::acceleration(plant, Vec3::Zero(), Vec3(0, 0, 2.0), Vec3::Zero());
  EXPECT_GT(a_spin(0), 0.0);
}

TEST(StudyPlant, SlipScalesTheTransmittedForceAndTorqueLimitClamps) {
  sim::TorquePlantParams p;
  sim::TorquePlantParams q = p;
  q.slip = 0.5;
  const Vec3 tau(0.3, -0.2, 0.1);
  const Vec3 a1 = sim::acceleration(sim::TorquePlant(p), Vec3::Zero(), Vec3::Zero(), tau);
  const Vec3 a2 = sim::acceleration(sim::TorquePlant(q), Vec3::Zero(), Vec3::Zero(), tau);
  EXPECT_NEAR((a2 - 0.5 * a1).norm(), 0.0, 1e-14);
  EXPECT_EQ(sim::saturate_torque(Vec3(0.3, -0.2, 0.05), 0.1), Vec3(0.1, -0.1, 0.05));
  EXPECT_EQ(sim::saturate_torque(Vec3(3, -2, 1), 0.0), Vec3(3, -2, 1));  // 0: unlimited
}

TEST(StudySensor, CounterBasedNoiseIsDeterministicAndStandardNormal) {
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double z = sim::MeasurementStage::normal(7, static_cast<unsigned long long>(k));
    EXPECT_EQ(z, sim::MeasurementStage::normal(7, static_cast<unsigned long long>(k)));
    sum += z;
    sum2 += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NE(sim::MeasurementStage::normal(7, 3), sim::MeasurementStage::normal(8, 3));
}

TEST(StudySensor, DelayAndSampleAndHold) {
  sim::MeasurementConfig c;
  c.hold_periods = 2;
  c.delay_periods = 3;
  sim::MeasurementStage stage(c);
  for (long k = 0; k < 12; ++k) {
    Vec3 q(static_cast<double>(k), 0, 0), v(0, static_cast<double>(k), 0);
    stage.apply(q, v);
    const long sample = k - k % 2;  // last sampling instant
    const double expected = static_cast<double>(std::max(0L, sample - 3));
    EXPECT_EQ(q(0), expected) << k;
    EXPECT_EQ(v(1), expected) << k;
  }
}

TEST(StudyController, SlidingModeTermIsKSatOverBoundary) {
  control::ControllerParams p;
  p.kind = control::ControllerKind::SlidingMode;
  const control::Controller c(p);
  control::ControllerState st;
  trajectory::ReferencePoint ref;
  for (double e : {0.01, -0.04, 0.5, -2.0}) {
    const observer::Estimate est{Vec3(e, e, e), Vec3::Zero()};
    const auto out = control::step(c, st, ref, est, 0.1);
    for (int i = 0; i < 3; ++i) {
      const double s = out.combined_error(i);
      EXPECT_DOUBLE_EQ(out.d_hat(i), p.smc.gain(i) * std::clamp(s / p.smc.boundary(i), -1.0, 1.0));
    }
  }
}

TEST(StudyController, PidIntegratesAndClampsTheIntegral) {
  control::ControllerParams p;
  p.kind = control::ControllerKind::Pid;
  p.pid.integral_limit = Vec3(0.05, 0.05, 0.05);
  const control::Controller c(p);
  control::ControllerState st;
  trajectory::ReferencePoint ref;
  const observer::Estimate est{Vec3(0.1, 0.0, -0.1), Vec3::Zero()};
  control::step(c, st, ref, est, 0.1);
  EXPECT_NEAR(st.integral(0), 0.01, 1e-15);
  EXPECT_NEAR(st.integral(2), -0.01, 1e-15);
  for (int k = 0; k < 100; ++k) control::step(c, st, ref, est, 0.1);
  EXPECT_DOUBLE_EQ(st.integral(0), 0.05);  // anti-windup
  const auto out = control::step(c, st, ref, est, 0.1);
  EXPECT_DOUBLE_EQ(out.d_hat(0), p.pid.ki(0) * 0.05);
  // tau = M_hat T_r^-1 v, so the controller's model accelerates by T_r M_hat^-1 tau = v:
  // v = -Kp e - Ki integral (no velocity, no reference motion).
  const Vec3 v = model::wheel_to_body(p.robot, est.q(2)) * (c.model_inertia_inverse * out.torque);
  EXPECT_NEAR(v(0), -p.pid.kp(0) * 0.1 - p.pid.ki(0) * 0.05, 1e-12);
  EXPECT_NEAR(v(2), p.pid.kp(2) * 0.1 + p.pid.ki(2) * 0.05, 1e-12);
}

TEST(StudyController, EvenShapeSpansThePaperRange) {
  const auto s = control::even_shape(5, 1.0);
  EXPECT_EQ(s.neurons, 5);
  EXPECT_DOUBLE_EQ(s.centre_over_gamma[0], -0.5);
  EXPECT_DOUBLE_EQ(s.centre_over_gamma[4], 0.5);
  EXPECT_DOUBLE_EQ(s.width_over_gamma[2], 0.25);
}
