// The study's scenario conditions and controllers through the direct runner: each condition
// moves the result the expected way; every controller tracks the paper's circle.
#include <gtest/gtest.h>

#include <cmath>

#include "omni/bringup/direct_runner.hpp"
#include "omni/bringup/report.hpp"
#include "omni/scenario/scenario.hpp"

using namespace omni;
using namespace omni::bringup;
using namespace omni::scenario;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

LogMetrics metrics(const std::string& controller, const std::vector<std::string>& extra = {}, double from = 30,
                   double to = 60) {
  std::vector<std::string> o = {"controller.type=" + controller};
  o.insert(o.end(), extra.begin(), extra.end());
  return compute_metrics(run_direct(load_scenario({kPaper}, o)), from, to);
}
double total(const LogMetrics& m) { return m.sum_abs[0] + m.sum_abs[1] + m.sum_abs[2]; }
}  // namespace

TEST(StudyScenario, IntelligentBeatsComputedTorqueBy90PercentAtHalfOneAndTwiceTheFriction) {
  for (const char* scale : {"0.5", "1.0", "2.0"}) {
    const std::vector<std::string> f = {std::string("plant.friction.scale=") + scale};
    const auto conv = metrics("conventional", f), intel = metrics("intelligent", f);
    for (int i = 0; i < 3; ++i)
      EXPECT_GE(reduction_percent(conv.sum_abs[i], intel.sum_abs[i], false), 90.0) << "scale " << scale << " coordinate " << i;
  }
}

TEST(StudyScenario, FrictionScaleOneIsThePaperBitForBit) {
  const auto a = run_direct(load_scenario({kPaper}));
  const auto b = run_direct(load_scenario({kPaper}, {"plant.friction.scale=1.0", "plant.slip=1.0"}));
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << k;
}

// Without disturbance (no friction; only the 10 % inertia error of M_hat) every controller
// tracks the circle with a small, bounded error.
class ControllerTracks : public ::testing::TestWithParam<const char*> {};
TEST_P(ControllerTracks, ThePaperCircleWithoutFriction) {
  const std::vector<std::string> clean = {"plant.friction.viscous=[0, 0, 0]"};
  const auto late = metrics(GetParam(), clean, 30, 60);
  const auto all = metrics(GetParam(), clean, 0, 60);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(late.max_abs[i], 1e-3) << GetParam() << " coordinate " << i;
    EXPECT_LT(all.max_abs[i], 5e-2) << GetParam() << " coordinate " << i;
    EXPECT_LT(late.torque_peak[i], 1.0);
  }
}
INSTANTIATE_TEST_SUITE_P(All, ControllerTracks, ::testing::Values("conventional", "intelligent", "pid", "smc"));

TEST(StudyScenario, PidAndSmcAlsoTrackThePaperCircleWithFriction) {
  // Bounded: far below computed torque's 2.5 rad heading error on phi (integral action, switching term).
  for (const char* c : {"pid", "smc"}) {
    const auto m = metrics(c);
    EXPECT_LT(m.max_abs[2], 1.0) << c;
    EXPECT_LT(m.max_abs[0], 0.5) << c;
  }
}

TEST(StudyScenario, MoreFrictionMoreErrorForComputedTorque) {
  double last = 0;
  for (const char* scale : {"0.5", "1.0", "2.0", "3.0"}) {
    const double e = total(metrics("conventional", {std::string("plant.friction.scale=") + scale}));
    EXPECT_GT(e, last) << scale;
    last = e;
  }
}

TEST(StudyScenario, FrictionStepMidRunRaisesTheErrorAfterTheStepOnly) {
  const std::vector<std::string> step = {"plant.step_change.time=30", "plant.step_change.friction_scale=2.0"};
  const auto before_plain = metrics("conventional", {}, 10, 29.9), before_step = metrics("conventional", step, 10, 29.9);
  EXPECT_EQ(before_plain.sum_abs, before_step.sum_abs);  // identical before the step
  EXPECT_GT(total(metrics("conventional", step, 45, 60)), 1.5 * total(metrics("conventional", {}, 45, 60)));
  // A payload step: computed torque's error grows, the intelligent controller re-adapts.
  const std::vector<std::string> load = {"plant.step_change.time=30", "plant.step_change.payload_mass=8.0"};
  EXPECT_GT(metrics("conventional", load, 45, 60).sum_abs[0], metrics("conventional", {}, 45, 60).sum_abs[0]);
  EXPECT_LT(metrics("intelligent", load, 45, 60).sum_abs[0], 0.1 * metrics("conventional", load, 45, 60).sum_abs[0]);
}

TEST(StudyScenario, PayloadSlipNoiseDelayAndSaturationDegradeTracking) {
  const auto conv = metrics("conventional"), intel = metrics("intelligent");
  // More mass to move, less force transmitted: computed torque lags more.
  EXPECT_GT(metrics("conventional", {"plant.payload.mass=5.0", "plant.payload.offset=[0.1, 0.0]"}).sum_abs[0], conv.sum_abs[0]);
  EXPECT_GT(total(metrics("conventional", {"plant.slip=0.8"})), total(conv));
  // The sensor: noise, 5 Hz odometry, two periods of delay all cost the adaptive controller accuracy.
  EXPECT_GT(total(metrics("intelligent", {"observer.measurement.noise_std=[0.002, 0.002, 0.005]"})), total(intel));
  EXPECT_GT(total(metrics("intelligent", {"observer.measurement.rate=5"})), total(intel));
  EXPECT_GT(total(metrics("intelligent", {"observer.measurement.delay=2"})), total(intel));
  // Different seeds, different noise; the same seed, the same bits.
  const std::string noise = "observer.measurement.noise_std=[0.002, 0.002, 0.005]";
  EXPECT_NE(metrics("intelligent", {noise, "observer.measurement.seed=1"}).sum_abs,
            metrics("intelligent", {noise, "observer.measurement.seed=2"}).sum_abs);
  EXPECT_EQ(metrics("intelligent", {noise, "observer.measurement.seed=2"}).sum_abs,
            metrics("intelligent", {noise, "observer.measurement.seed=2"}).sum_abs);
  // Motors too weak for the friction: the torque limit costs accuracy.
  EXPECT_GT(total(metrics("intelligent", {"plant.saturation.torque=0.05"})), 10.0 * total(intel));
}

TEST(StudyScenario, StartingAwayFromTheReferenceConverges) {
  const std::vector<std::string> off = {"plant.initial.offset=[0.2, -0.1, 0.5]"};
  const auto early = metrics("intelligent", off, 0, 5), late = metrics("intelligent", off, 30, 60);
  EXPECT_GT(early.max_abs[0], 0.1);
  EXPECT_LT(late.max_abs[0], 0.01);
}

TEST(StudyScenario, SlowerControlPeriodCostsTheIntelligentControllerAccuracy) {
  // The robot's 5 Hz period: the discrete adaptation gain dt eta ||psi||^2 doubles.
  EXPECT_GT(total(metrics("intelligent", {"run.control_rate=5"})), 5.0 * total(metrics("intelligent")));
}

namespace {
double torque_variation(const std::vector<LogRow>& rows) {
  double v = 0.0;
  for (size_t k = 1; k < rows.size(); ++k)
    for (int i = 0; i < 3; ++i) v += std::fabs(rows[k][col::torque + i] - rows[k - 1][col::torque + i]);
  return v / static_cast<double>(rows.size() - 1);
}
}  // namespace

// The faster circle of docs/study.md section 6 (r 0.8 m, pi/10 rad/s): the paper's law chatters,
// intelligent_robust does not, over the whole run, and removes > 90 % of computed torque's error.
TEST(StudyScenario, IntelligentRobustIsSmoothOnTheFastCircleWhereThePaperLawChatters) {
  const std::vector<std::string> fast = {"trajectory.circle.radius=0.8", "trajectory.circle.angular_rate=0.3141592653589793"};
  auto with = [&](const char* type) {
    std::vector<std::string> o = fast;
    o.push_back(std::string("controller.type=") + type);
    return run_direct(load_scenario({kPaper}, o));
  };
  const auto paper = with("intelligent"), robust = with("intelligent_robust"), conv = with("conventional");
  EXPECT_GT(torque_variation(paper), 1.0);
  EXPECT_LT(torque_variation(robust), 0.1);
  const auto mc = compute_metrics(conv, 30, 60), mr = compute_metrics(robust, 30, 60);
  for (int i = 0; i < 3; ++i) EXPECT_GE(reduction_percent(mc.sum_abs[i], mr.sum_abs[i], false), 90.0) << i;
}

// On the paper's scenario the robust variant's E (Table 1) is within 1 % of the paper law's, or below.
TEST(StudyScenario, IntelligentRobustOnThePaperScenarioIsWithinOnePercentOfThePaperLaw) {
  const auto paper = metrics("intelligent"), robust = metrics("intelligent_robust");
  for (int i = 0; i < 3; ++i) EXPECT_LE(robust.sum_abs[i], 1.01 * paper.sum_abs[i] + 1e-9) << i;
}
