#include "omni/sim/steppers.hpp"

#include <algorithm>
#include <cmath>

namespace omni::sim {

long RunParams::steps() const { return std::lround(duration * control_rate); }

PlantStepper::PlantStepper(const PlantConfig& config, const RunParams& run)
    : config_(config), torque_(config.torque), torque_after_(config.torque_after), wheel_(config.wheel_speed),
      wheel_after_(config.wheel_speed_after), h_(run.period() / config.substeps) {}

void PlantStepper::advance(PlantState& state, const model::Vec3& torque, const model::Vec3& rpm) const {
  const bool after = config_.step_period >= 0 && state.period >= config_.step_period;
  // The command is held over the control period; RK4 at the plant rate (Sec. 4.1: 400 Hz).
  if (config_.kind == PlantKind::Torque) {
    const TorquePlant& plant = after ? torque_after_ : torque_;
    const model::Vec3 applied = saturate_torque(torque, plant.params.torque_limit);
    for (int i = 0; i < config_.substeps; ++i) rk4_step(plant, state, applied, h_);
  } else {
    const WheelSpeedPlant& plant = after ? wheel_after_ : wheel_;
    for (int i = 0; i < config_.substeps; ++i) rk4_step(plant, state, rpm, h_);
  }
  ++state.period;
}

bool PlantStepper::saturated(const model::Vec3& torque, const model::Vec3& rpm) const {
  if (config_.kind == PlantKind::Torque) {
    const double limit = config_.torque.torque_limit;
    return limit > 0.0 && torque.cwiseAbs().maxCoeff() > limit;
  }
  return rpm.cwiseAbs().maxCoeff() >= config_.wheel_speed.max_motor_rpm;
}

MeasurementStage::MeasurementStage(const MeasurementConfig& config)
    : config_(config),
      q_history_(static_cast<size_t>(config.delay_periods + 1)),
      q_dot_history_(static_cast<size_t>(config.delay_periods + 1)) {}

double MeasurementStage::normal(unsigned long long seed, unsigned long long index) {
  auto mix = [](unsigned long long z) {  // splitmix64 finaliser
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  const unsigned long long a = mix(seed * 0x9E3779B97F4A7C15ULL ^ mix(2 * index));
  const unsigned long long b = mix(seed * 0x9E3779B97F4A7C15ULL ^ mix(2 * index + 1));
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

void MeasurementStage::apply(model::Vec3& q, model::Vec3& q_dot) {
  const long n = static_cast<long>(q_history_.size());
  q_history_[static_cast<size_t>(k_ % n)] = q;
  q_dot_history_[static_cast<size_t>(k_ % n)] = q_dot;
  if (k_ % config_.hold_periods == 0) {
    // A new odometry sample: the pose of `delay` periods ago (the first one before that).
    const long src = std::max(0L, k_ - config_.delay_periods);
    held_q_ = q_history_[static_cast<size_t>(src % n)];
    held_q_dot_ = q_dot_history_[static_cast<size_t>(src % n)];
    for (int i = 0; i < 3; ++i) {
      if (config_.noise_std(i) > 0.0)
        held_q_(i) += config_.noise_std(i) * normal(config_.seed, 3ULL * static_cast<unsigned long long>(k_) + i);
    }
  }
  q = held_q_;
  q_dot = held_q_dot_;
  ++k_;
}

model::Vec3 PlantStepper::disturbance(const PlantState& state, const model::Vec3& torque,
                                      const model::Mat3& model_inertia_inverse) const {
  if (config_.kind == PlantKind::Torque)
    return sim::effective_disturbance(torque_, state, torque, model_inertia_inverse);
  return -config_.wheel_speed.load_friction.cwiseProduct(state.q_dot);
}

observer::Estimate ObserverStepper::step(const model::Vec3& measured_q, const model::Vec3& true_q_dot) {
  if (config_.measurement.active()) {
    model::Vec3 q = measured_q, q_dot = true_q_dot;
    measurement_.apply(q, q_dot);  // the sensor: rate, delay, noise
    if (config_.kind == ObserverKind::Ideal) return observer::ideal(q, q_dot);
    return observer::step(config_.sliding_mode, state_, q, dt_);
  }
  if (config_.kind == ObserverKind::Ideal) return observer::ideal(measured_q, true_q_dot);
  return observer::step(config_.sliding_mode, state_, measured_q, dt_);
}

PlantState initial_state(const PlantConfig& plant, const trajectory::TrajectoryParams& traj) {
  PlantState st;
  if (plant.initial == InitialState::OnReference) {
    const auto ref = trajectory::evaluate(traj, 0.0);  // the paper starts on the reference
    st.q = ref.q + plant.initial_offset;
    st.q_dot = ref.q_dot;
  } else {
    st.q = plant.initial_q;
    st.q_dot = plant.initial_q_dot;
  }
  st.wheel_speed = model::body_to_wheel(plant.torque.robot, st.q(2)) * st.q_dot;
  return st;
}

PlantState initial_state(const Scenario& s) { return initial_state(s.plant, s.trajectory); }

}  // namespace omni::sim
