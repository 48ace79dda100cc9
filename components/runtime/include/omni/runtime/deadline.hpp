// Realtime deadline accounting and the time owner's start gate (DESIGN.md "Time"); the
// timing parameters themselves are omni/scenario/timing.hpp.
#pragma once

#include <chrono>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include "omni/scenario/timing.hpp"

namespace omni::runtime {

using scenario::TimeMode;
using scenario::TimingParams;



// Realtime: the DDS DEADLINE of a control-path stream (state_estimate, wheel_command), in
// wall-clock time: 1.5 control periods, i.e. the next sample more than half a period late,
// which is also what DeadlineMonitor counts as a miss. Both ends of a topic use it (DDS
// matches a reader only with writers offering a deadline at least as short). Lockstep arms
// no DDS deadline: there deadlines count in simulation time (steps), never wall time.
// Realtime never retransmits, so step 0 must not go out before the whole graph can carry
// it. A time owner (simulator, bridge) sees only its own links matched; the links between
// the others (observer -> controller, trajectory -> controller) are discovered at about
// the same moment. Once its own are there it waits this long more (wall clock) before
// step 0. (Seen without it: the first one to three control periods were lost.)
inline constexpr std::chrono::milliseconds kRealtimeStartSettle{300};

// The time owner's gate before step 0: ready once its own links have been matched for
// `settle` without a break (at once for a settle of 0).
class StartGate {
 public:
  bool ready(bool links_matched, std::chrono::steady_clock::time_point now, std::chrono::nanoseconds settle) {
    if (!links_matched) {
      since_.reset();
      return false;
    }
    if (!since_) since_ = now;
    return now - *since_ >= settle;
  }

 private:
  std::optional<std::chrono::steady_clock::time_point> since_;
};

inline std::chrono::nanoseconds input_deadline(const TimingParams& t, double period_s) { return t.wall(1.5 * period_s); }

// Deadline accounting of one component's input or output stream in realtime mode: the
// lateness of each period's sample against the ideal periodic schedule (phase = the earliest
// arrival offset seen), misses (later than half a period, or a skipped period), summarised
// at the end of the run.
class DeadlineMonitor {
 public:
  DeadlineMonitor(std::string name, double period_wall_s) : name_(std::move(name)), period_(period_wall_s) {}
  // Sample of period k arrived now; returns its lateness in seconds.
  double arrived(long k, std::chrono::steady_clock::time_point now);
  void missed(long count = 1) { misses_ += count; }
  uint64_t misses() const { return misses_; }
  uint64_t samples() const { return static_cast<uint64_t>(lateness_.size()); }
  std::string summary() const;  // "name: N samples, lateness p50/p99/max ..., M misses"

 private:
  std::string name_;
  double period_;
  bool started_ = false;
  long k0_ = 0;
  long last_k_ = -1;
  std::chrono::steady_clock::time_point t0_;
  std::vector<double> lateness_;  // offsets from the schedule, seconds
  double best_offset_ = 0.0;
  uint64_t misses_ = 0;
};

}  // namespace omni::runtime
