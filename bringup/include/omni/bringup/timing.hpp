// How a graph keeps time (DESIGN.md "Time"), shared by every component ("/**" or "*."):
//
//   time_mode: lockstep   the simulator owns time and waits for each command (lockstep.hpp)
//   time_mode: realtime   the simulator steps the plant on the wall clock at its rate and
//                         never waits; the other components react to each sample as it
//                         comes; late or missing commands are counted and held, and a
//                         watchdog stops the robot when they stop coming.
//   time_scale: 4.0       realtime runs 4x faster than the wall clock (every component and
//                         any hardware emulator honours it), so long scenarios test quickly.
#pragma once

#include <chrono>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include "omni/core/params.hpp"

namespace omni::bringup {

enum class TimeMode { Lockstep, Realtime };

struct TimingParams {
  TimeMode mode = TimeMode::Lockstep;
  double time_scale = 1.0;       // sim seconds per wall second (realtime)
  // Realtime: no fresh input for this many periods -> stop. 2 periods: a dead controller is
  // noticed 0.2-0.3 s after it died at 10 Hz.
  double watchdog_periods = 2.0;
  // Wall-clock length of a sim-time interval.
  std::chrono::nanoseconds wall(double sim_seconds) const {
    return std::chrono::nanoseconds(static_cast<int64_t>(sim_seconds / time_scale * 1e9));
  }
};

TimingParams load_timing(const params::ParameterSet& p);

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

}  // namespace omni::bringup
