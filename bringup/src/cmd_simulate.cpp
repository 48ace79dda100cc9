// omni simulate: the direct (no-DDS) runner.
#include <chrono>
#include <cstdio>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/bringup/report.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni simulate --scenario FILE [--scenario FILE2 ...] [--controller intelligent|conventional|pid|smc]\n"
    "                     [--log FILE] [--set node.key=value ...] [--quiet]\n\n"
    "Runs a scenario with the algorithms wired in one loop (no DDS) and writes the\n"
    "34-column log of ../shared/reference-data. Later --scenario files and --set override\n"
    "earlier values; --controller is short for --set controller.type=NAME.\n";

int simulate(const std::vector<std::string>& argv) {
  Args args("simulate", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  const auto files = args.values("scenario");
  auto overrides = args.values("set");
  const std::string controller = args.value("controller");
  const std::string log = args.value("log");
  const bool quiet = args.flag("quiet");
  args.finish();
  if (files.empty()) args.usage_error("--scenario FILE is required");
  if (!controller.empty()) {
    control::ControllerKind kind;
    if (!control::parse_kind(controller, kind))
      args.usage_error("--controller must be intelligent, conventional, pid or smc, got '" + controller + "'");
    overrides.push_back("controller.type=" + controller);
  }
  const sim::Scenario scenario = scenario::load_scenario(files, overrides);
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

const Register reg("simulate", "run a scenario in the direct (no-DDS) runner and write its log", simulate);

}  // namespace
}  // namespace omni::cli
