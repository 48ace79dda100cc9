#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omni/controller/controller.hpp"
#include "omni/controller/delay_predictor.hpp"
#include "omni/sim/plant.hpp"

using namespace omni;
using namespace omni::control;

TEST(RbfNetwork, PaperCentresAndWidths) {
  const RbfNetwork net = make_network(RbfShape{}, 3.0);  // gamma_phi = 3 (Sec. 4.1)
  ASSERT_EQ(net.neurons, 7);
  const double c[7] = {-1.5, -0.75, -0.375, 0.0, 0.375, 0.75, 1.5};
  const double w[7] = {1.0, 0.6, 0.2, 0.1, 0.2, 0.6, 1.0};
  std::array<double, kMaxNeurons> psi{};
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(net.centre[j], c[j], 1e-15);
    EXPECT_NEAR(1.0 / net.inverse_width[j], w[j], 1e-15);
    activations(net, c[j], psi);
    EXPECT_DOUBLE_EQ(psi[j], 1.0);  // a neuron peaks at its centre
    activations(net, c[j] + w[j], psi);
    EXPECT_NEAR(psi[j], std::exp(-0.5), 1e-15);  // one width away: exp(-1/2)
  }
}

TEST(Projection, KeepsWeightsInsideTheBallWhateverTheInput) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double mu : {0.1, 1.0, 10.0}) {
    std::array<double, kMaxNeurons> w{}, psi{};
    for (int k = 0; k < 20000; ++k) {
      for (int j = 0; j < 7; ++j) psi[j] = std::fabs(u(rng));
      const double s = 1e3 * u(rng) * u(rng) * u(rng);  // occasionally huge errors
      update_weights(w, 7, psi.data(), s, 35.0, mu, 0.1, true);
      double n2 = 0;
      for (int j = 0; j < 7; ++j) n2 += w[j] * w[j];
      ASSERT_LE(std::sqrt(n2), mu * (1 + 1e-12)) << "step " << k;
    }
  }
}

TEST(Projection, LeavesTheUpdateAloneInsideTheBall) {
  std::array<double, kMaxNeurons> w{}, psi{};
  for (int j = 0; j < 7; ++j) { w[j] = 0.1 * j; psi[j] = 0.05 * (j + 1); }
  auto expected = w;
  const double s = 0.3, eta = 30, dt = 0.1;
  for (int j = 0; j < 7; ++j) expected[j] += dt * eta * s * psi[j];  // Eq. 24, inner case
  update_weights(w, 7, psi.data(), s, eta, 10.0, dt, true);
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(w[j], expected[j]);
}

TEST(Projection, WithoutProjectionTheNormIsUnbounded) {
  std::array<double, kMaxNeurons> w{}, psi{};
  for (int j = 0; j < 7; ++j) psi[j] = 1.0;
  for (int k = 0; k < 100; ++k) update_weights(w, 7, psi.data(), 1.0, 35, 1.0, 0.1, false);
  double n2 = 0;
  for (int j = 0; j < 7; ++j) n2 += w[j] * w[j];
  EXPECT_GT(std::sqrt(n2), 100.0);
}

TEST(ComputedTorque, ExactModelGivesEquation19ErrorDynamics) {
  // Without disturbance and with the exact model, Eq. 19 becomes e'' + 2 lambda e' +
  // lambda^2 e = 0, so from e(0) = e0, e'(0) = 0 the error is e0 (1 + lambda t) exp(-lambda t).
  // With a fast loop (1 kHz) the sampled controller follows that closely.
  ControllerParams cp;
  cp.kind = ControllerKind::Conventional;
  cp.inertia_scale = 1.0;
  cp.lambda = Vec3(1.0, 2.0, 1.5);
  const Controller controller(cp);
  ControllerState cs;
  sim::TorquePlantParams pp;
  pp.friction.viscous = Vec3::Zero();
  const sim::TorquePlant plant(pp);
  trajectory::TrajectoryParams traj;  // the paper's circle
  sim::PlantState s;
  const Vec3 e0(0.05, -0.04, 0.1);
  const auto ref0 = trajectory::evaluate(traj, 0.0);
  s.q = ref0.q + e0;
  s.q_dot = ref0.q_dot;
  const double dt = 1e-3;
  double worst = 0;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * dt;
    const auto ref = trajectory::evaluate(traj, t);
    for (int i = 0; i < 3; ++i) {
      const double l = cp.lambda(i);
      const double expected = e0(i) * (1 + l * t) * std::exp(-l * t);
      worst = std::max(worst, std::fabs((s.q(i) - ref.q(i)) - expected));
    }
    const auto out = step(controller, cs, ref, {s.q, s.q_dot}, dt);
    for (int n = 0; n < 4; ++n) sim::rk4_step(plant, s, out.torque, dt / 4);
  }
  EXPECT_LT(worst, 2e-4);  // 0.2 % of the initial error, the sampling (ZOH) effect
  const auto ref = trajectory::evaluate(traj, 8.0);
  EXPECT_LT((s.q - ref.q).norm(), 0.01 * e0.norm());  // converged
}

TEST(IntelligentController, DHatUsesCurrentWeightsThenLearns) {
  ControllerParams cp;
  const Controller controller(cp);
  ControllerState cs;
  trajectory::ReferencePoint ref;
  observer::Estimate est;
  est.q = Vec3(0.1, 0.0, 0.5);
  auto out = step(controller, cs, ref, est, 0.1);
  EXPECT_EQ(out.d_hat, Vec3::Zero());  // weights start at zero (Sec. 4.1)
  EXPECT_GT(out.weight_norm(2), 0.0);
  out = step(controller, cs, ref, est, 0.1);
  EXPECT_GT(out.d_hat(2), 0.0);  // s > 0 drives d_hat up: w_dot = eta s psi
}

TEST(TorqueToSpeed, GainAndFilterAgreeInSteadyStateAndClamp) {
  TorqueToSpeedParams gain;
  Vec3 state = Vec3::Zero();
  const Vec3 tau(0.1, -0.2, 3.0);
  const Vec3 rpm = torque_to_speed(gain, state, tau, 0.2);
  EXPECT_NEAR(rpm(0), 176.01, 1e-9);
  EXPECT_NEAR(rpm(1), -352.02, 1e-9);
  EXPECT_EQ(rpm(2), 3600.0);  // clamped
  TorqueToSpeedParams filter = gain;
  filter.mode = TorqueToSpeedParams::Mode::Filter;
  Vec3 fs = Vec3::Zero();
  Vec3 first = torque_to_speed(filter, fs, tau, 0.2);
  EXPECT_NEAR(first(0), 176.01 * (1 - std::exp(-0.2)), 1e-9);  // first-order lag, pole 1/s
  for (int k = 0; k < 200; ++k) first = torque_to_speed(filter, fs, tau, 0.2);
  EXPECT_NEAR(first(0), 176.01, 1e-6);
  EXPECT_EQ(first(2), 3600.0);
}

TEST(Controller, ClosedFormLawEqualsEquation18) {
  ControllerParams cp;
  cp.kind = ControllerKind::Conventional;
  const Controller controller(cp);
  ControllerState cs;
  trajectory::ReferencePoint ref = trajectory::evaluate(trajectory::TrajectoryParams{}, 3.0);
  observer::Estimate est{Vec3(0.4, -0.2, -2.0), Vec3(-0.05, -0.09, -0.25)};
  const auto out = step(controller, cs, ref, est, 0.1);
  const auto& r = cp.robot;
  const Vec3 e = est.q - ref.q, ed = est.q_dot - ref.q_dot;
  const Vec3 f = model::drift_term(r, est.q(2), est.q_dot);
  const Vec3 v = -f + ref.q_ddot - 2.0 * cp.lambda.cwiseProduct(ed) - cp.lambda.cwiseProduct(cp.lambda).cwiseProduct(e);
  const Vec3 tau = 1.1 * model::inertia_matrix(r) * model::body_to_wheel(r, est.q(2)) * v;
  EXPECT_LT((out.torque - tau).norm(), 1e-13);
}

TEST(FastExp, MatchesStdExpToAboutOneUlp) {
  double worst = 0;
  for (double x = -707.9; x <= 0.0; x += 0.0137) {
    const double a = exp_non_positive(x), b = std::exp(x);
    worst = std::max(worst, std::fabs(a - b) / b);
  }
  for (double x = -2.0; x <= 0.0; x += 1e-5) {
    const double a = exp_non_positive(x), b = std::exp(x);
    worst = std::max(worst, std::fabs(a - b) / b);
  }
  EXPECT_LT(worst, 4e-16);
  EXPECT_EQ(exp_non_positive(0.0), 1.0);
  EXPECT_LT(exp_non_positive(-800.0), 1e-307);
  EXPECT_GE(exp_non_positive(-800.0), 0.0);
}

TEST(ControllerFault, NonFiniteInputLatchesZeroCommandAndKeepsWeightsFinite) {
  const Controller c{ControllerParams{}};
  ControllerState cs;
  trajectory::ReferencePoint ref = trajectory::evaluate(trajectory::TrajectoryParams{}, 1.0);
  observer::Estimate est{ref.q + Vec3(0.01, 0.0, 0.02), ref.q_dot};
  auto out = step(c, cs, ref, est, 0.1);
  ASSERT_FALSE(out.fault);
  const auto weights = cs.weights;
  est.q_dot(1) = std::nan("");
  out = step(c, cs, ref, est, 0.1);
  EXPECT_TRUE(out.fault);
  EXPECT_EQ(out.torque, Vec3::Zero());
  EXPECT_EQ(out.wheel_speed_rpm, Vec3::Zero());
  EXPECT_EQ(cs.weights, weights) << "the bad sample reached the weights";
  est.q_dot = ref.q_dot;  // latched: a good sample does not clear the fault
  EXPECT_TRUE(step(c, cs, ref, est, 0.1).fault);
  for (const auto& w : cs.weights)
    for (double x : w) EXPECT_TRUE(std::isfinite(x));
}

TEST(ControllerFault, HugeErrorsFaultAndTorqueIsBounded) {
  ControllerParams p;
  p.torque_limit = 0.05;
  const Controller c(p);
  ControllerState cs;
  trajectory::ReferencePoint ref;
  observer::Estimate est{Vec3(1.0, -2.0, 3.0), Vec3::Zero()};  // large but legal errors
  const auto out = step(c, cs, ref, est, 0.1);
  EXPECT_FALSE(out.fault);
  EXPECT_LE(out.torque.cwiseAbs().maxCoeff(), 0.05);
  ControllerState cs2;
  est.q(0) = 1e9;  // beyond combined_error_limit
  EXPECT_TRUE(step(c, cs2, ref, est, 0.1).fault);
}

TEST(FastSinCos, WithinAnUlpOfTheCLibrary) {
  // The law's rotation takes sin and cos from sin_cos_fast: within about an ulp of glibc's
  // (correctly rounded in practice) everywhere, reduced or handed over.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> wide(-2e5, 2e5), narrow(-8.0, 8.0), tiny(-1e-5, 1e-5);
  double worst = 0.0;
  for (int i = 0; i < 600000; ++i) {
    const double x = i % 3 == 0 ? wide(rng) : i % 3 == 1 ? narrow(rng) : tiny(rng);
    double s, c;
    sin_cos_fast(x, s, c);
    const double rs = std::sin(x), rc = std::cos(x);
    // relative to the value, but no finer than an ulp of 1/4 (absolute 2^-55 near the zeros)
    worst = std::max(worst, std::fabs(s - rs) / std::max(std::fabs(rs), 0.25));
    worst = std::max(worst, std::fabs(c - rc) / std::max(std::fabs(rc), 0.25));
  }
  EXPECT_LT(worst, 3.4e-16);  // about an ulp (2.3e-16 seen)
  // Near multiples of pi/2 (where the reduction cancels) and at the quadrant edges.
  for (int k = -40000; k <= 40000; k += 7) {
    for (double d : {-1e-9, 0.0, 1e-9}) {
      const double x = k * (M_PI / 4) + d;
      double s, c;
      sin_cos_fast(x, s, c);
      EXPECT_NEAR(s, std::sin(x), 3e-16) << x;
      EXPECT_NEAR(c, std::cos(x), 3e-16) << x;
    }
  }
  double s, c;
  sin_cos_fast(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  sin_cos_fast(INFINITY, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

// The robust variant's configure-time rule (controller.hpp, design_robust).
TEST(RobustDesign, RangeIsFourTimesTheConfiguredOneAtThePaperSpeedAndScalesWithSpeedAboveIt) {
  ControllerParams p;
  p.kind = ControllerKind::IntelligentRobust;
  RobustDesignInputs in;
  in.peak_reference_speed = paper_reference_speed();
  ControllerParams a = p;
  design_robust(a, in);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(a.gamma(i), 4.0 * p.gamma(i));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.eta(i), p.eta(i)) << "the ideal observer leaves eta alone";
  in.peak_reference_speed = 8.0 * paper_reference_speed();
  ControllerParams b = p;
  design_robust(b, in);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.gamma(i), 32.0 * p.gamma(i), 1e-12 * p.gamma(i));
  in.peak_reference_speed = 0.5 * paper_reference_speed();
  ControllerParams slow = p;
  design_robust(slow, in);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(slow.gamma(i), 4.0 * p.gamma(i)) << "never narrower than 4x";
}

TEST(RobustDesign, LearningRateIsCappedByTheVelocityEstimatesBandwidth) {
  ControllerParams p;
  p.kind = ControllerKind::IntelligentRobust;
  RobustDesignInputs in;
  in.peak_reference_speed = paper_reference_speed();
  in.velocity_bandwidth = 1.0;  // the sliding-mode observer's filter gain (Sec. 4.2)
  design_robust(p, in);
  for (int i = 0; i < 3; ++i) {
    const RbfNetwork net = make_network(p.shape, p.gamma(i));
    std::array<double, kMaxNeurons> psi{};
    activations(net, 0.0, psi);
    double psi2 = 0.0;
    for (int j = 0; j < net.neurons; ++j) psi2 += psi[j] * psi[j];
    // sqrt(eta ||psi(0)||^2) = 4 omega_v: the adaptation loop's natural frequency.
    EXPECT_NEAR(std::sqrt(p.eta(i) * psi2), 4.0, 1e-12);
    EXPECT_LT(p.eta(i), 30.0);
  }
  ControllerParams fast = ControllerParams{};
  fast.kind = ControllerKind::IntelligentRobust;
  fast.eta = Vec3(1.0, 1.0, 1.0);
  design_robust(fast, in);
  EXPECT_EQ(fast.eta, Vec3(1.0, 1.0, 1.0)) << "a rate below the cap is kept";
}

TEST(RobustDesign, WeightsStayInsideTheBoundWhateverTheCombinedError) {
  // projection=false is overridden: the variant keeps the clamp of Eq. 24.
  ControllerParams p;
  p.kind = ControllerKind::IntelligentRobust;
  p.projection = false;
  {
    RobustDesignInputs in;
    in.peak_reference_speed = paper_reference_speed();
    design_robust(p, in);
  }
  EXPECT_TRUE(p.projection);
  const Controller c(p);
  ControllerState st;
  const trajectory::TrajectoryParams traj;
  for (int k = 0; k < 2000; ++k) {
    const auto ref = trajectory::evaluate(traj, 0.1 * k);
    // An estimate far off and jumping every step: s of order 1 to 50, alternating in sign.
    observer::Estimate est{ref.q + Vec3(0.5, -0.3, 1.0) * ((k % 2) ? 1.0 : -1.0) * (1 + k % 50),
                           ref.q_dot + Vec3(0.2, 0.1, -0.3) * (k % 7)};
    const auto out = step(c, st, ref, est, 0.1);
    ASSERT_FALSE(out.fault);
    for (int i = 0; i < 3; ++i) ASSERT_LE(out.weight_norm(i), p.weight_bound(i) * (1 + 1e-12)) << k;
  }
}

// The delay predictor against the kinematics written out independently: a constant set
// point held long enough moves the robot at T_r(phi) omega; the prediction adds exactly the
// motion after the pose's stamp, and nothing without an age or a lead.
TEST(DelayPredictor, AddsTheMotionOfTheCommandsSentAfterThePosesStamp) {
  control::DelayPredictorParams p;
  p.gear_ratio = 16.0;
  p.motor_lag = 0.0;  // wheels at their set point at once
  p.max_horizon = 0.5;
  control::DelayPredictor d(p);
  const model::Vec3 rpm(600.0, -300.0, 150.0);
  const model::Vec3 omega = rpm * (2.0 * M_PI / 60.0 / 16.0);
  for (int k = 0; k <= 10; ++k) d.commanded(0.2 * k, rpm);
  const model::Vec3 q(0.5, -0.2, 0.3);
  d.measured(1.9, q);
  const model::Vec3 v = model::wheel_to_body(p.robot, 0.3) * omega;  // Eq. 10
  EXPECT_TRUE(d.predict(1.9, 0.0).isApprox(q));                       // age 0, no lead: the pose itself
  EXPECT_LT((d.predict(2.0, 0.0) - (q + 0.1 * v)).norm(), 1e-9);     // 0.1 s old
  EXPECT_LT((d.predict(2.0, 0.05) - (q + 0.15 * v)).norm(), 1e-9);   // and 50 ms on its way
  EXPECT_LT((d.predict(9.0, 0.0) - (q + 0.5 * v)).norm(), 1e-9);     // never beyond max_horizon
  d.measured(1.9, q + model::Vec3(1, 1, 1));                          // a repeat (same stamp) adds nothing
  EXPECT_LT((d.predict(2.0, 0.0) - (q + 0.1 * v)).norm(), 1e-9);
  // A stop sent at 2.0 s acting 50 ms later: the motion ends there.
  d.commanded(2.0, model::Vec3::Zero());
  EXPECT_LT((d.predict(2.2, 0.05) - (q + 0.15 * v)).norm(), 1e-9);
  // With the motor lag the wheels take time: less motion than at once, more than none.
  p.motor_lag = 0.1;
  control::DelayPredictor lagged(p);
  lagged.commanded(1.0, model::Vec3::Zero());
  lagged.commanded(1.8, rpm);
  lagged.measured(1.8, q);
  const double moved = (lagged.predict(2.0, 0.0) - q).norm(), at_once = 0.2 * v.norm();
  EXPECT_GT(moved, 0.3 * at_once);
  EXPECT_LT(moved, 0.7 * at_once);  // 0.2 s - 0.1 (1 - e^-2) = 0.1135 s of the 0.2 s
}
