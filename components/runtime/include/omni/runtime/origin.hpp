// Who sent a sample, for the input guard (input_guard.hpp), and the receiver's pace
// (step_input.hpp) from a component's parameters.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>

#include "omni/core/transport.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/scenario/limits.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/scenario/timing.hpp"

namespace omni::runtime {

inline SampleOrigin origin_of(const core::MessageInfo& m) { return SampleOrigin{m.publisher_id, m.end_of_run}; }

// "01.0f.1a.2b.3c.4d.5e.6f.70.81.92.a3|0.0.1.3": a GUID as Fast DDS prints it (prefix|entity).
inline std::string gid_string(const core::Gid& g) {
  std::string s;
  char b[4];
  for (size_t i = 0; i < 16; ++i) {
    std::snprintf(b, sizeof b, i < 12 ? "%02x" : "%x", g[i]);
    s += b;
    if (i < 11) s += '.';
    else if (i == 11) s += '|';
    else if (i < 15) s += '.';
  }
  return s;
}

// The pace of a component's inputs: lockstep, or realtime on the graph's time scale, with
// the clock lost after watchdog_periods (at least 2) without a step.
inline Pace pace_of(const sim::RunParams& run, const scenario::TimingParams& timing, const scenario::InputLimits& l) {
  Pace p;
  p.period = run.period();
  p.max_future = l.max_future;
  p.realtime = timing.mode == scenario::TimeMode::Realtime;
  p.time_scale = timing.time_scale;
  p.reanchor_after = timing.wall(std::max(2.0, timing.watchdog_periods) * run.period());
  return p;
}

}  // namespace omni::runtime
