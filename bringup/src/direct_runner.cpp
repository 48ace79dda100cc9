#include "omni/bringup/direct_runner.hpp"

#include "omni/sim/steppers.hpp"

#include <algorithm>
#include <cmath>

namespace omni::bringup {

using sim::Scenario;
using sim::PlantStepper;
using sim::ObserverStepper;
using sim::initial_state;
using scenario::LogRow;
using scenario::make_row;

std::vector<LogRow> run_direct(const Scenario& s, std::vector<model::Vec3>* weight_norms,
                               const std::vector<ControllerChange>& changes,
                               const std::vector<SpeedChange>& speed_changes) {
  const long steps = s.run.steps();
  const double dt = s.run.period();
  PlantStepper plant(s.plant, s.run);
  ObserverStepper observer(s.observer, s.run);
  control::Controller controller(s.controller);
  size_t next_change = 0, next_speed = 0;
  trajectory::TimeWarp warp(s.trajectory.speed);
  control::ControllerState cstate;
  sim::PlantState state = initial_state(s);
  std::vector<LogRow> rows;
  rows.reserve(static_cast<size_t>(steps));
  if (weight_norms) {
    weight_norms->clear();
    weight_norms->reserve(static_cast<size_t>(steps));
  }
  for (long k = 0; k < steps; ++k) {
    const double t = s.run.time_of(k);
    // A run-time parameter change takes effect at the start of its step (as in the graph).
    for (; next_change < changes.size() && changes[next_change].step <= k; ++next_change) {
      const control::ControllerParams& c = changes[next_change].params;
      controller.params.eta = c.eta;
      controller.params.lambda = c.lambda;
      controller.params.weight_bound = c.weight_bound;
      controller.params.torque_limit = c.torque_limit;
    }
    for (; next_speed < speed_changes.size() && speed_changes[next_speed].step <= k; ++next_speed)
      warp.set_speed(t, speed_changes[next_speed].speed);
    const trajectory::ReferencePoint ref = trajectory::evaluate(s.trajectory, warp, t);
    const observer::Estimate est = observer.step(state.q, state.q_dot);
    const control::ControllerOutput out = control::step(controller, cstate, ref, est, dt);
    rows.push_back(make_row(t, est, ref, out));
    if (weight_norms) weight_norms->push_back(out.weight_norm);
    plant.advance(state, out.torque, out.wheel_speed_rpm);
  }
  return rows;
}

}  // namespace omni::bringup
