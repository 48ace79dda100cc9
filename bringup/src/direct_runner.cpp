#include "omni/bringup/direct_runner.hpp"

namespace omni::bringup {

PlantStepper::PlantStepper(const PlantConfig& config, const RunParams& run)
    : config_(config), torque_(config.torque), wheel_(config.wheel_speed),
      h_(run.period() / config.substeps) {}

void PlantStepper::advance(sim::PlantState& state, const model::Vec3& torque, const model::Vec3& rpm) const {
  // The command is held over the control period; RK4 at the plant rate (Sec. 4.1: 400 Hz).
  if (config_.kind == PlantKind::Torque) {
    for (int i = 0; i < config_.substeps; ++i) sim::rk4_step(torque_, state, torque, h_);
  } else {
    for (int i = 0; i < config_.substeps; ++i) sim::rk4_step(wheel_, state, rpm, h_);
  }
}

model::Vec3 PlantStepper::disturbance(const sim::PlantState& state, const model::Vec3& torque,
                                      const model::Mat3& model_inertia_inverse) const {
  if (config_.kind == PlantKind::Torque)
    return sim::effective_disturbance(torque_, state, torque, model_inertia_inverse);
  return -config_.wheel_speed.load_friction.cwiseProduct(state.q_dot);
}

observer::Estimate ObserverStepper::step(const model::Vec3& measured_q, const model::Vec3& true_q_dot) {
  if (config_.kind == ObserverKind::Ideal) return observer::ideal(measured_q, true_q_dot);
  return observer::step(config_.sliding_mode, state_, measured_q, dt_);
}

std::vector<LogRow> run_direct(const Scenario& s) {
  const long steps = s.run.steps();
  const double dt = s.run.period();
  PlantStepper plant(s.plant, s.run);
  ObserverStepper observer(s.observer, s.run);
  const control::Controller controller(s.controller);
  control::ControllerState cstate;
  sim::PlantState state = initial_state(s);
  std::vector<LogRow> rows;
  rows.reserve(static_cast<size_t>(steps));
  for (long k = 0; k < steps; ++k) {
    const double t = s.run.time_of(k);
    const trajectory::ReferencePoint ref = trajectory::evaluate(s.trajectory, t);
    const observer::Estimate est = observer.step(state.q, state.q_dot);
    const control::ControllerOutput out = control::step(controller, cstate, ref, est, dt);
    rows.push_back(make_row(t, est, ref, out));
    plant.advance(state, out.torque, out.wheel_speed_rpm);
  }
  return rows;
}

}  // namespace omni::bringup
