// omni simulate: the direct (no-DDS) runner.
#include <algorithm>
#include <map>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <memory>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/params.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/bringup/report.hpp"

namespace omni::cli {
namespace {

// t, s (Eq. 20), ||w_i|| (Eq. 24), d_hat (Eq. 22), torque (Eq. 18): written like a log, to
// "<path>.tmp" and renamed when complete.
void write_internals(const std::string& path, const std::vector<scenario::LogRow>& rows,
                     const std::vector<model::Vec3>& weight_norms) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw scenario::LogError("cannot write " + tmp);
  std::fprintf(f, "t,s_x,s_y,s_phi,w_norm_x,w_norm_y,w_norm_phi,d_hat_x,d_hat_y,d_hat_phi,torque_1,torque_2,torque_3\n");
  namespace col = scenario::col;
  for (size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    std::fprintf(f, "%.17g", r[col::t]);
    for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.17g", r[col::s + i]);
    for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.17g", weight_norms[k](i));
    for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.17g", r[col::d_hat + i]);
    for (int i = 0; i < 3; ++i) std::fprintf(f, ",%.17g", r[col::torque + i]);
    std::fprintf(f, "\n");
  }
  const bool ok = std::fflush(f) == 0 && !std::ferror(f);
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw scenario::LogError("cannot write " + path);
  }
}

struct SimulateArgs {
  std::vector<std::string> files, overrides, set_at;
  std::string controller, log, internals;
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
           "short for --set controller.type=NAME (intelligent, intelligent_robust, conventional, pid, smc)");
  o.option("--log", a->log, "FILE", "write the run's log here (its folder created when missing)");
  o.pairs("--set-at", a->set_at, "STEP NODE.KEY=VALUE",
          "change controller.rbf.eta, controller.lambda, controller.rbf.weight_bound, controller.torque_limit or "
          "trajectory.speed at the start of step STEP (as set_parameters does in the graph); with --log, each change is "
          "written to <log without .log>.<node>.params.log");
  o.option("--internals", a->internals, "FILE",
           "the controller's state per period as CSV (t, s, ||w|| of each network after its update, d_hat, torque)");
  o.list("--set", a->overrides, "NODE.KEY=VALUE", "override one parameter");
  o.flag("-q,--quiet", a->quiet, "print nothing");
  return [o, a] { return simulate(o, *a); };
}

int simulate(const Options& o, SimulateArgs a) {
  if (a.files.empty()) o.fail("--scenario FILE is required");
  const auto& files = a.files;
  auto& overrides = a.overrides;
  const std::string& log = a.log;
  const std::string& internals = a.internals;
  const bool quiet = a.quiet;
  if (!a.controller.empty()) {
    control::ControllerKind kind;
    if (!control::parse_kind(a.controller, kind))
      o.fail("--controller must be intelligent, intelligent_robust, conventional, pid or smc, got '" + a.controller + "'");
    overrides.push_back("controller.type=" + a.controller);
  }
  const sim::Scenario scenario = scenario::load_scenario(files, overrides);
  // --set-at: each change validated by the loader on top of the ones before it.
  std::vector<bringup::ControllerChange> changes;
  std::vector<bringup::SpeedChange> speed_changes;
  std::map<std::string, std::vector<std::string>> change_lines;  // node -> sidecar lines
  {
    std::vector<std::pair<long, std::string>> at;
    for (size_t i = 0; i + 1 < a.set_at.size(); i += 2) {
      char* end = nullptr;
      const long step = std::strtol(a.set_at[i].c_str(), &end, 10);
      if (a.set_at[i].empty() || *end != '\0' || step < 0)
        o.fail("--set-at " + a.set_at[i] + ": the step is a whole number >= 0");
      const std::string& text = a.set_at[i + 1];
      const std::string key = text.substr(0, text.find('='));
      static const char* kRuntime[] = {"controller.rbf.eta", "controller.lambda", "controller.rbf.weight_bound",
                                       "controller.torque_limit", "trajectory.speed"};
      bool runtime = false;
      for (const char* k : kRuntime) runtime = runtime || key == k;
      if (text.find('=') == std::string::npos || !runtime)
        throw params::ConfigError("command line", text,
                                  "--set-at changes controller.rbf.eta, controller.lambda, controller.rbf.weight_bound, "
                                  "controller.torque_limit or trajectory.speed (the others are read at configure time only)");
      at.emplace_back(step, text);
    }
    std::stable_sort(at.begin(), at.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<std::string> with = overrides;
    for (const auto& [step, text] : at) {
      with.push_back(text);
      const sim::Scenario changed = scenario::load_scenario(files, with);
      const std::string node = text.substr(0, text.find('.'));
      if (node == "trajectory") speed_changes.push_back({step, changed.trajectory.speed});
      else changes.push_back({step, changed.controller});
      char t[64];
      std::snprintf(t, sizeof t, "step=%ld t=%.6f ", step, scenario.run.time_of(step));
      const std::string key = text.substr(node.size() + 1, text.find('=') - node.size() - 1);
      const YAML::Node v = YAML::Load(text.substr(text.find('=') + 1));
      YAML::Emitter e;
      e << YAML::Flow << v;
      change_lines[node].push_back(std::string(t) + node + " " + key + "=" + e.c_str() + " (--set-at " +
                                   std::to_string(step) + ")");
      if (!quiet) std::fprintf(stderr, "%s: parameter %s = %s from step %ld (--set-at %ld)\n", node.c_str(), key.c_str(),
                               e.c_str(), step, step);
    }
  }
  make_parent_directory(o, "--log", log);
  make_parent_directory(o, "--internals", internals);
  const auto start = std::chrono::steady_clock::now();
  std::vector<model::Vec3> weight_norms;
  const auto rows = bringup::run_direct(scenario, internals.empty() ? nullptr : &weight_norms, changes, speed_changes);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!log.empty()) {
    scenario::LogWriter writer(log);
    for (const auto& r : rows) writer.add(r);
    writer.commit();
    const std::string stem = log.size() > 4 && log.compare(log.size() - 4, 4, ".log") == 0 ? log.substr(0, log.size() - 4) : log;
    for (const auto& [node, lines] : change_lines) {
      const std::string side = stem + "." + node + ".params.log";
      std::FILE* f = std::fopen(side.c_str(), "w");
      if (f == nullptr) throw scenario::LogError("cannot write " + side);
      for (const auto& l : lines) std::fprintf(f, "%s\n", l.c_str());
      std::fclose(f);
    }
  }
  if (!internals.empty()) write_internals(internals, rows, weight_norms);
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
