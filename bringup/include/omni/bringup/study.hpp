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
#pragma once

#include <string>
#include <vector>

#include "omni/bringup/report.hpp"

namespace omni::bringup {

struct StudyAxisValue {
  std::string name;
  std::vector<std::string> overrides;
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
  double wall_time = 0.0;          // s
};
RunResult run_one(const StudySpec& spec, const StudyRun& run);

// The CSV header and one row (numbers with 17 significant digits).
std::string csv_header(const StudySpec& spec);
std::string csv_row(const StudySpec& spec, const StudyRun& run, const RunResult& r);

}  // namespace omni::bringup
