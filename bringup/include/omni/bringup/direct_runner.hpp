// The step logic shared by the direct runner and the DDS components, and the direct
// (no-DDS) runner that wires the algorithms in one loop for batch studies.
#pragma once

#include <vector>

#include "omni/bringup/log_format.hpp"
#include "omni/bringup/scenario.hpp"

namespace omni::bringup {

// The plant of a scenario, advanced one control period at a time (command held:
// zero-order hold, `substeps` RK4 steps at the plant rate).
class PlantStepper {
 public:
  PlantStepper(const PlantConfig& config, const RunParams& run);
  void advance(sim::PlantState& state, const model::Vec3& torque, const model::Vec3& rpm) const;
  // The disturbance the controller's model sees at this state and command.
  model::Vec3 disturbance(const sim::PlantState& state, const model::Vec3& torque,
                          const model::Mat3& model_inertia_inverse) const;
  const PlantConfig& config() const { return config_; }

 private:
  PlantConfig config_;
  sim::TorquePlant torque_;
  sim::WheelSpeedPlant wheel_;
  double h_;
};

// The observer of a scenario, one control period at a time.
class ObserverStepper {
 public:
  ObserverStepper(const ObserverConfig& config, const RunParams& run) : config_(config), dt_(run.period()) {}
  // measured: the pose the plant (or robot) reports; truth: q_dot for the ideal observer.
  observer::Estimate step(const model::Vec3& measured_q, const model::Vec3& true_q_dot);
  bool needs_truth() const { return config_.kind == ObserverKind::Ideal; }

 private:
  ObserverConfig config_;
  observer::SlidingModeState state_;
  double dt_;
};

// Runs the whole scenario and returns its log rows (one per control period).
std::vector<LogRow> run_direct(const Scenario& s);

}  // namespace omni::bringup
