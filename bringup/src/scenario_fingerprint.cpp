#include "omni/bringup/scenario_fingerprint.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "omni/bringup/sha256.hpp"

namespace omni::bringup {

using sim::PlantKind;
using sim::InitialState;
using sim::PlantConfig;
using sim::ObserverKind;
using sim::ObserverConfig;
using sim::Scenario;

namespace {

// Collects "key=value" lines under a key prefix; the text is sorted at the end, so the order
// of the calls below does not matter (only that every field is visited).
class Dump {
 public:
  Dump at(const std::string& name) const { return Dump(lines_, prefix_ + name + "."); }
  void number(const std::string& key, double v) const {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    add(key, buf);
  }
  void integer(const std::string& key, long long v) const { add(key, std::to_string(v)); }
  void flag(const std::string& key, bool v) const { add(key, v ? "true" : "false"); }
  void text(const std::string& key, const std::string& v) const { add(key, v); }
  void vec3(const std::string& key, const model::Vec3& v) const {
    for (int i = 0; i < 3; ++i) number(key + "[" + std::to_string(i) + "]", v(i));
  }
  template <typename Array>
  void array(const std::string& key, const Array& a) const {
    for (size_t i = 0; i < a.size(); ++i) number(key + "[" + std::to_string(i) + "]", a[i]);
  }

  explicit Dump(std::vector<std::string>* lines) : lines_(lines) {}

 private:
  Dump(std::vector<std::string>* lines, std::string prefix) : lines_(lines), prefix_(std::move(prefix)) {}
  void add(const std::string& key, const std::string& value) const { lines_->push_back(prefix_ + key + "=" + value); }

  std::vector<std::string>* lines_;
  std::string prefix_;
};

void robot(const Dump& d, const model::RobotParams& r) {
  d.number("mass", r.mass);
  d.number("wheel_distance", r.wheel_distance);
  d.number("beta", r.beta);
  d.number("wheel_radius", r.wheel_radius);
  d.number("body_radius", r.body_radius);
}

void trajectory_params(const Dump& d, const trajectory::TrajectoryParams& t) {
  d.text("kind", trajectory::kind_name(t.kind));
  if (t.speed != 1.0) d.number("speed", t.speed);  // absent at 1: the hashes of earlier studies stay
  const Dump c = d.at("circle");
  c.number("radius", t.circle.radius);
  c.number("angular_rate", t.circle.angular_rate);
  c.number("center_x", t.circle.center_x);
  c.number("center_y", t.circle.center_y);
  c.number("heading_offset", t.circle.heading_offset);
  const Dump l = d.at("lemniscate");
  l.number("amplitude", t.lemniscate.amplitude);
  l.number("angular_rate", t.lemniscate.angular_rate);
  l.number("center_x", t.lemniscate.center_x);
  l.number("center_y", t.lemniscate.center_y);
  l.number("heading_initial", t.lemniscate.heading_initial);
  l.number("heading_rate", t.lemniscate.heading_rate);
  const Dump g = d.at("polygon");
  g.integer("sides", t.polygon.sides);
  g.number("side_length", t.polygon.side_length);
  g.number("corner_radius", t.polygon.corner_radius);
  g.number("speed", t.polygon.speed);
  g.number("center_x", t.polygon.center_x);
  g.number("center_y", t.polygon.center_y);
  g.number("heading_initial", t.polygon.heading_initial);
  g.number("heading_rate", t.polygon.heading_rate);
  const Dump m = d.at("point_to_point");
  m.vec3("start", t.point_to_point.start);
  m.vec3("goal", t.point_to_point.goal);
  m.number("max_speed", t.point_to_point.max_speed);
  m.number("max_acceleration", t.point_to_point.max_acceleration);
  m.number("start_time", t.point_to_point.start_time);
  const Dump w = d.at("circle_sweep");
  w.number("radius", t.circle_sweep.radius);
  w.number("initial_rate", t.circle_sweep.initial_rate);
  w.number("final_rate", t.circle_sweep.final_rate);
  w.number("sweep_time", t.circle_sweep.sweep_time);
  w.number("center_x", t.circle_sweep.center_x);
  w.number("center_y", t.circle_sweep.center_y);
  w.number("heading_offset", t.circle_sweep.heading_offset);
}

void torque_plant(const Dump& d, const sim::TorquePlantParams& p) {
  robot(d.at("robot"), p.robot);
  d.vec3("friction.viscous", p.friction.viscous);
  d.vec3("friction.coulomb", p.friction.coulomb);
  d.number("friction.coulomb_smoothing", p.friction.coulomb_smoothing);
  d.number("payload.mass", p.payload.mass);
  d.number("payload.offset_x", p.payload.offset_x);
  d.number("payload.offset_y", p.payload.offset_y);
  d.number("slip", p.slip);
  d.number("torque_limit", p.torque_limit);
}

void wheel_speed_plant(const Dump& d, const sim::WheelSpeedPlantParams& p) {
  robot(d.at("robot"), p.robot);
  d.number("gear_ratio", p.gear_ratio);
  d.number("motor_time_constant", p.motor_time_constant);
  d.number("max_motor_rpm", p.max_motor_rpm);
  d.vec3("load_friction", p.load_friction);
  d.number("slip", p.slip);
}

void plant_config(const Dump& d, const PlantConfig& p) {
  d.text("kind", p.kind == PlantKind::Torque ? "torque" : "wheel_speed");
  d.number("rate", p.rate);
  d.integer("substeps", p.substeps);
  torque_plant(d.at("torque"), p.torque);
  wheel_speed_plant(d.at("wheel_speed"), p.wheel_speed);
  d.text("initial", p.initial == InitialState::OnReference ? "on_reference" : "given");
  d.vec3("initial_q", p.initial_q);
  d.vec3("initial_q_dot", p.initial_q_dot);
  d.vec3("initial_offset", p.initial_offset);
  d.number("friction_scale", p.friction_scale);
  d.integer("step_period", p.step_period);
  torque_plant(d.at("torque_after"), p.torque_after);
  wheel_speed_plant(d.at("wheel_speed_after"), p.wheel_speed_after);
}

void observer_config(const Dump& d, const ObserverConfig& o) {
  d.text("kind", o.kind == ObserverKind::Ideal ? "ideal" : "sliding_mode");
  const Dump s = d.at("sliding_mode");
  s.number("mu", o.sliding_mode.mu);
  s.number("xi", o.sliding_mode.xi);
  s.number("filter_gain", o.sliding_mode.filter_gain);
  s.integer("substeps", o.sliding_mode.substeps);
  const Dump m = d.at("measurement");
  m.vec3("noise_std", o.measurement.noise_std);
  m.integer("seed", static_cast<long long>(o.measurement.seed));
  m.integer("hold_periods", o.measurement.hold_periods);
  m.integer("delay_periods", o.measurement.delay_periods);
}

void controller_params(const Dump& d, const control::ControllerParams& c) {
  d.text("kind", control::kind_name(c.kind));
  robot(d.at("robot"), c.robot);
  d.number("inertia_scale", c.inertia_scale);
  d.vec3("lambda", c.lambda);
  d.vec3("gamma", c.gamma);
  d.vec3("eta", c.eta);
  d.vec3("weight_bound", c.weight_bound);
  d.flag("projection", c.projection);
  d.integer("shape.neurons", c.shape.neurons);
  d.array("shape.centre_over_gamma", c.shape.centre_over_gamma);
  d.array("shape.width_over_gamma", c.shape.width_over_gamma);
  d.vec3("pid.kp", c.pid.kp);
  d.vec3("pid.ki", c.pid.ki);
  d.vec3("pid.kd", c.pid.kd);
  d.vec3("pid.integral_limit", c.pid.integral_limit);
  d.flag("pid.feedforward", c.pid.feedforward);
  d.vec3("smc.gain", c.smc.gain);
  d.vec3("smc.boundary", c.smc.boundary);
  const auto& t = c.torque_to_speed;
  d.text("torque_to_speed.mode", t.mode == control::TorqueToSpeedParams::Mode::Gain ? "gain" : "filter");
  d.number("torque_to_speed.gain", t.gain);
  d.number("torque_to_speed.filter_input_gain", t.filter_input_gain);
  d.number("torque_to_speed.filter_pole", t.filter_pole);
  d.number("torque_to_speed.clamp_rpm", t.clamp_rpm);
  d.number("torque_limit", c.torque_limit);
  d.number("combined_error_limit", c.combined_error_limit);
  d.text("delay_compensation", c.predict_by_age ? "predict" : "none");
  d.number("delay_compensation_max_age", c.max_prediction);
  d.number("delay_compensation_lead", c.prediction_lead);
  d.number("delay_compensation_gear_ratio", c.prediction_gear_ratio);
  d.number("delay_compensation_motor_lag", c.prediction_motor_lag);
}

}  // namespace

std::string canonical_text(const Scenario& s) {
  std::vector<std::string> lines;
  const Dump root(&lines);
  root.number("run.control_rate", s.run.control_rate);
  root.number("run.duration", s.run.duration);
  trajectory_params(root.at("trajectory"), s.trajectory);
  plant_config(root.at("plant"), s.plant);
  observer_config(root.at("observer"), s.observer);
  controller_params(root.at("controller"), s.controller);
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (size_t i = 0; i < lines.size(); ++i) {
    // A key twice would make the text ambiguous: a programming error in the dump above.
    if (i > 0 && lines[i].substr(0, lines[i].find('=')) == lines[i - 1].substr(0, lines[i - 1].find('=')))
      throw std::logic_error("canonical_text: key written twice: " + lines[i]);
    text += lines[i] + "\n";
  }
  return text;
}

std::string parameters_hash(const Scenario& s) { return sha256_hex(canonical_text(s)).substr(0, 16); }

}  // namespace omni::bringup
