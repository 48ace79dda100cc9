// Trajectory source: answers each /clock tick of the lockstep simulator with the reference
// of that control step (q_d, q_d_dot, q_d_ddot), see lockstep.hpp.
#include <cmath>

#include "omni/runtime/lockstep.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/core/component.hpp"

namespace omni::components {
namespace {

class TrajectorySource final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    run_ = scenario::load_run(node.params());
    params_ = scenario::load_trajectory(node.params());
    clock_topic_ = node.params().get_string("clock_topic", {}, runtime::kDefaultClockTopic);
    node.params().check_all_used();
    reference_pub_ = node.create_publisher<omni_msgs::msg::Reference>("reference");
    clock_sub_ = node.create_subscription<rosgraph_msgs::msg::Clock>(
        clock_topic_, [this](const rosgraph_msgs::msg::Clock& c) { on_clock(c); });
  }

 private:
  void on_clock(const rosgraph_msgs::msg::Clock& clock) {
    // Step index from sim time: the simulator publishes t_k = k / rate (to the ns).
    const long k = std::lround(wire::to_seconds(clock.clock()) * run_.control_rate);
    if (k >= run_.steps()) {
      node_->finished();
      return;
    }
    if (k == last_k_) {  // a retransmission: answer with the same sample
      reference_pub_->publish(last_);
      return;
    }
    if (k < last_k_) return;
    const double t = run_.time_of(k);
    const trajectory::ReferencePoint ref = trajectory::evaluate(params_, t);
    omni_msgs::msg::Reference msg;
    msg.stamp(clock.clock());
    msg.seq(static_cast<uint64_t>(k));
    msg.t(t);
    msg.q(wire::to_array(ref.q));
    msg.q_dot(wire::to_array(ref.q_dot));
    msg.q_ddot(wire::to_array(ref.q_ddot));
    if (reference_pub_->publish(msg)) {
      last_ = msg;
      last_k_ = k;
    }
  }

  core::Node* node_ = nullptr;
  std::string clock_topic_;
  sim::RunParams run_;
  trajectory::TrajectoryParams params_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::Reference>> reference_pub_;
  std::shared_ptr<core::Subscription<rosgraph_msgs::msg::Clock>> clock_sub_;
  omni_msgs::msg::Reference last_;
  long last_k_ = -1;
};

void validate(const params::ParameterSet& p) {
  p.get_string("clock_topic", {}, runtime::kDefaultClockTopic);
  scenario::load_run(p);
  scenario::load_trajectory(p);
  p.check_all_used();
}

}  // namespace

OMNI_REGISTER_COMPONENT(TrajectorySource, "trajectory", "trajectory",
                        "reference generator: /clock -> reference (q_d, q_d_dot, q_d_ddot)", validate);

}  // namespace omni::components
