// omni study: a matrix of scenario runs (axes of named override sets over a base scenario),
// run in parallel through the direct runner, journaled per run so that an interrupted study
// resumes where it stopped, summarised as a CSV, a Markdown report and plots.
//
// Study file (YAML):
//   name: paper_matrix                 # optional; default: the file's stem
//   base: [../paper_scenario.yaml]     # scenario files, relative to the study file
//   set: [run.duration=60]             # overrides applied to every run (optional)
//   window: [30, 60]                   # metrics window, s (default [duration/2, duration])
//   axes:                              # the matrix: every combination of one value per axis
//     controller:                      # axis name
//       conventional: [controller.type=conventional]   # value name: its overrides
//       intelligent: [controller.type=intelligent]
//     friction: {"0.5x": [plant.friction.scale=0.5], "1x": [], "2x": [plant.friction.scale=2]}
//
// A run's overrides are `set`, then each axis's value in axis order; `omni simulate
// --scenario BASE --set O1 --set O2 ...` with the same list gives the same bits.
//
// Each row records what the run was computed from (RunProvenance): a rerun into the same
// directory reuses a journaled run only when all of it still agrees (docs/study.md).
#pragma once

#include <string>
#include <vector>

#include "omni/bringup/report.hpp"
#include "omni/scenario/scenario.hpp"

namespace omni::bringup {

struct StudyAxisValue {
  std::string name;
  std::vector<std::string> overrides;
  int line = 0;  // of its name in the study file (0: unknown), for messages
};
struct StudyAxis {
  std::string name;
  std::vector<StudyAxisValue> values;
};

struct StudySpec {
  std::string file, name;
  std::vector<std::string> base;     // absolute or relative to the working directory
  std::vector<std::string> common;   // `set`
  bool has_window = false;
  double from = 0.0, to = 0.0;
  std::vector<StudyAxis> axes;
};

struct StudyRun {
  long index = 0;
  std::string id;                      // "axis=value/axis=value..."
  std::vector<std::string> values;     // one per axis
  std::vector<std::string> overrides;  // common + the axes' values
  std::vector<int> lines;              // the study file's line of each axis value (for messages)
};

// Throws params::ConfigError naming the file and key on a malformed study file.
StudySpec load_study(const std::string& file);
std::vector<StudyRun> expand(const StudySpec& spec);

// The metrics of one run as the study records them.
struct RunResult {
  LogMetrics metrics;
  double from = 0.0, to = 0.0;
  double saturation_time = 0.0;    // s over the whole run with the command beyond what the motors deliver
  double torque_variation = 0.0;   // mean |tau_k - tau_k-1| per step over the window, summed over wheels (chatter)
  double max_abs_d_hat[3] = {0, 0, 0};  // over the window
  double torque_variation_run = 0.0;    // torque_variation over the whole run (from t = 0)
  double median_abs_s[3] = {0, 0, 0};   // median |s_i| over the window (Eq. 20)
  double weight_at_bound[3] = {0, 0, 0};  // fraction of the window's periods with ||w_i|| = mu_i (Eq. 24)
  double wall_time = 0.0;          // s
};
// A run's scenario: the base files with the run's overrides (throws params::ConfigError).
sim::Scenario load_run_scenario(const StudySpec& spec, const StudyRun& run);
RunResult run_one(const StudySpec& spec, const sim::Scenario& scenario);

// The metrics window of a run, s: the study's `window`, else the second half of the run.
struct Window {
  double from = 0.0, to = 0.0;
};
Window window_of(const StudySpec& spec, const sim::Scenario& scenario);

// What a run is computed from, in three parts; the journal keeps them in the columns
// params_hash, study_hash and omni_version, and a journaled run is reused only when all three
// equal the current run's.
struct RunProvenance {
  std::string params_hash;  // parameters_hash(): every parameter of the resolved scenario
  // The run's part of the study file (its id, axis values, overrides in order and window),
  // hashed like params_hash (the first 16 hex digits of a SHA-256).
  std::string study_hash;
  std::string version;      // build_version() of the omni that ran it
  bool operator==(const RunProvenance& o) const {
    return params_hash == o.params_hash && study_hash == o.study_hash && version == o.version;
  }
  bool operator!=(const RunProvenance& o) const { return !(*this == o); }
};
RunProvenance provenance(const StudySpec& spec, const StudyRun& run, const sim::Scenario& scenario);

// The CSV header and one row (numbers with 17 significant digits).
std::string csv_header(const StudySpec& spec);
std::string csv_row(const StudySpec& spec, const StudyRun& run, const RunResult& r, const RunProvenance& p);

}  // namespace omni::bringup
