// A scenario: every parameter of one run, read from ROS 2 params files and validated.
// Each component reads its own part (the same functions serve the direct runner and
// the DDS components, so both see exactly the same numbers).
#pragma once

#include <string>
#include <vector>

#include "omni/scenario/params.hpp"
#include "omni/sim/scenario_config.hpp"

namespace omni::scenario {

using sim::InitialState;
using sim::MeasurementConfig;
using sim::ObserverConfig;
using sim::ObserverKind;
using sim::PlantConfig;
using sim::PlantKind;
using sim::RunParams;
using sim::Scenario;

// Node names of the sections in a params file.
inline constexpr const char* kTrajectoryNode = "trajectory";
inline constexpr const char* kPlantNode = "plant";
inline constexpr const char* kObserverNode = "observer";
inline constexpr const char* kControllerNode = "controller";

RunParams load_run(const params::ParameterSet& p);
model::RobotParams load_robot(const params::ParameterSet& p);
trajectory::TrajectoryParams load_trajectory(const params::ParameterSet& p);
PlantConfig load_plant(const params::ParameterSet& p, const RunParams& run);
ObserverConfig load_observer(const params::ParameterSet& p, const RunParams& run);
ObserverConfig load_observer(const params::ParameterSet& p);  // run clock read from p
// A controller section: controller.type, what every controller of the robot reads
// (load_controller_model) and the keys of each law (rbf.*, pid.*, smc.*).
control::ControllerParams load_controller(const params::ParameterSet& p);
// What any controller of this robot reads, whatever its law: robot.*, inertia_scale
// (M_hat), lambda (Eq. 20), torque_limit, combined_error_limit and torque_to_speed.*.
control::ControllerParams load_controller_model(const params::ParameterSet& p);

// The inputs of the robust variant's design rule (control::design_robust): the reference's peak
// |q_d_dot| per coordinate, sampled at every control period of the run, the bandwidth of the
// velocity estimate (the sliding-mode observer's filter gain; unbounded for the ideal one), the
// measurement's latency (delay + (hold - 1) / 2 control periods) and the control period.
control::RobustDesignInputs robust_design_inputs(const trajectory::TrajectoryParams& t, const RunParams& run,
                                                 const ObserverConfig& o);
// The same from the trajectory's and the observer's parameter sets (a component reads them as
// its siblings, with its process's overrides: core::NodeOptions::sibling_params).
control::RobustDesignInputs robust_design_inputs(const params::ParameterSet& trajectory,
                                                 const params::ParameterSet& observer, const RunParams& run);
// The same when only the controller's own parameter set is at hand (validating a launch file):
// the trajectory and observer sections of its files, in its namespace, without overrides.
control::RobustDesignInputs robust_design_inputs(const params::ParameterSet& controller);

// The whole scenario from params files plus overrides "node.key=value" (e.g.
// "controller.type=conventional"); every node's unknown keys are rejected.
Scenario load_scenario(const std::vector<std::string>& files,
                       const std::vector<std::string>& overrides = {},
                       const std::string& ns = "");

}  // namespace omni::scenario
