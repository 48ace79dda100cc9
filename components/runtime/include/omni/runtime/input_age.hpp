// How old the inputs a step used were: the age of a sample at step k is the step's time
// minus the sample's stamp (the time its measurement was taken: a hardware bridge stamps
// each pose with its estimated acquisition time, the simulator with the step's own time).
// A sample older than one control period is a late input: its step is counted as a
// deadline miss, as a period whose input did not come in time.
//
// The distribution is kept in bins 2 % wide from 10 us to 100 s (about 3 KB, for runs of any
// length); a percentile is its bin's upper edge (within 2 %), the maximum is exact.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace omni::runtime {

class InputAge {
 public:
  static constexpr double kFloor = 1e-5;   // s: the first bin holds everything up to this
  static constexpr double kGrowth = 1.02;  // each bin 2 % wider than the one before
  static constexpr int kBins = 815;        // kFloor * kGrowth^814 > 100 s; older ones go into the last

  // `late_after`: the age from which a sample is late (the control period); 0 disables.
  explicit InputAge(double late_after = 0.0) : late_after_(late_after) {}

  // Records one step's input age (s); returns true when it is late. Negative ages (a stamp
  // after the step's time: clocks apart) count as 0.
  bool add(double age) {
    age = std::max(0.0, age);
    if (bins_.empty()) bins_.assign(kBins, 0);
    const int b = age <= kFloor ? 0 : std::min(kBins - 1, 1 + static_cast<int>(std::log(age / kFloor) / std::log(kGrowth)));
    ++bins_[b];
    ++count_;
    max_ = std::max(max_, age);
    const bool late = late_after_ > 0.0 && age > late_after_ + 1e-9;
    if (late) ++late_;
    return late;
  }
  uint64_t count() const { return count_; }
  uint64_t late() const { return late_; }
  double max() const { return max_; }
  // The p-quantile (0 < p <= 1), s; 0 without samples.
  double percentile(double p) const {
    if (count_ == 0) return 0.0;
    const uint64_t rank = std::max<uint64_t>(1, static_cast<uint64_t>(p * count_ + 0.999999));
    uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= rank) return std::min(max_, kFloor * std::pow(kGrowth, b));
    }
    return max_;
  }
  // "N poses, age p50 12.3 ms, p99 45.6 ms, max 78.9 ms; 2 late (older than 200 ms)"
  std::string summary(const std::string& what) const {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%llu %s, age p50 %.1f ms, p99 %.1f ms, max %.1f ms; %llu late (older than %.0f ms)",
                  (unsigned long long)count_, what.c_str(), 1e3 * percentile(0.5), 1e3 * percentile(0.99), 1e3 * max_,
                  (unsigned long long)late_, 1e3 * late_after_);
    return buf;
  }

 private:
  double late_after_;
  std::vector<uint32_t> bins_;
  uint64_t count_ = 0, late_ = 0;
  double max_ = 0.0;
};

}  // namespace omni::runtime
