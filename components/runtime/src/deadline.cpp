#include "omni/runtime/deadline.hpp"

#include <algorithm>
#include <cstdio>

namespace omni::runtime {

double DeadlineMonitor::arrived(long k, std::chrono::steady_clock::time_point now) {
  if (!started_) {
    started_ = true;
    k0_ = k;
    t0_ = now;
  }
  if (last_k_ >= 0 && k > last_k_ + 1) misses_ += static_cast<uint64_t>(k - last_k_ - 1);  // skipped periods
  last_k_ = std::max(last_k_, k);
  // Offset of this arrival from the ideal periodic schedule; the schedule's phase is the
  // earliest offset seen so far (the first sample may itself have come late).
  const double offset = std::chrono::duration<double>(now - t0_).count() - (k - k0_) * period_;
  best_offset_ = lateness_.empty() ? offset : std::min(best_offset_, offset);
  const double lateness = offset - best_offset_;
  lateness_.push_back(offset);
  if (lateness > 0.5 * period_) ++misses_;
  return lateness;
}

std::string DeadlineMonitor::summary() const {
  std::vector<double> v = lateness_;
  for (double& x : v) x -= best_offset_;  // lateness against the schedule's final phase
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(f * (v.size() - 1) + 0.5))]; };
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %zu periods, lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms, %llu deadline misses",
                name_.c_str(), v.size(), q(0.5) * 1e3, q(0.99) * 1e3, v.empty() ? 0.0 : v.back() * 1e3,
                static_cast<unsigned long long>(misses_));
  return buf;
}

}  // namespace omni::runtime
