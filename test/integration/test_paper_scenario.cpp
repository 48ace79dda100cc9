// The paper's numerical study (Sec. 4.1) through the direct runner.
#include <gtest/gtest.h>

#include "omni/bringup/direct_runner.hpp"
#include "omni/bringup/report.hpp"
#include "omni/scenario/scenario.hpp"

using namespace omni;
using namespace omni::bringup;
using namespace omni::scenario;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

std::vector<LogRow> run(const std::string& controller, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> overrides = {"controller.type=" + controller};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return run_direct(load_scenario({kPaper}, overrides));
}
}  // namespace

TEST(PaperScenario, IntelligentCutsTheSteadyStateErrorByAtLeast95Percent) {
  const auto conv = compute_metrics(run("conventional"), 30, 60);
  const auto intel = compute_metrics(run("intelligent"), 30, 60);
  ASSERT_EQ(conv.samples, 300);  // 10 Hz, 30 s .. 59.9 s
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(reduction_percent(conv.sum_abs[i], intel.sum_abs[i], false), 95.0) << "coordinate " << i;
    // Comparable control effort (Fig. 5c): same order of magnitude.
    EXPECT_LT(intel.torque_peak[i], 5.0 * conv.torque_peak[i] + 0.05);
  }
  // Computed torque's residual error is what Eq. 19 predicts for the friction of the study:
  // at steady state phi_err ~ d_phi / lambda^2 = 12 * (pi/15) ~ 2.5 rad, slightly less
  // because M_hat = 1.1 M adds 10 % of the feedback.
  EXPECT_GT(conv.max_abs[2], 2.0);
  EXPECT_LT(conv.max_abs[2], 2.6);
}

TEST(PaperScenario, DirectRunnerIsDeterministic) {
  const auto a = run("intelligent"), b = run("intelligent");
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "row " << k;
}

TEST(PaperScenario, WeightBoundOfTenDoesNotBindButOneDoes) {
  // The weight bound mu is not given by the paper for its simulation. The phi channel needs
  // d_hat ~ 2.3-2.8, and ||psi(s)|| <= ~1.3 near s = 0, so mu must be at least ~2-3.
  // With mu = 10 the bound never binds; with mu = 1 it does and the phi error grows.
  const auto scenario = load_scenario({kPaper});
  const control::Controller c(scenario.controller);
  auto rows = run("intelligent");
  double max_d_hat_phi = 0;
  for (const auto& r : rows) max_d_hat_phi = std::max(max_d_hat_phi, std::fabs(r[col::d_hat + 2]));
  EXPECT_GT(max_d_hat_phi, 2.0);
  const auto tight = compute_metrics(run("intelligent", {"controller.rbf.weight_bound=[1.0, 1.0, 1.0]"}), 30, 60);
  const auto paper = compute_metrics(rows, 30, 60);
  EXPECT_GT(tight.sum_abs[2], 10.0 * paper.sum_abs[2] + 1.0);
}

TEST(PaperScenario, WheelSpeedPlantWithSlidingModeObserverTracks) {
  // The hardware-like path: wheel speed set points (rpm = K tau), motor lag, sliding-mode
  // observer. The intelligent controller still beats computed torque clearly.
  const std::vector<std::string> hw = {"plant.model=wheel_speed", "observer.type=sliding_mode"};
  const auto conv = compute_metrics(run("conventional", hw), 30, 60);
  const auto intel = compute_metrics(run("intelligent", hw), 30, 60);
  for (int i = 0; i < 3; ++i) EXPECT_GT(reduction_percent(conv.sum_abs[i], intel.sum_abs[i], false), 80.0) << i;
}
