#include "omni/bringup/report.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace omni::bringup {

using scenario::LogRow;
namespace col = scenario::col;

LogMetrics compute_metrics(const std::vector<LogRow>& rows, double from, double to) {
  LogMetrics m;
  std::array<double, 3> sq{}, tsq{};
  const double eps = 1e-9;  // sample times like 30.000000000000004 belong to the window
  for (const auto& r : rows) {
    const double t = r[col::t];
    if (t < from - eps || t > to + eps) continue;
    ++m.samples;
    for (int i = 0; i < 3; ++i) {
      const double e = std::fabs(r[col::error + i]);
      m.sum_abs[i] += e;
      sq[i] += e * e;
      m.max_abs[i] = std::max(m.max_abs[i], e);
      const double tau = std::fabs(r[col::torque + i]);
      tsq[i] += tau * tau;
      m.torque_peak[i] = std::max(m.torque_peak[i], tau);
    }
  }
  for (int i = 0; i < 3; ++i) {
    m.rms[i] = m.samples ? std::sqrt(sq[i] / m.samples) : 0.0;
    m.torque_rms[i] = m.samples ? std::sqrt(tsq[i] / m.samples) : 0.0;
  }
  return m;
}

double reduction_percent(double conventional, double intelligent, bool paper_rounding) {
  if (paper_rounding) {
    conventional = std::round(conventional * 100.0) / 100.0;
    intelligent = std::round(intelligent * 100.0) / 100.0;
  }
  if (conventional == 0.0) return 0.0;
  return 100.0 * (1.0 - intelligent / conventional);
}

namespace {
const char* kNames[3] = {"x", "y", "phi"};

std::string line(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}
}  // namespace

std::string format_table(const Comparison& c) {
  const auto& a = c.conventional;
  const auto& b = c.intelligent;
  std::string s;
  s += line("Table 1: sum of |q - q_d| over the logged samples with %g <= t <= %g s\n", c.from, c.to);
  s += line("  conventional: %s (%d samples)\n  intelligent:  %s (%d samples)\n\n", c.conventional_name.c_str(),
            a.samples, c.intelligent_name.c_str(), b.samples);
  s += line("%-8s %14s %14s %15s\n", "", "Conventional", "Intelligent", "Reduction (%)");
  for (int i = 0; i < 3; ++i) {
    const std::string label = std::string("E_") + kNames[i];
    s += line("%-8s %14.2f %14.2f %15.2f\n", label.c_str(), a.sum_abs[i], b.sum_abs[i],
              reduction_percent(a.sum_abs[i], b.sum_abs[i], true));
  }
  s += line("Reduction computed the paper's way, from the sums rounded to two decimals;\n"
            "from the unrounded sums: %.2f, %.2f, %.2f %%.\n\n",
            reduction_percent(a.sum_abs[0], b.sum_abs[0], false),
            reduction_percent(a.sum_abs[1], b.sum_abs[1], false),
            reduction_percent(a.sum_abs[2], b.sum_abs[2], false));
  s += line("%-22s %14s %14s\n", "Error", "Conventional", "Intelligent");
  for (int i = 0; i < 3; ++i) {
    s += line("%-22s %14.6f %14.6f\n", (std::string("RMS ") + kNames[i]).c_str(), a.rms[i], b.rms[i]);
  }
  for (int i = 0; i < 3; ++i) {
    s += line("%-22s %14.6f %14.6f\n", (std::string("max |") + kNames[i] + "|").c_str(), a.max_abs[i], b.max_abs[i]);
  }
  s += line("\n%-22s %14s %14s\n", "Control effort", "Conventional", "Intelligent");
  for (int i = 0; i < 3; ++i) {
    s += line("%-22s %14.6f %14.6f\n", (std::string("RMS torque wheel ") + std::to_string(i + 1)).c_str(),
              a.torque_rms[i], b.torque_rms[i]);
  }
  for (int i = 0; i < 3; ++i) {
    s += line("%-22s %14.6f %14.6f\n", (std::string("peak torque wheel ") + std::to_string(i + 1)).c_str(),
              a.torque_peak[i], b.torque_peak[i]);
  }
  return s;
}

namespace {
std::string json_string(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') { out += '\\'; out += ch; }
    else if (static_cast<unsigned char>(ch) < 0x20) out += line("\\u%04x", ch);
    else out += ch;
  }
  return out + "\"";
}
std::string json_xyz(const std::array<double, 3>& v) {
  return line("{\"x\": %.17g, \"y\": %.17g, \"phi\": %.17g}", v[0], v[1], v[2]);
}
std::string json_wheels(const std::array<double, 3>& v) {
  return line("[%.17g, %.17g, %.17g]", v[0], v[1], v[2]);
}
std::string json_metrics(const std::string& name, const LogMetrics& m) {
  return "{\"log\": " + json_string(name) + ", \"samples\": " + std::to_string(m.samples) +
         ", \"sum_abs\": " + json_xyz(m.sum_abs) + ", \"rms\": " + json_xyz(m.rms) +
         ", \"max_abs\": " + json_xyz(m.max_abs) + ", \"torque_rms\": " + json_wheels(m.torque_rms) +
         ", \"torque_peak\": " + json_wheels(m.torque_peak) + "}";
}
}  // namespace

std::string format_json(const Comparison& c) {
  std::array<double, 3> paper{}, exact{};
  for (int i = 0; i < 3; ++i) {
    paper[i] = reduction_percent(c.conventional.sum_abs[i], c.intelligent.sum_abs[i], true);
    exact[i] = reduction_percent(c.conventional.sum_abs[i], c.intelligent.sum_abs[i], false);
  }
  return line("{\"window\": {\"from\": %.17g, \"to\": %.17g}, ", c.from, c.to) +
         "\"conventional\": " + json_metrics(c.conventional_name, c.conventional) +
         ", \"intelligent\": " + json_metrics(c.intelligent_name, c.intelligent) +
         ", \"reduction_percent\": " + json_xyz(paper) +
         ", \"reduction_percent_unrounded\": " + json_xyz(exact) +
         ", \"reduction_rounding\": \"paper: sums rounded to two decimals first\"}\n";
}

}  // namespace omni::bringup
