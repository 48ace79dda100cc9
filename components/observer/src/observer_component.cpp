// Observer component: measured pose (sliding mode) or ground truth (ideal) -> state estimate.
// The step protocol (guard, repeats, end of run) is the runtime's (runtime/step_input.hpp).
#include <cstdio>
#include <optional>

#include "omni/core/component.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/steppers.hpp"

namespace omni::components {
namespace {

using runtime::Action;

// Everything the observer reads, for on_configure and the validator alike.
struct Config {
  sim::RunParams run;
  sim::ObserverConfig observer;
  scenario::InputLimits limits;
  scenario::TimingParams timing;
};

Config load_config(const params::ParameterSet& p) {
  Config c{scenario::load_run(p), scenario::load_observer(p), scenario::load_limits(p), scenario::load_timing(p)};
  p.check_all_used();
  return c;
}

class Observer final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    cfg_ = load_config(node.params());
    stepper_.emplace(cfg_.observer, cfg_.run);
    // Realtime: the DDS DEADLINE the controller's reader requests must be offered here too.
    estimate_pub_ = node.create_publisher<omni_msgs::msg::StateEstimate>(
        "state_estimate", cfg_.timing.mode == scenario::TimeMode::Realtime
                              ? core::realtime_qos(runtime::input_deadline(cfg_.timing, cfg_.run.period()))
                              : core::control_path_qos());
    input_.emplace(node.resolve(stepper_->needs_truth() ? "ground_truth" : "measured_pose"), cfg_.run.steps(),
                   runtime::pace_of(cfg_.run, cfg_.timing, cfg_.limits));
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { runtime::add_guard(s, input_->guard()); });
    if (stepper_->needs_truth()) {
      // Ideal observer (the paper's simulation): the truth, from the simulator.
      truth_sub_ = node.create_subscription<omni_msgs::msg::GroundTruth>(
          "ground_truth", [this](const omni_msgs::msg::GroundTruth& m, const core::MessageInfo& info) {
            on_input(runtime::origin_of(info), m.seq(), m.stamp(), wire::to_vec(m.q()), wire::to_vec(m.q_dot()));
          });
      input_->guard().count_malformed_of(truth_sub_->malformed_counter());
    } else {
      pose_sub_ = node.create_subscription<omni_msgs::msg::MeasuredPose>(
          "measured_pose", [this](const omni_msgs::msg::MeasuredPose& m, const core::MessageInfo& info) {
            on_input(runtime::origin_of(info), m.seq(), m.stamp(), wire::to_vec(m.q()), model::Vec3::Zero());
          });
      input_->guard().count_malformed_of(pose_sub_->malformed_counter());
    }
  }

  void on_activate() override { diagnostics_.start(); }
  void on_shutdown() override {
    diagnostics_.shutdown();
    if (input_ && input_->guard().dropped() > 0)
      std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), input_->guard().summary().c_str());
  }

 private:
  void on_input(const runtime::SampleOrigin& from, uint64_t seq, const builtin_interfaces::msg::Time& stamp,
                const model::Vec3& q, const model::Vec3& q_dot) {
    if (!node_->active()) return;
    const auto q_arr = wire::to_array(q), q_dot_arr = wire::to_array(q_dot);
    const Action a = input_->judge(from, seq, wire::to_seconds(stamp),
                                   {{&q_arr, cfg_.limits.max_position, cfg_.limits.max_angle},
                                    {&q_dot_arr, cfg_.limits.max_velocity, cfg_.limits.max_velocity}},
                                   cfg_.limits.max_age, out_.next());
    switch (a) {
      case Action::Drop:  // counted, never used
      case Action::Ignore: return;
      case Action::Republish: estimate_pub_->publish(*out_.message()); return;  // a retransmission
      case Action::EndOfRun:
        // Pass the time owner's end-of-run marker on, so that the controller learns it too (in
        // realtime it may have missed the last step it would otherwise finish on).
        estimate_pub_->publish_end_of_run(message(seq, stamp, q, q_dot));
        node_->finished();
        return;
      case Action::Compute: break;
    }
    const observer::Estimate est = stepper_->step(q, q_dot);
    const omni_msgs::msg::StateEstimate msg = message(seq, stamp, est.q, est.q_dot);
    estimate_pub_->publish(msg);
    out_.computed(static_cast<long>(seq), msg);
  }

  static omni_msgs::msg::StateEstimate message(uint64_t seq, const builtin_interfaces::msg::Time& stamp,
                                               const model::Vec3& q, const model::Vec3& q_dot) {
    omni_msgs::msg::StateEstimate m;
    m.stamp(stamp);
    m.seq(seq);
    m.q(wire::to_array(q));
    m.q_dot(wire::to_array(q_dot));
    return m;
  }

  core::Node* node_ = nullptr;
  Config cfg_;
  std::optional<sim::ObserverStepper> stepper_;
  std::optional<runtime::StepInput> input_;
  runtime::StepOutput<omni_msgs::msg::StateEstimate> out_;
  runtime::DiagnosticsPublisher diagnostics_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::StateEstimate>> estimate_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::GroundTruth>> truth_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::MeasuredPose>> pose_sub_;
};

void validate(const params::ParameterSet& p) { load_config(p); }

core::ComponentTopics topics(const params::ParameterSet& p) {
  const Config c = load_config(p);
  const bool truth = sim::ObserverStepper(c.observer, c.run).needs_truth();
  return {{truth ? "ground_truth" : "measured_pose"}, {"state_estimate"}};
}

}  // namespace

OMNI_REGISTER_COMPONENT(Observer, "observer", "observer",
                        "state observer (ideal | sliding_mode): measured_pose or ground_truth -> state_estimate",
                        validate);
OMNI_REGISTER_COMPONENT_TOPICS("observer", topics);

}  // namespace omni::components
