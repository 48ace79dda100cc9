// Observer component: measured pose (sliding mode) or ground truth (ideal) -> state estimate.
#include <optional>

#include <cstdio>

#include "omni/runtime/diagnostics.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/steppers.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/input_guard.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/core/component.hpp"

namespace omni::components {
namespace {

class Observer final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    run_ = scenario::load_run(node.params());
    config_ = scenario::load_observer(node.params());
    limits_ = scenario::load_limits(node.params());
    const scenario::TimingParams timing = scenario::load_timing(node.params());
    node.params().check_all_used();
    stepper_.emplace(config_, run_);
    // Realtime: the DDS DEADLINE the controller's reader requests must be offered here too.
    estimate_pub_ = node.create_publisher<omni_msgs::msg::StateEstimate>(
        "state_estimate", timing.mode == scenario::TimeMode::Realtime
                              ? core::realtime_qos(runtime::input_deadline(timing, run_.period()))
                              : core::control_path_qos());
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) {
      if (guard_) runtime::add_guard(s, *guard_);
    });
    guard_.emplace(node.resolve(stepper_->needs_truth() ? "ground_truth" : "measured_pose"));
    if (stepper_->needs_truth()) {
      // Ideal observer (the paper's simulation): the truth, from the simulator.
      truth_sub_ = node.create_subscription<omni_msgs::msg::GroundTruth>(
          "ground_truth", [this](const omni_msgs::msg::GroundTruth& m) {
            on_input(m.seq(), m.stamp(), wire::to_vec(m.q()), wire::to_vec(m.q_dot()));
          });
    } else {
      pose_sub_ = node.create_subscription<omni_msgs::msg::MeasuredPose>(
          "measured_pose", [this](const omni_msgs::msg::MeasuredPose& m) {
            on_input(m.seq(), m.stamp(), wire::to_vec(m.q()), model::Vec3::Zero());
          });
    }
  }

 private:
  void on_input(uint64_t seq, const builtin_interfaces::msg::Time& stamp, const model::Vec3& q,
                const model::Vec3& q_dot) {
    const long k = static_cast<long>(seq);
    if (!node_->active()) return;
    const auto q_arr = wire::to_array(q), q_dot_arr = wire::to_array(q_dot);
    const runtime::Verdict verdict =
        guard_->check(seq, wire::to_seconds(stamp),
                      {{&q_arr, limits_.max_position, limits_.max_angle}, {&q_dot_arr, limits_.max_velocity, limits_.max_velocity}},
                      limits_.max_age);
    if (verdict == runtime::Verdict::Drop) return;  // counted, never used
    if (verdict == runtime::Verdict::Repeat) {      // a retransmission of a step already estimated
      if (k == last_k_) estimate_pub_->publish(last_);
      return;
    }
    if (k >= run_.steps()) {
      // The end of the run: pass the final step on so that the controller learns it too
      // (in realtime it may have missed the last step it would otherwise finish on).
      omni_msgs::msg::StateEstimate end;
      end.stamp(stamp);
      end.seq(seq);
      end.q(wire::to_array(q));
      end.q_dot(wire::to_array(q_dot));
      estimate_pub_->publish(end);
      node_->finished();
      return;
    }
    const observer::Estimate est = stepper_->step(q, q_dot);
    omni_msgs::msg::StateEstimate msg;
    msg.stamp(stamp);
    msg.seq(seq);
    msg.q(wire::to_array(est.q));
    msg.q_dot(wire::to_array(est.q_dot));
    estimate_pub_->publish(msg);
    last_ = msg;
    last_k_ = k;
  }

  core::Node* node_ = nullptr;
  sim::RunParams run_;
  sim::ObserverConfig config_;
  std::optional<sim::ObserverStepper> stepper_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::StateEstimate>> estimate_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::GroundTruth>> truth_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::MeasuredPose>> pose_sub_;
  omni_msgs::msg::StateEstimate last_;
  long last_k_ = -1;
  scenario::InputLimits limits_;
  std::optional<runtime::InputGuard> guard_;
  runtime::DiagnosticsPublisher diagnostics_;

 public:
  void on_activate() override { diagnostics_.start(); }
  void on_shutdown() override {
    diagnostics_.shutdown();
    if (guard_ && guard_->dropped() > 0) std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), guard_->summary().c_str());
  }
};

void validate(const params::ParameterSet& p) {
  scenario::load_run(p);
  scenario::load_observer(p);
  scenario::load_limits(p);
  scenario::load_timing(p);
  p.check_all_used();
}

}  // namespace

OMNI_REGISTER_COMPONENT(Observer, "observer", "observer",
                        "state observer (ideal | sliding_mode): measured_pose or ground_truth -> state_estimate",
                        validate);

}  // namespace omni::components
