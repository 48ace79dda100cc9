#include "omni/scenario/timing.hpp"

#include <string>

namespace omni::scenario {

TimingParams load_timing(const params::ParameterSet& p) {
  TimingParams t;
  const std::string mode = p.get_string("time_mode", {"lockstep", "realtime"}, "lockstep");
  t.mode = mode == "lockstep" ? TimeMode::Lockstep : TimeMode::Realtime;
  t.time_scale = p.get_double("time_scale", params::Range::open_closed(0.0, 1000.0), 1.0);
  t.watchdog_periods = p.get_double("watchdog_periods", params::Range::closed(1.0, 1000.0), 2.0);
  return t;
}

}  // namespace omni::scenario
