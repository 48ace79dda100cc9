#include "omni/runtime/time_owner.hpp"

#include <algorithm>
#include <cstdio>

#include "omni/runtime/lockstep.hpp"

namespace omni::runtime {

void TimeOwner::wait_for_graph(std::chrono::nanoseconds settle, std::function<void()> ready) {
  settle_ = settle;
  ready_ = std::move(ready);
  gate_ = StartGate{};
  deadline_ = Clock::now() + kStartupMatchTimeout;
  wait_step();
}

// Runs at the start, at every matching change of the Context and at the times an event
// cannot mark: the end of the settle and the start-up deadline.
void TimeOwner::wait_step() {
  if (!node_->active() || !ready_) return;
  const uint64_t graph = node_->context().graph_generation();  // before the test: no change is missed
  const auto now = Clock::now();
  const bool present = present_();
  if (gate_.ready(present, now, settle_) || now > deadline_) {
    auto ready = std::move(ready_);
    ready_ = nullptr;
    ready();
    return;
  }
  if (!graph_event_armed_) {
    graph_event_armed_ = true;
    node_->context().post_on_graph_change(graph, [this] {
      graph_event_armed_ = false;
      wait_step();
    });
  }
  // Matched and settling: look again in 5 ms; else at the deadline.
  const auto when = present ? now + std::chrono::milliseconds(5) : deadline_ + std::chrono::milliseconds(1);
  if (!timer_at_ || when < *timer_at_) {
    timer_at_ = when;
    const uint64_t token = ++timer_token_;
    node_->post_at(when, [this, token] {
      if (token != timer_token_) return;  // superseded by an earlier one
      timer_at_.reset();
      wait_step();
    });
  }
}

void TimeOwner::run_periods(Clock::time_point start, std::chrono::nanoseconds period,
                            std::function<bool(Clock::time_point)> on_end) {
  const auto end = start + period;
  const uint64_t generation = ++period_generation_;
  node_->post_at(end, [this, end, period, generation, on_end = std::move(on_end)]() mutable {
    if (generation != period_generation_ || !node_->active() || node_->is_finished()) return;
    if (on_end(end) && !node_->is_finished()) run_periods(end, period, std::move(on_end));
  });
}

std::chrono::microseconds TimeOwner::retransmit_delay(bool commanded, std::chrono::microseconds full) const {
  static constexpr std::chrono::microseconds kStart{10000};
  if (commanded) return full;
  return std::min(full, kStart * (1L << std::min(start_repeats_, 10)));
}

bool TimeOwner::command_writer_lost(const core::LivelinessChangedStatus& st, const std::string& who,
                                    bool stopped_before) {
  if (st.not_alive_count_change > 0 || (st.alive_count == 0 && st.alive_count_change < 0)) {
    std::fprintf(stderr, "%s: wheel_command writer lost liveliness (alive %d, not alive %d): commanding zero\n",
                 who.c_str(), st.alive_count, st.not_alive_count);
    return true;
  }
  if (st.alive_count_change > 0 && stopped_before)
    std::fprintf(stderr, "%s: wheel_command writer alive (alive %d)\n", who.c_str(), st.alive_count);
  return false;
}

}  // namespace omni::runtime
