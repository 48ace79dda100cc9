#include "omni/scenario/scenario.hpp"

#include <cmath>

#include "omni/scenario/log_format.hpp"
#include "omni/scenario/timing.hpp"

namespace omni::scenario {

using params::ConfigError;
using params::ParameterSet;
using params::Range;

namespace {
model::Vec3 vec3(const std::vector<double>& v) { return model::Vec3(v[0], v[1], v[2]); }
std::vector<double> list(const model::Vec3& v) { return {v(0), v(1), v(2)}; }
constexpr double kPi = 3.14159265358979323846;
}  // namespace


RunParams load_run(const ParameterSet& p) {
  RunParams r;
  r.control_rate = p.get_double("control_rate", Range::open_closed(0.0, 100000.0), 10.0);
  r.duration = p.get_double("duration", Range::open_closed(0.0, 1e7), 60.0);
  if (r.steps() < 1)
    throw ConfigError(p.origin("duration"), "duration", "the run must last at least one control period");
  return r;
}

model::RobotParams load_robot(const ParameterSet& p) {
  model::RobotParams r;
  r.mass = p.get_double("robot.mass", Range::open_closed(0.0, 1e4), r.mass);
  r.wheel_distance = p.get_double("robot.wheel_distance", Range::open_closed(0.0, 100.0), r.wheel_distance);
  const double beta_deg = p.get_double("robot.beta_deg", {0.0, 90.0, true, true}, 60.0);
  r.beta = beta_deg * kPi / 180.0;
  r.wheel_radius = p.get_double("robot.wheel_radius", Range::open_closed(0.0, 10.0), r.wheel_radius);
  r.body_radius = p.get_double("robot.body_radius", Range::open_closed(0.0, 100.0), r.body_radius);
  return r;
}

trajectory::TrajectoryParams load_trajectory(const ParameterSet& p) {
  trajectory::TrajectoryParams t;
  const std::string type =
      p.get_string("type", {"circle", "lemniscate", "rounded_polygon", "point_to_point", "circle_sweep"}, "circle");
  trajectory::parse_kind(type, t.kind);
  t.speed = p.get_double("speed", Range::closed(0.0, 10.0), t.speed);
  auto& c = t.circle;
  c.radius = p.get_double("circle.radius", Range::open_closed(0.0, 1000.0), c.radius);
  c.angular_rate = p.get_double("circle.angular_rate", Range::any(), c.angular_rate);
  const auto cc = p.get_doubles("circle.center", 2, Range::any(), std::vector<double>{0.0, 0.0});
  c.center_x = cc[0];
  c.center_y = cc[1];
  c.heading_offset = p.get_double("circle.heading_offset", Range::any(), c.heading_offset);
  auto& l = t.lemniscate;
  l.amplitude = p.get_double("lemniscate.amplitude", Range::open_closed(0.0, 1000.0), l.amplitude);
  l.angular_rate = p.get_double("lemniscate.angular_rate", Range::any(), l.angular_rate);
  const auto lc = p.get_doubles("lemniscate.center", 2, Range::any(), std::vector<double>{0.0, 0.0});
  l.center_x = lc[0];
  l.center_y = lc[1];
  l.heading_initial = p.get_double("lemniscate.heading_initial", Range::any(), l.heading_initial);
  l.heading_rate = p.get_double("lemniscate.heading_rate", Range::any(), l.heading_rate);
  auto& g = t.polygon;
  g.sides = p.get_int("rounded_polygon.sides", Range::closed(3, 64), g.sides);
  g.side_length = p.get_double("rounded_polygon.side_length", Range::open_closed(0.0, 1000.0), g.side_length);
  g.corner_radius = p.get_double("rounded_polygon.corner_radius", Range::open_closed(0.0, 1000.0), g.corner_radius);
  g.speed = p.get_double("rounded_polygon.speed", Range::open_closed(0.0, 100.0), g.speed);
  const auto gc = p.get_doubles("rounded_polygon.center", 2, Range::any(), std::vector<double>{0.0, 0.0});
  g.center_x = gc[0];
  g.center_y = gc[1];
  g.heading_initial = p.get_double("rounded_polygon.heading_initial", Range::any(), g.heading_initial);
  g.heading_rate = p.get_double("rounded_polygon.heading_rate", Range::any(), g.heading_rate);
  auto& m = t.point_to_point;
  m.start = vec3(p.get_doubles("point_to_point.start", 3, Range::closed(-1e4, 1e4), list(m.start)));
  m.goal = vec3(p.get_doubles("point_to_point.goal", 3, Range::closed(-1e4, 1e4), list(m.goal)));
  m.max_speed = p.get_double("point_to_point.max_speed", Range::open_closed(0.0, 100.0), m.max_speed);
  m.max_acceleration = p.get_double("point_to_point.max_acceleration", Range::open_closed(0.0, 1000.0), m.max_acceleration);
  m.start_time = p.get_double("point_to_point.start_time", Range::closed(0.0, 1e7), m.start_time);
  auto& w = t.circle_sweep;
  w.radius = p.get_double("circle_sweep.radius", Range::open_closed(0.0, 1000.0), w.radius);
  w.initial_rate = p.get_double("circle_sweep.initial_rate", Range::closed(-100.0, 100.0), w.initial_rate);
  w.final_rate = p.get_double("circle_sweep.final_rate", Range::closed(-100.0, 100.0), w.final_rate);
  w.sweep_time = p.get_double("circle_sweep.sweep_time", Range::open_closed(0.0, 1e7), w.sweep_time);
  const auto wc = p.get_doubles("circle_sweep.center", 2, Range::any(), std::vector<double>{0.0, 0.0});
  w.center_x = wc[0];
  w.center_y = wc[1];
  w.heading_offset = p.get_double("circle_sweep.heading_offset", Range::any(), w.heading_offset);
  return t;
}

PlantConfig load_plant(const ParameterSet& p, const RunParams& run) {
  PlantConfig c;
  const std::string model = p.get_string("model", {"torque", "wheel_speed"}, "torque");
  c.kind = model == "torque" ? PlantKind::Torque : PlantKind::WheelSpeed;
  c.rate = p.get_double("rate", Range::open_closed(0.0, 1e6), 400.0);
  const double ratio = c.rate / run.control_rate;
  c.substeps = static_cast<int>(std::lround(ratio));
  if (c.substeps < 1 || std::fabs(ratio - c.substeps) > 1e-9 * ratio)
    throw ConfigError(p.origin("rate").empty() ? p.describe_origin() : p.origin("rate"), p.node_name() + ".rate",
                      "must be a whole multiple of control_rate (" + std::to_string(run.control_rate) +
                          " Hz), got " + std::to_string(c.rate) + " Hz");
  const model::RobotParams robot = load_robot(p);
  c.torque.robot = robot;
  c.wheel_speed.robot = robot;
  const Range friction = Range::closed(0.0, 1e4);
  c.torque.friction.viscous = vec3(p.get_doubles("friction.viscous", 3, friction, list(c.torque.friction.viscous)));
  c.torque.friction.coulomb = vec3(p.get_doubles("friction.coulomb", 3, friction, list(c.torque.friction.coulomb)));
  c.torque.friction.coulomb_smoothing =
      p.get_double("friction.coulomb_smoothing", Range::open_closed(0.0, 10.0), c.torque.friction.coulomb_smoothing);
  auto& w = c.wheel_speed;
  w.gear_ratio = p.get_double("wheel_speed.gear_ratio", Range::open_closed(0.0, 1000.0), w.gear_ratio);
  w.motor_time_constant = p.get_double("wheel_speed.motor_time_constant", Range::open_closed(0.0, 10.0), w.motor_time_constant);
  w.max_motor_rpm = p.get_double("wheel_speed.max_motor_rpm", Range::open_closed(0.0, 1e5), w.max_motor_rpm);
  w.load_friction = vec3(p.get_doubles("wheel_speed.load_friction", 3, friction, list(w.load_friction)));
  // Conditions beyond the paper.
  const Range scale_range = Range::closed(0.0, 100.0);
  c.friction_scale = p.get_double("friction.scale", scale_range, 1.0);
  const sim::FrictionParams paper_friction = c.torque.friction;
  const model::Vec3 paper_load = w.load_friction;
  auto scaled = [&](double k, sim::FrictionParams& f, model::Vec3& load) {
    f = paper_friction;
    f.viscous = k * paper_friction.viscous;  // k = 1 leaves the bits alone
    f.coulomb = k * paper_friction.coulomb;
    load = k * paper_load;
  };
  scaled(c.friction_scale, c.torque.friction, w.load_friction);
  const double slip = p.get_double("slip", Range::open_closed(0.0, 1.0), 1.0);
  c.torque.slip = slip;
  w.slip = slip;
  c.torque.torque_limit = p.get_double("saturation.torque", Range::closed(0.0, 1e6), 0.0);
  auto& pl = c.torque.payload;
  pl.mass = p.get_double("payload.mass", Range::closed(0.0, 1000.0), 0.0);
  const auto offset = p.get_doubles("payload.offset", 2, Range::closed(-10.0, 10.0), std::vector<double>{0.0, 0.0});
  pl.offset_x = offset[0];
  pl.offset_y = offset[1];
  c.torque_after = c.torque;
  c.wheel_speed_after = w;
  if (p.has("step_change.time") || p.has("step_change.friction_scale") || p.has("step_change.payload_mass")) {
    const double at = p.get_double("step_change.time", Range::closed(0.0, 1e7));
    c.step_period = static_cast<long>(std::ceil(at * run.control_rate - 1e-9));
    const double k = p.get_double("step_change.friction_scale", scale_range, c.friction_scale);
    scaled(k, c.torque_after.friction, c.wheel_speed_after.load_friction);
    c.torque_after.payload.mass = p.get_double("step_change.payload_mass", Range::closed(0.0, 1000.0), pl.mass);
  }
  const std::string init = p.get_string("initial_state", {"on_reference", "given"}, "on_reference");
  c.initial = init == "on_reference" ? InitialState::OnReference : InitialState::Given;
  c.initial_q = vec3(p.get_doubles("initial.q", 3, Range::any(), list(c.initial_q)));
  c.initial_q_dot = vec3(p.get_doubles("initial.q_dot", 3, Range::any(), list(c.initial_q_dot)));
  c.initial_offset = vec3(p.get_doubles("initial.offset", 3, Range::any(), list(c.initial_offset)));
  return c;
}

ObserverConfig load_observer(const ParameterSet& p) { return load_observer(p, load_run(p)); }

ObserverConfig load_observer(const ParameterSet& p, const RunParams& run) {
  ObserverConfig c;
  const std::string type = p.get_string("type", {"ideal", "sliding_mode"}, "ideal");
  c.kind = type == "ideal" ? ObserverKind::Ideal : ObserverKind::SlidingMode;
  auto& s = c.sliding_mode;
  s.mu = p.get_double("sliding_mode.mu", Range::open_closed(0.0, 1e6), s.mu);
  s.xi = p.get_double("sliding_mode.xi", Range::open_closed(0.0, 1e6), s.xi);
  s.filter_gain = p.get_double("sliding_mode.filter_gain", Range::open_closed(0.0, 1e6), s.filter_gain);
  s.substeps = p.get_int("sliding_mode.substeps", Range::closed(1, 100000), s.substeps);
  auto& m = c.measurement;
  m.noise_std = vec3(p.get_doubles("measurement.noise_std", 3, Range::closed(0.0, 10.0), list(m.noise_std)));
  m.seed = static_cast<unsigned long long>(p.get_int("measurement.seed", Range::closed(0, 2000000000), 1));
  const double rate = p.get_double("measurement.rate", Range::open_closed(0.0, 100000.0), run.control_rate);
  const double ratio = run.control_rate / rate;
  m.hold_periods = static_cast<int>(std::lround(ratio));
  if (m.hold_periods < 1 || std::fabs(ratio - m.hold_periods) > 1e-9 * ratio)
    throw ConfigError(p.origin("measurement.rate"), p.node_name() + ".measurement.rate",
                      "must divide control_rate (" + std::to_string(run.control_rate) + " Hz) a whole number of times, got " +
                          std::to_string(rate) + " Hz");
  m.delay_periods = p.get_int("measurement.delay", Range::closed(0, 1000), 0);
  return c;
}

void load_delay_compensation(const ParameterSet& p, control::ControllerParams& c) {
  c.predict_by_age = p.get_string("delay_compensation", {"none", "predict"}, "none") == "predict";
  c.max_prediction = p.get_double("delay_compensation_max_age", Range::open_closed(0.0, 10.0), c.max_prediction);
  c.prediction_lead = p.get_double("delay_compensation_lead", Range::closed(-1.0, 10.0), c.prediction_lead);
  c.prediction_gear_ratio =
      p.get_double("delay_compensation_gear_ratio", Range::open_closed(0.0, 1000.0), c.prediction_gear_ratio);
  c.prediction_motor_lag = p.get_double("delay_compensation_motor_lag", Range::closed(0.0, 10.0), c.prediction_motor_lag);
}

control::ControllerParams load_controller_model(const ParameterSet& p) {
  control::ControllerParams c;
  c.robot = load_robot(p);
  c.inertia_scale = p.get_double("inertia_scale", Range::open_closed(0.0, 100.0), c.inertia_scale);
  c.lambda = vec3(p.get_doubles("lambda", 3, Range::open_closed(0.0, 1e4), list(c.lambda)));
  c.torque_limit = p.get_double("torque_limit", Range::open_closed(0.0, 1e6), c.torque_limit);
  c.combined_error_limit = p.get_double("combined_error_limit", Range::open_closed(0.0, 1e12), c.combined_error_limit);
  load_delay_compensation(p, c);
  auto& t = c.torque_to_speed;
  const std::string mode = p.get_string("torque_to_speed.mode", {"gain", "filter"}, "gain");
  t.mode = mode == "gain" ? control::TorqueToSpeedParams::Mode::Gain : control::TorqueToSpeedParams::Mode::Filter;
  t.gain = p.get_double("torque_to_speed.gain", Range::open_closed(0.0, 1e7), t.gain);
  t.filter_input_gain = p.get_double("torque_to_speed.filter_input_gain", Range::open_closed(0.0, 1e7), t.filter_input_gain);
  t.filter_pole = p.get_double("torque_to_speed.filter_pole", Range::open_closed(0.0, 1e5), t.filter_pole);
  t.clamp_rpm = p.get_double("torque_to_speed.clamp_rpm", Range::open_closed(0.0, 1e6), t.clamp_rpm);
  return c;
}

control::ControllerParams load_controller(const ParameterSet& p) {
  const std::string type =
      p.get_string("type", {"intelligent", "conventional", "pid", "smc", "intelligent_robust", "computed_torque", "sliding_mode"},
                   "intelligent");
  control::ControllerParams c = load_controller_model(p);
  control::parse_kind(type, c.kind);
  c.gamma = vec3(p.get_doubles("rbf.gamma", 3, Range::open_closed(0.0, 1e4), list(c.gamma)));
  c.eta = vec3(p.get_doubles("rbf.eta", 3, Range::open_closed(0.0, 1e6), list(c.eta)));
  c.weight_bound = vec3(p.get_doubles("rbf.weight_bound", 3, Range::open_closed(0.0, 1e6), list(c.weight_bound)));
  c.projection = p.get_bool("rbf.projection", c.projection);
  const std::string layout = p.get_string("rbf.layout", {"paper", "even", "custom"},
                                          p.has("rbf.centres") || p.has("rbf.widths") ? "custom" : "paper");
  if (layout == "even") {
    // n neurons evenly over gamma [-1/2, 1/2], widths = rbf.width_factor x spacing.
    const int n = p.get_int("rbf.neurons", Range::closed(1, control::kMaxNeurons), 7);
    c.shape = control::even_shape(n, p.get_double("rbf.width_factor", Range::open_closed(0.0, 100.0), 1.0));
  } else if (layout == "custom" || p.has("rbf.neurons")) {
    const int n = p.get_int("rbf.neurons", Range::closed(1, control::kMaxNeurons), 7);
    const auto centres = p.get_doubles("rbf.centres", n, Range::closed(-100.0, 100.0));
    const auto widths = p.get_doubles("rbf.widths", n, Range::open_closed(0.0, 100.0));
    c.shape.neurons = n;
    for (int j = 0; j < n; ++j) {
      c.shape.centre_over_gamma[j] = centres[j];
      c.shape.width_over_gamma[j] = widths[j];
    }
  }
  auto& g = c.pid;
  const Range gain = Range::closed(0.0, 1e4);
  g.kp = vec3(p.get_doubles("pid.kp", 3, gain, list(g.kp)));
  g.ki = vec3(p.get_doubles("pid.ki", 3, gain, list(g.ki)));
  g.kd = vec3(p.get_doubles("pid.kd", 3, gain, list(g.kd)));
  g.integral_limit = vec3(p.get_doubles("pid.integral_limit", 3, Range::open_closed(0.0, 1e6), list(g.integral_limit)));
  g.feedforward = p.get_bool("pid.feedforward", g.feedforward);
  c.smc.gain = vec3(p.get_doubles("smc.gain", 3, gain, list(c.smc.gain)));
  c.smc.boundary = vec3(p.get_doubles("smc.boundary", 3, Range::open_closed(0.0, 1e4), list(c.smc.boundary)));
  return c;
}

control::RobustDesignInputs robust_design_inputs(const trajectory::TrajectoryParams& t, const RunParams& run,
                                                 const ObserverConfig& o) {
  control::RobustDesignInputs in;
  const long steps = std::min(run.steps(), 2000000L);  // a longer run: its first 2e6 periods
  const trajectory::TimeWarp warp(t.speed);  // the speed the run starts with
  for (long k = 0; k <= steps; ++k)
    in.peak_reference_speed =
        in.peak_reference_speed.cwiseMax(trajectory::evaluate(t, warp, run.time_of(k)).q_dot.cwiseAbs());
  if (o.kind == ObserverKind::SlidingMode) in.velocity_bandwidth = o.sliding_mode.filter_gain;
  in.control_period = run.period();
  in.measurement_latency = run.period() * (o.measurement.delay_periods + 0.5 * (o.measurement.hold_periods - 1));
  return in;
}

control::RobustDesignInputs robust_design_inputs(const params::ParameterSet& trajectory,
                                                 const params::ParameterSet& observer, const RunParams& run) {
  return robust_design_inputs(load_trajectory(trajectory), run, load_observer(observer, run));
}

control::RobustDesignInputs robust_design_inputs(const params::ParameterSet& controller) {
  return robust_design_inputs(ParameterSet::load(controller.files(), kTrajectoryNode, controller.ns()),
                              ParameterSet::load(controller.files(), kObserverNode, controller.ns()), load_run(controller));
}

Scenario load_scenario(const std::vector<std::string>& files, const std::vector<std::string>& overrides,
                       const std::string& ns) {
  // "run.key=value" sets the shared clock (control_rate, duration) in every node at once.
  auto node = [&](const char* name) {
    ParameterSet p = ParameterSet::load(files, name, ns);
    const std::string prefix = std::string(name) + ".";
    for (const auto& o : overrides) {
      if (o.rfind(prefix, 0) == 0) p.set_override(o.substr(prefix.size()));
      else if (o.rfind("run.", 0) == 0) p.set_override(o.substr(4));
    }
    return p;
  };
  for (const auto& o : overrides) {
    const auto dot = o.find('.');
    const std::string head = dot == std::string::npos ? o : o.substr(0, dot);
    if (head != kTrajectoryNode && head != kPlantNode && head != kObserverNode && head != kControllerNode &&
        head != "run")
      throw ConfigError("command line", o,
                        "an override is node.key=value with node one of trajectory|plant|observer|controller|run");
    if (head == "run") {
      const std::string key = o.substr(4, o.find('=') == std::string::npos ? std::string::npos : o.find('=') - 4);
      if (key != "control_rate" && key != "duration" && key != "control_rate:" && key != "duration:")
        throw ConfigError("command line", o, "run.KEY sets the shared clock: KEY is control_rate or duration");
    }
  }
  Scenario s;
  ParameterSet traj = node(kTrajectoryNode), plant = node(kPlantNode), obs = node(kObserverNode),
               ctrl = node(kControllerNode);
  s.run = load_run(plant);
  // The direct runner keeps every row in memory (reserved up front): duration x control_rate
  // must fit kMaxInMemoryLogBytes. The DDS graph streams its log and has no such bound.
  const double row_bytes = sizeof(LogRow);
  const double bytes = static_cast<double>(s.run.steps()) * row_bytes;
  if (bytes > static_cast<double>(kMaxInMemoryLogBytes)) {
    const std::string file = plant.origin("duration");
    throw ConfigError(file.empty() ? plant.describe_origin() : file, "duration",
                      "duration x control_rate = " + std::to_string(s.run.steps()) + " steps; the in-memory log would need " +
                          std::to_string(static_cast<long long>(bytes / (1 << 20))) + " MB (" +
                          std::to_string(static_cast<int>(row_bytes)) + " bytes a row), more than its limit of " +
                          std::to_string(kMaxInMemoryLogBytes >> 20) + " MB (at most " +
                          std::to_string(static_cast<long long>(kMaxInMemoryLogBytes / row_bytes)) +
                          " steps); shorten the run, lower the rate, or run the graph, whose log streams to disk");
  }
  s.trajectory = load_trajectory(traj);
  s.plant = load_plant(plant, s.run);
  s.observer = load_observer(obs, s.run);
  s.controller = load_controller(ctrl);
  if (s.controller.kind == control::ControllerKind::IntelligentRobust)
    control::design_robust(s.controller, robust_design_inputs(s.trajectory, s.run, s.observer));
  // Every node reads the shared run clock; make sure all agree (they do when it is in /**).
  // The error names where the differing value was set: this node's, or else the plant's (the
  // node left at its default differs from a value set for the plant alone).
  for (const ParameterSet* p : {&traj, &obs, &ctrl}) {
    const RunParams r = load_run(*p);
    if (r.control_rate != s.run.control_rate || r.duration != s.run.duration) {
      const std::string key = r.control_rate != s.run.control_rate ? "control_rate" : "duration";
      const ParameterSet* set = !p->origin(key).empty() ? p : &plant;
      set->fail(key, "every node must run with the same control_rate and duration (put them under /**)");
    }
  }
  // Keys only the DDS graph reads (time_mode, ...) are valid in a file the direct runner reads.
  for (const ParameterSet* p : {&traj, &plant, &obs, &ctrl}) load_timing(*p);
  for (const ParameterSet* p : {&traj, &plant, &obs, &ctrl}) p->check_all_used();
  ParameterSet::check_wildcards_used({&traj, &plant, &obs, &ctrl});
  params::check_node_sections(files, {kTrajectoryNode, kPlantNode, kObserverNode, kControllerNode});
  return s;
}

}  // namespace omni::scenario
