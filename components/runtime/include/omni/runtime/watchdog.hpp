// Input watchdog (realtime): the inputs of a component stopped coming. It looks every
// `period` of wall clock and calls `on_stale` when `armed()` and nothing was fed for `limit`;
// it stops looking when the node finishes or is deactivated (activation starts it again).
// Runs on the node's executor, like every callback of the component.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "omni/core/component.hpp"

namespace omni::runtime {

class InputWatchdog {
 public:
  using Clock = std::chrono::steady_clock;
  void configure(core::Node& node, std::chrono::nanoseconds period, std::chrono::nanoseconds limit,
                 std::function<bool()> armed, std::function<void()> on_stale) {
    node_ = &node;
    period_ = period;
    limit_ = limit;
    armed_ = std::move(armed);
    on_stale_ = std::move(on_stale);
  }
  void start() {
    last_ = Clock::now();
    tick(++generation_);  // a tick of an earlier activation, still queued, ends its chain
  }
  void feed(Clock::time_point now) { last_ = now; }
  Clock::time_point last_fed() const { return last_; }

 private:
  void tick(uint64_t generation) {
    if (generation != generation_ || node_ == nullptr || node_->is_finished() || !node_->active()) return;
    if (armed_() && Clock::now() - last_ > limit_) on_stale_();
    node_->post_after(period_, [this, generation] { tick(generation); });
  }

  core::Node* node_ = nullptr;
  std::chrono::nanoseconds period_{0}, limit_{0};
  std::function<bool()> armed_;
  std::function<void()> on_stale_;
  Clock::time_point last_;
  uint64_t generation_ = 0;
};

}  // namespace omni::runtime
