// The plant, the pose sensor and the observer of a run, advanced one control period at a
// time. The direct runner and the DDS components (plant, observer) call these same classes,
// so both give the same bits.
#pragma once

#include <vector>

#include "omni/sim/scenario_config.hpp"

namespace omni::sim {

// The plant of a scenario, advanced one control period at a time (command held:
// zero-order hold, `substeps` RK4 steps at the plant rate).
// Every plant condition of the scenario lives here (friction scale, payload, slip, torque
// limit, the step change at `step_period`, which is read from state.period), so the DDS
// simulator, which calls this same class, reproduces the direct runner bit for bit.
class PlantStepper {
 public:
  PlantStepper(const PlantConfig& config, const RunParams& run);
  // Advances one control period and counts it in state.period.
  void advance(PlantState& state, const model::Vec3& torque, const model::Vec3& rpm) const;
  // True when the motors could not deliver this command (torque limit or rpm clamp).
  bool saturated(const model::Vec3& torque, const model::Vec3& rpm) const;
  // The disturbance the controller's model sees at this state and command.
  model::Vec3 disturbance(const PlantState& state, const model::Vec3& torque,
                          const model::Mat3& model_inertia_inverse) const;
  const PlantConfig& config() const { return config_; }

 private:
  PlantConfig config_;
  TorquePlant torque_, torque_after_;
  WheelSpeedPlant wheel_, wheel_after_;
  double h_;
};

// The pose sensor of MeasurementConfig: sample and hold, delay, seeded noise. Fixed-size
// history (no allocation per step).
class MeasurementStage {
 public:
  static constexpr int kMaxDelay = 1000;
  explicit MeasurementStage(const MeasurementConfig& config);
  // Period k's true pose and velocity in, what the sensor reports at period k out.
  void apply(model::Vec3& q, model::Vec3& q_dot);
  // Standard normal deviate number `index` of stream `seed` (counter-based: splitmix64 +
  // Box-Muller), the same bits for the same arguments on any thread or process.
  static double normal(unsigned long long seed, unsigned long long index);

 private:
  MeasurementConfig config_;
  std::vector<model::Vec3> q_history_, q_dot_history_;  // ring buffers, sized once
  long k_ = 0;
  model::Vec3 held_q_ = model::Vec3::Zero(), held_q_dot_ = model::Vec3::Zero();
};

// The observer of a scenario, one control period at a time.
class ObserverStepper {
 public:
  ObserverStepper(const ObserverConfig& config, const RunParams& run)
      : config_(config), measurement_(config.measurement), dt_(run.period()) {}
  // measured: the pose the plant (or robot) reports; truth: q_dot for the ideal observer.
  observer::Estimate step(const model::Vec3& measured_q, const model::Vec3& true_q_dot);
  bool needs_truth() const { return config_.kind == ObserverKind::Ideal; }

 private:
  ObserverConfig config_;
  MeasurementStage measurement_;
  observer::SlidingModeState state_;
  double dt_;
};

}  // namespace omni::sim
