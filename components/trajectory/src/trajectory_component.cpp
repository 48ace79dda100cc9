// Trajectory source: answers each /clock tick of the time owner with the reference of that
// control step (q_d, q_d_dot, q_d_ddot). The step protocol (repeats, end of run) is the
// runtime's (runtime/step_input.hpp). `speed` changes at run time (set_parameters, --set-at):
// from the next step on, the path runs at that speed, continuing from where it is
// (trajectory::TimeWarp).
#include <cmath>
#include <cstdio>
#include <optional>

#include "omni/core/component.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/runtime/lockstep.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/scenario/scenario.hpp"

namespace omni::components {
namespace {

// Everything the trajectory reads, for on_configure and the validator alike.
struct Config {
  sim::RunParams run;
  trajectory::TrajectoryParams trajectory;
  std::string clock_topic;
  scenario::TimingParams timing;
  scenario::InputLimits limits;
};

Config load_config(const params::ParameterSet& p) {
  Config c{scenario::load_run(p), scenario::load_trajectory(p),
           p.get_string("clock_topic", {}, runtime::kDefaultClockTopic), scenario::load_timing(p),
           scenario::load_limits(p)};
  p.check_all_used();
  return c;
}

class TrajectorySource final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    cfg_ = load_config(node.params());
    clock_in_.emplace(node.resolve(cfg_.clock_topic), cfg_.run.steps(), runtime::pace_of(cfg_.run, cfg_.timing, cfg_.limits));
    reference_pub_ = node.create_publisher<omni_msgs::msg::Reference>("reference");
    clock_sub_ = node.create_subscription<rosgraph_msgs::msg::Clock>(
        cfg_.clock_topic,
        [this](const rosgraph_msgs::msg::Clock& c, const core::MessageInfo& info) { on_clock(c, runtime::origin_of(info)); });
    clock_in_->guard().count_malformed_of(clock_sub_->malformed_counter());
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { runtime::add_guard(s, clock_in_->guard()); });
    warp_ = trajectory::TimeWarp(cfg_.trajectory.speed);
    // Applied by apply_parameter_changes at the start of a step (on_clock), at that step's time.
    node.declare_runtime_parameters({"speed"}, [this](const params::ParameterSet& p, const std::vector<std::string>&) {
      warp_.set_speed(change_time_, scenario::load_trajectory(p).speed);
    });
  }

  void on_activate() override { diagnostics_.start(); }
  void on_shutdown() override {
    diagnostics_.shutdown();
    if (clock_in_ && clock_in_->guard().dropped() > 0)
      std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), clock_in_->guard().summary().c_str());
  }

 private:
  void on_clock(const rosgraph_msgs::msg::Clock& clock, const runtime::SampleOrigin& from) {
    // Not consumed while inactive: the guard would keep the tick as its writer's newest, and
    // its retransmission, a repeat, would never be computed.
    if (!node_->active()) return;
    // Step index from sim time: the simulator publishes t_k = k / rate (to the ns).
    const double t_clock = wire::to_seconds(clock.clock());
    const double steps = t_clock * cfg_.run.control_rate;
    const long k = std::isfinite(steps) && std::fabs(steps) < 1e15 ? std::lround(steps) : -1;
    if (k < 0) {  // before the run, or no time at all: never a step
      clock_in_->guard().count_drop(runtime::InputGuard::kOutOfBounds);
      return;
    }
    switch (clock_in_->judge_step(from, k, t_clock, out_.next())) {
      case runtime::Action::EndOfRun: node_->finished(); return;
      case runtime::Action::Republish: reference_pub_->publish(*out_.message()); return;  // a retransmission
      case runtime::Action::Compute: break;
      default: return;
    }
    const double t = cfg_.run.time_of(k);
    if (node_->parameter_change_due(k)) {  // a period boundary: before step k's reference
      change_time_ = t;
      node_->apply_parameter_changes(k, t);
    }
    const trajectory::ReferencePoint ref = trajectory::evaluate(cfg_.trajectory, warp_, t);
    omni_msgs::msg::Reference msg;
    msg.stamp(clock.clock());
    msg.seq(static_cast<uint64_t>(k));
    msg.t(t);
    msg.q(wire::to_array(ref.q));
    msg.q_dot(wire::to_array(ref.q_dot));
    msg.q_ddot(wire::to_array(ref.q_ddot));
    reference_pub_->publish(msg);
    out_.computed(k, msg);
  }

  core::Node* node_ = nullptr;
  Config cfg_;
  trajectory::TimeWarp warp_;
  double change_time_ = 0.0;  // the time of the step whose changes are being applied
  std::optional<runtime::StepInput> clock_in_;
  runtime::StepOutput<omni_msgs::msg::Reference> out_;
  runtime::DiagnosticsPublisher diagnostics_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::Reference>> reference_pub_;
  std::shared_ptr<core::Subscription<rosgraph_msgs::msg::Clock>> clock_sub_;
};

void validate(const params::ParameterSet& p) { load_config(p); }

core::ComponentTopics topics(const params::ParameterSet& p) {
  return {{load_config(p).clock_topic}, {"reference"}};
}

}  // namespace

OMNI_REGISTER_COMPONENT(TrajectorySource, "trajectory", "trajectory",
                        "reference generator: /clock -> reference (q_d, q_d_dot, q_d_ddot)", validate);
OMNI_REGISTER_COMPONENT_TOPICS("trajectory", topics);

}  // namespace omni::components
