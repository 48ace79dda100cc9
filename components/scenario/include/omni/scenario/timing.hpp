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
#include <cstdint>

#include "omni/scenario/params.hpp"

namespace omni::scenario {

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

}  // namespace omni::scenario
