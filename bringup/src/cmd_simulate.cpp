// omni simulate: the direct (no-DDS) runner.
#include <chrono>
#include <cstdio>
#include <memory>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/bringup/report.hpp"

namespace omni::cli {
namespace {

struct SimulateArgs {
  std::vector<std::string> files, overrides;
  std::string controller, log;
  bool quiet = false;
};

int simulate(const Options& o, SimulateArgs a);

Run define(Options& o) {
  auto a = std::make_shared<SimulateArgs>();
  o.description(
      "Runs a scenario with the algorithms wired in one loop (no DDS) and writes the 34-column log of "
      "../shared/reference-data. Later --scenario files and --set override earlier values.");
  o.list("--scenario", a->files, "FILE", "parameter file (ROS 2 params layout), required");
  o.option("--controller", a->controller, "NAME",
           "short for --set controller.type=NAME (intelligent, conventional, pid, smc)");
  o.option("--log", a->log, "FILE", "write the run's log here");
  o.list("--set", a->overrides, "NODE.KEY=VALUE", "override one parameter");
  o.flag("-q,--quiet", a->quiet, "print nothing");
  return [o, a] { return simulate(o, *a); };
}

int simulate(const Options& o, SimulateArgs a) {
  if (a.files.empty()) o.fail("--scenario FILE is required");
  const auto& files = a.files;
  auto& overrides = a.overrides;
  const std::string& log = a.log;
  const bool quiet = a.quiet;
  if (!a.controller.empty()) {
    control::ControllerKind kind;
    if (!control::parse_kind(a.controller, kind))
      o.fail("--controller must be intelligent, conventional, pid or smc, got '" + a.controller + "'");
    overrides.push_back("controller.type=" + a.controller);
  }
  const sim::Scenario scenario = scenario::load_scenario(files, overrides);
  make_parent_directory(o, "--log", log);
  const auto start = std::chrono::steady_clock::now();
  const auto rows = bringup::run_direct(scenario);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!log.empty()) {
    scenario::LogWriter writer(log);
    for (const auto& r : rows) writer.add(r);
    writer.commit();
  }
  if (!quiet) {
    const double from = std::min(30.0, scenario.run.duration / 2), to = scenario.run.duration;
    const auto m = bringup::compute_metrics(rows, from, to);
    std::printf("simulated %s controller: %zu steps of %.4g s in %.3f ms; sum |e| over %g..%g s: x %.4f  y %.4f  phi %.4f%s%s\n",
                control::kind_name(scenario.controller.kind), rows.size(), scenario.run.period(), wall * 1e3,
                from, to, m.sum_abs[0], m.sum_abs[1], m.sum_abs[2], log.empty() ? "" : "; log ", log.c_str());
  }
  return kExitOk;
}

const Register reg("simulate", "run a scenario in the direct (no-DDS) runner and write its log", define);

}  // namespace
}  // namespace omni::cli
