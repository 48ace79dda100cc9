// Table 1 of the paper (Eq. 28 as the authors computed it: a plain sum of |error| over the
// logged samples in the window) plus RMS and maximum error and the control effort.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "omni/scenario/log_format.hpp"

namespace omni::bringup {

struct LogMetrics {
  int samples = 0;
  std::array<double, 3> sum_abs{};   // sum over samples of |q_i - q_d,i|
  std::array<double, 3> rms{};
  std::array<double, 3> max_abs{};
  std::array<double, 3> torque_rms{};   // per wheel
  std::array<double, 3> torque_peak{};  // per wheel, max |tau|
};

LogMetrics compute_metrics(const std::vector<scenario::LogRow>& rows, double from, double to);

// 100 (1 - b / a); the paper rounds a and b to two decimals first.
double reduction_percent(double conventional, double intelligent, bool paper_rounding);

struct Comparison {
  std::string conventional_name, intelligent_name;
  double from = 30.0, to = 60.0;
  LogMetrics conventional, intelligent;
};

std::string format_table(const Comparison& c);
std::string format_json(const Comparison& c);

}  // namespace omni::bringup
