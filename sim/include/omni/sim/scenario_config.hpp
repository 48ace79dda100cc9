// The configuration of one run as plain structs: the clock, the plant with its scenario
// conditions, the pose sensor, the observer and the controller. The scenario layer
// (omni/scenario/scenario.hpp) fills them from parameter files; the steppers
// (omni/sim/steppers.hpp), the direct runner and the components read them.
#pragma once

#include "omni/controller/controller.hpp"
#include "omni/observer/observer.hpp"
#include "omni/sim/plant.hpp"
#include "omni/trajectory/trajectory.hpp"

namespace omni::sim {

// Shared by every node ("/**"): the clock of the run.
struct RunParams {
  double control_rate = 10.0;  // Hz (paper simulation 10 Hz; robot 5 Hz)
  double duration = 60.0;      // s
  long steps() const;          // control periods in the run
  double period() const { return 1.0 / control_rate; }
  // Time of control step k. Every component computes time this way so that the direct
  // runner and the graph agree to the last bit.
  double time_of(long k) const { return static_cast<double>(k) / control_rate; }
};

enum class PlantKind { Torque, WheelSpeed };
enum class InitialState { OnReference, Given };

struct PlantConfig {
  PlantKind kind = PlantKind::Torque;
  double rate = 400.0;  // Hz (paper: 400 Hz)
  int substeps = 40;    // RK4 steps per control period = rate / control_rate
  TorquePlantParams torque;
  WheelSpeedPlantParams wheel_speed;
  InitialState initial = InitialState::OnReference;
  model::Vec3 initial_q = model::Vec3::Zero();
  model::Vec3 initial_q_dot = model::Vec3::Zero();
  model::Vec3 initial_offset = model::Vec3::Zero();  // added to the reference start
  // Scenario conditions beyond the paper (all inside the plant, so the DDS simulator and
  // the direct runner see them alike):
  double friction_scale = 1.0;  // friction.scale: Xi (and Coulomb) scaled, already applied to `torque`
  // step_change: from the first control period starting at or after step_change.time the
  // plant runs with `torque_after` / `wheel_speed_after` (new friction scale, payload mass).
  long step_period = -1;        // -1: no step change
  TorquePlantParams torque_after;
  WheelSpeedPlantParams wheel_speed_after;
};

enum class ObserverKind { Ideal, SlidingMode };

// What the pose sensor (odometry) delivers, before any observer sees it:
// a sample every `hold_periods` control periods (measurement.rate), `delay_periods` control
// periods old, with Gaussian noise of std dev `noise_std` (m, m, rad) drawn by a counter-based
// generator from (seed, period, coordinate): identical bits wherever the stepper runs.
struct MeasurementConfig {
  model::Vec3 noise_std = model::Vec3::Zero();
  unsigned long long seed = 1;
  int hold_periods = 1;   // control_rate / measurement.rate
  int delay_periods = 0;  // measurement.delay
  bool active() const { return hold_periods != 1 || delay_periods != 0 || !noise_std.isZero(); }
};

struct ObserverConfig {
  ObserverKind kind = ObserverKind::Ideal;
  observer::SlidingModeParams sliding_mode;
  MeasurementConfig measurement;
};

struct Scenario {
  RunParams run;
  trajectory::TrajectoryParams trajectory;
  PlantConfig plant;
  ObserverConfig observer;
  control::ControllerParams controller;
};

// Initial plant state of a run (on the reference, or given).
PlantState initial_state(const Scenario& s);
PlantState initial_state(const PlantConfig& plant, const trajectory::TrajectoryParams& traj);

}  // namespace omni::sim
