// The time owner of a graph (DESIGN.md "Time"): the plant simulator, or the hardware bridge
// in its place. Written once for both:
//   - the graph wait before step 0: ready once the owner's own links (its command reader,
//     its clock and pose writers) have been matched for `settle` without a break, or at the
//     start-up deadline (kStartupMatchTimeout); driven by the Context's matching events, not
//     by polling, so step 0 goes out as soon as the last link matches;
//   - realtime periods: the end of each control period on the wall clock;
//   - lockstep retransmission: the back-off before a step nobody answered is published again;
//   - the liveliness stop: a command writer lost its liveliness (its process died or hung).
// Every callback runs on the node's executor, like the component's own.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "omni/core/component.hpp"
#include "omni/runtime/deadline.hpp"

namespace omni::runtime {

class TimeOwner {
 public:
  using Clock = std::chrono::steady_clock;

  // `present`: the owner's own links are matched.
  void configure(core::Node& node, std::function<bool()> present) {
    node_ = &node;
    present_ = std::move(present);
  }

  // Before step 0 (at activation): runs `ready` once, on the executor, when the links have
  // been matched for `settle` or the start-up deadline passed. A deactivation (cancel())
  // stops the wait; the next activation waits again with a new deadline.
  void wait_for_graph(std::chrono::nanoseconds settle, std::function<void()> ready);

  // Realtime: `on_end(end)` at the end of each period of `period` (wall clock) from `start`;
  // it returns false to stop. Stops by itself when the node finishes or is inactive.
  void run_periods(Clock::time_point start, std::chrono::nanoseconds period, std::function<bool(Clock::time_point)> on_end);

  // A pending period end or graph wait does nothing any more (deactivation).
  void cancel() {
    ++period_generation_;
    ready_ = nullptr;
  }

  // Lockstep: how long to wait for the answer to a step before publishing it again. Until the
  // first command came, the links between the other components may still be matching (the
  // owner sees only its own): step 0 is repeated after 10 ms, backing off (20, 40 ... ms, up to
  // `full`) so that a container whose executor round takes longer is not flooded; after the
  // first command, `full`. Repeats never change a result: answers come from caches.
  std::chrono::microseconds retransmit_delay(bool commanded, std::chrono::microseconds full) const;
  // A step was published again; before the first command, the next delay doubles.
  void repeated(bool commanded) {
    if (!commanded) ++start_repeats_;
  }

  // A wheel_command writer lost its liveliness, or the last one left: true, and says so on
  // stderr ("... lost liveliness ... commanding zero"); a writer alive again after a stop is
  // reported too (false).
  static bool command_writer_lost(const core::LivelinessChangedStatus& st, const std::string& who, bool stopped_before);

 private:
  void wait_step();

  core::Node* node_ = nullptr;
  std::function<bool()> present_;
  std::function<void()> ready_;
  std::chrono::nanoseconds settle_{0};
  StartGate gate_;
  Clock::time_point deadline_;
  bool graph_event_armed_ = false;
  std::optional<Clock::time_point> timer_at_;
  uint64_t timer_token_ = 0;
  uint64_t period_generation_ = 0;
  int start_repeats_ = 0;
};

}  // namespace omni::runtime
