// Benchmarks of the algorithm layer (run: build/bin/omni_bench_algorithms).
#include <benchmark/benchmark.h>

#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/scenario.hpp"

using namespace omni;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

void BM_ControllerStep(benchmark::State& state) {
  control::ControllerParams p;
  p.kind = state.range(0) ? control::ControllerKind::Intelligent : control::ControllerKind::Conventional;
  const control::Controller c(p);
  control::ControllerState cs;
  const trajectory::TrajectoryParams traj;
  double t = 0;
  observer::Estimate est{model::Vec3(0.49, 0.01, -1.6), model::Vec3(0.0, -0.1, -0.2)};
  for (auto _ : state) {
    const auto ref = trajectory::evaluate(traj, t);  // a moving reference, as in a run
    auto out = control::step(c, cs, ref, est, 0.1);
    benchmark::DoNotOptimize(out);
    est.q(0) += 1e-9;
    t += 1e-6;
  }
}
BENCHMARK(BM_ControllerStep)->Arg(1)->ArgName("intelligent");
BENCHMARK(BM_ControllerStep)->Arg(0)->ArgName("intelligent");

void BM_ControllerLawOnly(benchmark::State& state) {
  // network + law + projection, reference precomputed (the goal's "controller step").
  const control::Controller c{control::ControllerParams{}};
  control::ControllerState cs;
  const auto ref = trajectory::evaluate(trajectory::TrajectoryParams{}, 12.3);
  observer::Estimate est{ref.q + model::Vec3(0.01, -0.01, 0.02), ref.q_dot};
  for (auto _ : state) {
    auto out = control::step(c, cs, ref, est, 0.1);
    benchmark::DoNotOptimize(out);
    est.q(0) += 1e-12;
  }
}
BENCHMARK(BM_ControllerLawOnly);

// The paper's law against intelligent_robust (its gamma and eta from design_robust on the
// paper's scenario), side by side: network + law + update, reference precomputed.
void BM_ControllerStepLaw(benchmark::State& state) {
  control::ControllerParams p;
  if (state.range(0)) {
    p.kind = control::ControllerKind::IntelligentRobust;
    control::RobustDesignInputs in;
    in.peak_reference_speed = control::paper_reference_speed();
    control::design_robust(p, in);
  }
  const control::Controller c(p);
  control::ControllerState cs;
  const auto ref = trajectory::evaluate(trajectory::TrajectoryParams{}, 12.3);
  observer::Estimate est{ref.q + model::Vec3(0.01, -0.01, 0.02), ref.q_dot};
  for (auto _ : state) {
    auto out = control::step(c, cs, ref, est, 0.1);
    benchmark::DoNotOptimize(out);
    est.q(0) += 1e-12;
  }
}
BENCHMARK(BM_ControllerStepLaw)->Arg(0)->ArgName("robust");
BENCHMARK(BM_ControllerStepLaw)->Arg(1)->ArgName("robust");

void BM_ObserverStep(benchmark::State& state) {
  observer::SlidingModeParams p;
  observer::SlidingModeState s;
  model::Vec3 q(0.5, 0.0, -1.57);
  for (auto _ : state) {
    auto e = observer::step(p, s, q, 0.1);
    benchmark::DoNotOptimize(e);
    q(0) += 1e-4;
  }
}
BENCHMARK(BM_ObserverStep);

void BM_PlantRk4Step(benchmark::State& state) {
  const sim::TorquePlant plant{sim::TorquePlantParams{}};
  sim::PlantState s;
  s.q = model::Vec3(0.5, 0, -1.57);
  s.q_dot = model::Vec3(0, -0.1, -0.2);
  const model::Vec3 tau(0.1, 0.05, 0.12);
  for (auto _ : state) {
    sim::rk4_step(plant, s, tau, 0.0025);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_PlantRk4Step);

void BM_WheelSpeedPlantRk4Step(benchmark::State& state) {
  const sim::WheelSpeedPlant plant{sim::WheelSpeedPlantParams{}};
  sim::PlantState s;
  const model::Vec3 rpm(400, -200, 100);
  for (auto _ : state) {
    sim::rk4_step(plant, s, rpm, 0.0025);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_WheelSpeedPlantRk4Step);

void BM_PaperScenario60s(benchmark::State& state) {
  const auto scenario = scenario::load_scenario({kPaper}, {state.range(0) ? "controller.type=intelligent" : "controller.type=conventional"});
  for (auto _ : state) {
    auto rows = bringup::run_direct(scenario);
    benchmark::DoNotOptimize(rows.data());
  }
}
BENCHMARK(BM_PaperScenario60s)->Arg(1)->ArgName("intelligent")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaperScenario60s)->Arg(0)->ArgName("intelligent")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
