// The direct (no-DDS) runner: the algorithms of a scenario wired in one loop, for batch
// studies and as the reference the DDS graph must reproduce bit for bit.
#pragma once

#include <vector>

#include "omni/scenario/log_format.hpp"
#include "omni/sim/scenario_config.hpp"

namespace omni::bringup {

// Runs the whole scenario and returns its log rows (one per control period). With
// `weight_norms`, also the controller's ||w_i|| after each period's update (Eq. 24; zero for
// the controllers without a network), one entry per row: the state the 34-column log of
// the authors has no column for.
//
// `changes`: the controller's run-time parameters (rbf.eta, lambda, rbf.weight_bound,
// torque_limit: what the controller component takes through set_parameters) from the start of
// step `step` on, in step order (omni simulate --set-at), as the DDS graph applies them.
// `speed_changes`: the trajectory's speed from the start of step `step` on, likewise.
struct ControllerChange {
  long step;
  control::ControllerParams params;  // eta, lambda, weight_bound, torque_limit are taken from it
};
struct SpeedChange {
  long step;
  double speed;
};
std::vector<scenario::LogRow> run_direct(const sim::Scenario& s, std::vector<model::Vec3>* weight_norms = nullptr,
                                         const std::vector<ControllerChange>& changes = {},
                                         const std::vector<SpeedChange>& speed_changes = {});

}  // namespace omni::bringup
