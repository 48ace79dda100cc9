// A second commander for a realtime robot: a teleoperator or a safety stop. While
// geometry_msgs/Twist samples come on /<ns>/cmd_vel (REP 103 robot frame, e.g. ROS 2's
// teleop_twist_keyboard, a joystick node, or a safety monitor publishing a zero Twist), it
// answers each state estimate of step k with the wheel command of step k that makes the
// robot follow the newest Twist (sim/teleop.hpp: the torque servo of Eq. 17, and the wheel
// speeds of Eq. 10 inverted); a zero Twist brakes the robot to a stop. It goes quiet
// teleop.timeout after the last Twist.
//
// It drives the robot only when the launch file names it in `commanders:` with a priority
// above the controller's (docs/security.md "Several commanders"): the plant or the hardware
// bridge then drops the controller's commands while this one holds the robot, and takes
// them again `hold` after its last one.
//
//   inputs    cmd_vel (Twist: non-finite ones dropped and counted, the speed limited),
//             state_estimate of step k (the input guard, the end of the run)
//   algorithm sim::teleop_torque and sim::teleop_motor_rpm on the nominal robot model
//   outputs   wheel_command of step k while the newest Twist is fresh, with the liveliness
//             lease the plant side watches and this process's commander token; /diagnostics
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "omni/core/component.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/runtime/lockstep.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/runtime/twist_input.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/teleop.hpp"

namespace omni::components {
namespace {

using params::Range;

// Everything the commander reads, for on_configure and the validator alike.
struct Config {
  sim::RunParams run;
  scenario::TimingParams timing;
  scenario::InputLimits limits;
  model::RobotParams robot;
  runtime::TeleopKeys teleop;  // quiet teleop.timeout after the last Twist
  double gear_ratio = 16.0;
  double max_motor_rpm = 3600.0;
};

Config load_config(const params::ParameterSet& p) {
  Config c;
  c.run = scenario::load_run(p);
  c.timing = scenario::load_timing(p);
  c.limits = scenario::load_limits(p);
  c.robot = scenario::load_robot(p);
  c.teleop = runtime::load_teleop_keys(p);
  c.gear_ratio = p.get_double("teleop.gear_ratio", Range::open_closed(0.0, 1000.0), c.gear_ratio);
  c.max_motor_rpm = p.get_double("teleop.max_motor_rpm", Range::open_closed(0.0, 100000.0), c.max_motor_rpm);
  if (c.timing.mode != scenario::TimeMode::Realtime)
    throw params::ConfigError(p.origin("time_mode"), p.node_name() + ".time_mode",
                              "a teleop or safety commander needs time_mode: realtime (a lockstep plant advances "
                              "on the one command of each step)");
  p.check_all_used();
  return c;
}

class TeleopCommander final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    cfg_ = load_config(node.params());
    sim::TorquePlantParams tp;
    tp.robot = cfg_.robot;
    tp.friction = sim::FrictionParams{model::Vec3::Zero(), model::Vec3::Zero(), 1e-3};  // unknown: the servo absorbs it
    torque_plant_.emplace(tp);
    sim::WheelSpeedPlantParams wp;
    wp.robot = cfg_.robot;
    wp.gear_ratio = cfg_.gear_ratio;
    wp.max_motor_rpm = cfg_.max_motor_rpm;
    wheel_plant_.emplace(wp);
    estimate_in_.emplace(node.resolve("state_estimate"), cfg_.run.steps(), runtime::pace_of(cfg_.run, cfg_.timing, cfg_.limits));
    const auto deadline = runtime::input_deadline(cfg_.timing, cfg_.run.period());
    command_pub_ = node.create_publisher<omni_msgs::msg::WheelCommand>(
        "wheel_command", core::realtime_qos(deadline, core::kCommandLivelinessLease));
    // The commander token omni launch hands this process: the plant side knows it by it.
    if (const core::Gid token = runtime::command_token_from_env(); token != core::Gid{})
      command_pub_->raw().set_sender_token(token);
    estimate_sub_ = node.create_subscription<omni_msgs::msg::StateEstimate>(
        "state_estimate",
        [this](const omni_msgs::msg::StateEstimate& e, const core::MessageInfo& info) { on_estimate(e, runtime::origin_of(info)); },
        core::realtime_qos(deadline));
    estimate_in_->guard().count_malformed_of(estimate_sub_->malformed_counter());
    twist_in_ = runtime::TwistInput(cfg_.teleop.limits);
    cmd_vel_sub_ = node.create_subscription<geometry_msgs::msg::Twist>(
        "cmd_vel", [this](const geometry_msgs::msg::Twist& t) { twist_in_.on_twist(t); });
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { fill_diagnostics(s); });
    std::fprintf(stderr, "%s: commander: follows %s while Twists come (limits %.2f m/s, %.2f rad/s; quiet %.2f s after the last)\n",
                 node.fully_qualified_name().c_str(), node.resolve("cmd_vel").c_str(), cfg_.teleop.limits.max_linear_speed,
                 cfg_.teleop.limits.max_angular_speed, cfg_.teleop.timeout);
  }

  void on_activate() override { diagnostics_.start(); }
  void on_shutdown() override {
    diagnostics_.shutdown();
    std::fprintf(stderr, "%s input cmd_vel: %llu accepted, non_finite %llu, limited %llu; commands %llu in %llu spells\n",
                 node_->fully_qualified_name().c_str(), (unsigned long long)twist_in_.accepted(), (unsigned long long)twist_in_.non_finite(),
                 (unsigned long long)twist_in_.limited(), (unsigned long long)commands_, (unsigned long long)spells_);
    if (estimate_in_ && estimate_in_->guard().dropped() > 0)
      std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), estimate_in_->guard().summary().c_str());
  }

 private:
  // --- inputs (cmd_vel: twist_in_) ---
  void on_estimate(const omni_msgs::msg::StateEstimate& e, const runtime::SampleOrigin& from) {
    if (!node_->active()) return;
    const runtime::Action a = estimate_in_->judge(from, e.seq(), wire::to_seconds(e.stamp()),
                                                  {{&e.q(), cfg_.limits.max_position, cfg_.limits.max_angle},
                                                   {&e.q_dot(), cfg_.limits.max_velocity, cfg_.limits.max_velocity}},
                                                  cfg_.limits.max_age, next_);
    if (a == runtime::Action::EndOfRun) {
      node_->finished();
      return;
    }
    if (a != runtime::Action::Compute) return;
    const long k = static_cast<long>(e.seq());
    next_ = k + 1;
    // --- the algorithm: the newest Twist, if fresh, as the command of step k ---
    if (!twist_in_.fresh(std::chrono::steady_clock::now(), cfg_.timing.wall(cfg_.teleop.timeout))) {
      if (commanding_)
        std::fprintf(stderr, "%s: step %ld: no Twist for %.2f s: quiet\n", node_->fully_qualified_name().c_str(), k,
                     cfg_.teleop.timeout);
      commanding_ = false;
      return;
    }
    if (!commanding_) {
      ++spells_;
      std::fprintf(stderr, "%s: step %ld: commanding (%.3f, %.3f) m/s, %.3f rad/s\n", node_->fully_qualified_name().c_str(), k,
                   twist_in_.twist()(0), twist_in_.twist()(1), twist_in_.twist()(2));
    }
    commanding_ = true;
    sim::PlantState state;
    state.q = wire::to_vec(e.q());
    state.q_dot = wire::to_vec(e.q_dot());
    const model::Vec3 torque = sim::teleop_torque(*torque_plant_, state, twist_in_.twist(), cfg_.teleop.gain);
    const model::Vec3 rpm = sim::teleop_motor_rpm(*wheel_plant_, twist_in_.twist());
    // --- outputs ---
    omni_msgs::msg::WheelCommand cmd;
    cmd.stamp(e.stamp());
    cmd.seq(static_cast<uint64_t>(k));
    cmd.torque(wire::to_array(torque));
    cmd.wheel_speed_rpm(wire::to_array(rpm));
    cmd.mode(0);
    command_pub_->publish(cmd);
    ++commands_;
  }

  void fill_diagnostics(runtime::DiagnosticStatus& s) {
    runtime::add_guard(s, estimate_in_->guard());
    runtime::add_malformed(s, node_->resolve("cmd_vel"), *cmd_vel_sub_);
    runtime::add_value(s, "cmd_vel accepted", twist_in_.accepted());
    runtime::add_value(s, "cmd_vel non_finite", twist_in_.non_finite());
    runtime::add_value(s, "cmd_vel limited", twist_in_.limited());
    runtime::add_value(s, "commanding", commanding_ ? "true" : "false");
    runtime::add_value(s, "commands", commands_);
    if (twist_in_.non_finite() > 0) runtime::raise_level(s, runtime::diagnostic_level::WARN, "non-finite Twists dropped");
  }

  core::Node* node_ = nullptr;
  Config cfg_;
  std::optional<sim::TorquePlant> torque_plant_;
  std::optional<sim::WheelSpeedPlant> wheel_plant_;
  std::optional<runtime::StepInput> estimate_in_;
  long next_ = 0;
  runtime::TwistInput twist_in_;
  bool commanding_ = false;
  uint64_t commands_ = 0, spells_ = 0;
  runtime::DiagnosticsPublisher diagnostics_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::WheelCommand>> command_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::StateEstimate>> estimate_sub_;
  std::shared_ptr<core::Subscription<geometry_msgs::msg::Twist>> cmd_vel_sub_;
};

void validate(const params::ParameterSet& p) { load_config(p); }

// cmd_vel comes from outside the launch (a teleoperator, a safety monitor): not an input
// the launch check asks a publisher for.
core::ComponentTopics topics(const params::ParameterSet&) { return {{"state_estimate"}, {"wheel_command"}}; }

}  // namespace

OMNI_REGISTER_COMPONENT(TeleopCommander, "teleop", "teleop",
                        "teleop or safety commander: cmd_vel (Twist) -> wheel_command while Twists come, "
                        "by its priority in the launch file's commanders:", validate);
OMNI_REGISTER_COMPONENT_TOPICS("teleop", topics);

}  // namespace omni::components
