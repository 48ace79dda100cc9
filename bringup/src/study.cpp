#include "omni/bringup/study.hpp"

#include "omni/sim/steppers.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "omni/bringup/build_version.hpp"
#include "omni/bringup/direct_runner.hpp"
#include "omni/bringup/scenario_fingerprint.hpp"
#include "omni/bringup/sha256.hpp"
#include "omni/scenario/params.hpp"
#include "omni/scenario/yaml_file.hpp"

namespace omni::bringup {

using sim::Scenario;
using sim::PlantStepper;
using scenario::load_scenario;
using scenario::LogRow;
namespace col = scenario::col;

using sim::Scenario;
using sim::PlantStepper;
using scenario::load_scenario;
using scenario::LogRow;
namespace col = scenario::col;

using params::ConfigError;

namespace {
std::string directory_of(const std::string& file) {
  const auto slash = file.find_last_of('/');
  return slash == std::string::npos ? std::string() : file.substr(0, slash + 1);
}
std::string stem_of(const std::string& file) {
  const auto slash = file.find_last_of('/');
  std::string name = slash == std::string::npos ? file : file.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}
// " (line N)" of a node of the study file, for messages (as the params loader writes it).
std::string line_of(const YAML::Node& n) {
  const int line = n ? n.Mark().line : -1;
  return line >= 0 ? " (line " + std::to_string(line + 1) + ")" : "";
}
std::vector<std::string> strings(const YAML::Node& n, const std::string& file, const std::string& key) {
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) throw ConfigError(file, key, "expected a list of strings \"node.key=value\"" + line_of(n));
  for (const auto& e : n) {
    if (!e.IsScalar()) throw ConfigError(file, key, "expected a list of strings \"node.key=value\"" + line_of(e));
    out.push_back(e.Scalar());
  }
  return out;
}
bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c == ',' || c == '/' || c == '=' || c == '"' || c == '\n' || c == ' ') return false;
  return true;
}
}  // namespace

StudySpec load_study(const std::string& file) {
  const YAML::Node root = omni::params::load_yaml_file(file, "study file");  // bounded: yaml_file.hpp
  if (!root.IsMap()) throw ConfigError(file, "", "a study file is a map with base, axes (and name, set, window)");
  StudySpec s;
  s.file = file;
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "name" && k != "base" && k != "set" && k != "window" && k != "axes")
      throw ConfigError(file, k, "unknown key (one of name|base|set|window|axes)" + line_of(kv.first));
  }
  s.name = root["name"] ? root["name"].as<std::string>() : stem_of(file);
  if (!valid_name(s.name))
    throw ConfigError(file, "name", "must be a plain name (no spaces , / = \")" + line_of(root["name"]));
  for (const auto& b : strings(root["base"], file, "base"))
    s.base.push_back(!b.empty() && b[0] == '/' ? b : directory_of(file) + b);
  if (s.base.empty()) throw ConfigError(file, "base", "missing (a list of scenario files)");
  s.common = strings(root["set"], file, "set");
  if (root["window"]) {
    const YAML::Node w = root["window"];
    if (!w.IsSequence() || w.size() != 2)
      throw ConfigError(file, "window", "expected [from, to] in seconds" + line_of(w));
    try {
      s.from = w[0].as<double>();
      s.to = w[1].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(file, "window", "expected [from, to] in seconds" + line_of(w));
    }
    if (!(s.from >= 0.0 && s.to > s.from)) throw ConfigError(file, "window", "expected 0 <= from < to" + line_of(w));
    s.has_window = true;
  }
  const YAML::Node axes = root["axes"];
  if (!axes || !axes.IsMap() || axes.size() == 0)
    throw ConfigError(file, "axes", "missing (a map: axis name -> {value name: [overrides]})");
  for (const auto& a : axes) {
    StudyAxis axis;
    axis.name = a.first.as<std::string>();
    const std::string key = "axes." + axis.name;
    if (!valid_name(axis.name))
      throw ConfigError(file, key, "axis names must be plain names (no spaces , / = \")" + line_of(a.first));
    if (!a.second.IsMap() || a.second.size() == 0)
      throw ConfigError(file, key, "expected a map of value name -> [overrides]" + line_of(a.first));
    for (const auto& v : a.second) {
      StudyAxisValue value;
      value.name = v.first.as<std::string>();
      value.line = v.first.Mark().line >= 0 ? v.first.Mark().line + 1 : 0;
      if (!valid_name(value.name))
        throw ConfigError(file, key + "." + value.name,
                          "value names must be plain names (no spaces , / = \")" + line_of(v.first));
      value.overrides = strings(v.second, file, key + "." + value.name);
      axis.values.push_back(value);
    }
    s.axes.push_back(axis);
  }
  // Each axis value must load: check it once against the base (cheap, and names the culprit;
  // omni study then loads every combination before it runs one).
  for (const auto& axis : s.axes) {
    for (const auto& v : axis.values) {
      std::vector<std::string> o = s.common;
      o.insert(o.end(), v.overrides.begin(), v.overrides.end());
      try {
        load_scenario(s.base, o);
      } catch (const ConfigError& e) {
        throw ConfigError(file, "axes." + axis.name + "." + v.name,
                          "does not load" + (v.line ? " (line " + std::to_string(v.line) + ")" : std::string()) +
                              ": " + e.what());
      }
    }
  }
  return s;
}

std::vector<StudyRun> expand(const StudySpec& spec) {
  std::vector<StudyRun> runs(1);
  for (const auto& axis : spec.axes) {
    std::vector<StudyRun> next;
    for (const auto& r : runs) {
      for (const auto& v : axis.values) {
        StudyRun n = r;
        n.id += (n.id.empty() ? "" : "/") + axis.name + "=" + v.name;
        n.values.push_back(v.name);
        n.lines.push_back(v.line);
        n.overrides.insert(n.overrides.end(), v.overrides.begin(), v.overrides.end());
        next.push_back(n);
      }
    }
    runs.swap(next);
  }
  for (size_t i = 0; i < runs.size(); ++i) {
    runs[i].index = static_cast<long>(i);
    std::vector<std::string> o = spec.common;
    o.insert(o.end(), runs[i].overrides.begin(), runs[i].overrides.end());
    runs[i].overrides = o;
  }
  return runs;
}

Scenario load_run_scenario(const StudySpec& spec, const StudyRun& run) { return load_scenario(spec.base, run.overrides); }

Window window_of(const StudySpec& spec, const Scenario& s) {
  return spec.has_window ? Window{spec.from, spec.to} : Window{s.run.duration / 2.0, s.run.duration};
}

RunResult run_one(const StudySpec& spec, const Scenario& s) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<model::Vec3> weight_norms;
  const std::vector<LogRow> rows = run_direct(s, &weight_norms);
  RunResult r;
  const Window window = window_of(spec, s);
  r.from = window.from;
  r.to = window.to;
  r.metrics = compute_metrics(rows, r.from, r.to);
  const PlantStepper plant(s.plant, s.run);
  const double eps = 1e-9;
  long saturated = 0, steps = 0, run_steps = 0;
  double variation = 0.0, run_variation = 0.0;
  std::array<std::vector<double>, 3> abs_s;
  long at_bound[3] = {0, 0, 0}, window_rows = 0;
  for (size_t k = 0; k < rows.size(); ++k) {
    const LogRow& row = rows[k];
    const model::Vec3 tau(row[col::torque], row[col::torque + 1], row[col::torque + 2]);
    const model::Vec3 rpm(row[col::rpm], row[col::rpm + 1], row[col::rpm + 2]);
    if (plant.saturated(tau, rpm)) ++saturated;
    double change = 0.0;
    if (k > 0) {
      for (int i = 0; i < 3; ++i) change += std::fabs(row[col::torque + i] - rows[k - 1][col::torque + i]);
      run_variation += change;
      ++run_steps;
    }
    const double t = row[col::t];
    if (t < r.from - eps || t > r.to + eps) continue;
    ++window_rows;
    for (int i = 0; i < 3; ++i) {
      abs_s[i].push_back(std::fabs(row[col::s + i]));
      // The clamp of Eq. 24 returns mu itself: equality marks a period spent on the bound.
      if (weight_norms[k](i) >= s.controller.weight_bound(i) * (1.0 - 1e-12) && weight_norms[k](i) > 0.0) ++at_bound[i];
    }
    for (int i = 0; i < 3; ++i) r.max_abs_d_hat[i] = std::max(r.max_abs_d_hat[i], std::fabs(row[col::d_hat + i]));
    if (k > 0) {
      variation += change;
      ++steps;
    }
  }
  for (int i = 0; i < 3; ++i) {
    auto& v = abs_s[i];
    if (!v.empty()) {
      const size_t mid = v.size() / 2;
      std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
      r.median_abs_s[i] = v[mid];
    }
    r.weight_at_bound[i] = window_rows ? static_cast<double>(at_bound[i]) / static_cast<double>(window_rows) : 0.0;
  }
  r.torque_variation_run = run_steps ? run_variation / static_cast<double>(run_steps) : 0.0;
  r.saturation_time = static_cast<double>(saturated) * s.run.period();
  r.torque_variation = steps ? variation / static_cast<double>(steps) : 0.0;
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

namespace {
const char* kCoord[3] = {"x", "y", "phi"};
std::string round_trip(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
void num(std::string& out, double v) { out += "," + round_trip(v); }
std::string quoted(const std::string& v) {
  std::string o = "\"";
  for (char c : v) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}
}  // namespace

RunProvenance provenance(const StudySpec& spec, const StudyRun& run, const Scenario& scenario) {
  // Everything of the study file that reaches this run's row, one line each, in order (the
  // order of the overrides matters: a later one wins). Not the rest of the file: another
  // axis value, a comment or the order of the values leave this run alone.
  std::string text = "run_id=" + run.id + "\n";
  for (size_t a = 0; a < run.values.size() && a < spec.axes.size(); ++a)
    text += "value." + spec.axes[a].name + "=" + run.values[a] + "\n";
  for (size_t i = 0; i < run.overrides.size(); ++i) text += "override." + std::to_string(i) + "=" + run.overrides[i] + "\n";
  const Window window = window_of(spec, scenario);
  text += "window=" + round_trip(window.from) + "," + round_trip(window.to) + "\n";
  RunProvenance p;
  p.params_hash = parameters_hash(scenario);
  p.study_hash = sha256_hex(text).substr(0, 16);
  p.version = build_version();
  return p;
}

std::string csv_header(const StudySpec& spec) {
  std::string h = "run_id";
  for (const auto& a : spec.axes) h += "," + a.name;
  h += ",from,to,samples";
  for (const char* m : {"sum_abs", "rms", "max_abs"})
    for (const char* c : kCoord) h += std::string(",") + m + "_" + c;
  for (int i = 1; i <= 3; ++i) h += ",torque_rms_" + std::to_string(i);
  for (int i = 1; i <= 3; ++i) h += ",torque_peak_" + std::to_string(i);
  h += ",torque_variation,saturation_time";
  for (const char* c : kCoord) h += std::string(",max_abs_d_hat_") + c;
  h += ",torque_variation_run";
  for (const char* c : kCoord) h += std::string(",median_abs_s_") + c;
  for (const char* c : kCoord) h += std::string(",weight_at_bound_") + c;
  h += ",params_hash,study_hash,omni_version,overrides,wall_time";
  return h;
}

std::string csv_row(const StudySpec& spec, const StudyRun& run, const RunResult& r, const RunProvenance& p) {
  (void)spec;
  std::string line = run.id;
  for (const auto& v : run.values) line += "," + v;
  num(line, r.from);
  num(line, r.to);
  line += "," + std::to_string(r.metrics.samples);
  for (const auto* m : {&r.metrics.sum_abs, &r.metrics.rms, &r.metrics.max_abs})
    for (double v : *m) num(line, v);
  for (double v : r.metrics.torque_rms) num(line, v);
  for (double v : r.metrics.torque_peak) num(line, v);
  num(line, r.torque_variation);
  num(line, r.saturation_time);
  for (double v : r.max_abs_d_hat) num(line, v);
  num(line, r.torque_variation_run);
  for (double v : r.median_abs_s) num(line, v);
  for (double v : r.weight_at_bound) num(line, v);
  line += "," + p.params_hash + "," + p.study_hash + "," + p.version;  // no commas in any of them
  std::string joined;
  for (const auto& o : run.overrides) joined += (joined.empty() ? "" : ";") + o;
  line += "," + quoted(joined);
  char buf[40];
  std::snprintf(buf, sizeof buf, ",%.6f", r.wall_time);
  return line + buf;
}

}  // namespace omni::bringup
