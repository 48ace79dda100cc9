// The direct (no-DDS) runner: the algorithms of a scenario wired in one loop, for batch
// studies and as the reference the DDS graph must reproduce bit for bit.
#pragma once

#include <vector>

#include "omni/scenario/log_format.hpp"
#include "omni/sim/scenario_config.hpp"

namespace omni::bringup {

// Runs the whole scenario and returns its log rows (one per control period).
std::vector<scenario::LogRow> run_direct(const sim::Scenario& s);

}  // namespace omni::bringup
