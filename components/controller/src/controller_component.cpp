// Controller component: reference + state estimate of a step -> wheel command and status
// (Eqs. 18-24 via the algorithm layer); owns the run log (34 columns, as omni simulate).
#include <memory>
#include <optional>

#include "omni/bringup/log_format.hpp"
#include "omni/bringup/scenario.hpp"
#include "omni/bringup/wire.hpp"
#include "omni/core/component.hpp"

namespace omni::components {
namespace {

std::string log_name_for(const std::string& ns) {
  std::string name;
  for (char c : ns) name += c == '/' ? '_' : c;
  while (!name.empty() && name.front() == '_') name.erase(name.begin());
  return (name.empty() ? std::string("graph") : name) + ".log";
}

class ControllerComponent final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    run_ = bringup::load_run(node.params());
    controller_.emplace(bringup::load_controller(node.params()));
    node.params().check_all_used();
    command_pub_ = node.create_publisher<omni_msgs::msg::WheelCommand>("wheel_command");
    status_pub_ = node.create_publisher<omni_msgs::msg::ControllerStatus>("controller_status");
    reference_sub_ = node.create_subscription<omni_msgs::msg::Reference>(
        "reference", [this](const omni_msgs::msg::Reference& r) { on_reference(r); });
    estimate_sub_ = node.create_subscription<omni_msgs::msg::StateEstimate>(
        "state_estimate", [this](const omni_msgs::msg::StateEstimate& e) { on_estimate(e); });
    if (!node.options().log_dir.empty()) {
      log_ = std::make_unique<bringup::LogWriter>(node.options().log_dir + "/" + log_name_for(node.ns()));
    }
  }

  void on_shutdown() override {
    // An interrupted run leaves no half-written log behind (LogWriter removes its .tmp).
    log_.reset();
  }

 private:
  void on_reference(const omni_msgs::msg::Reference& r) {
    if (static_cast<long>(r.seq()) < next_k_) return;
    reference_ = r;
    try_step();
  }

  void on_estimate(const omni_msgs::msg::StateEstimate& e) {
    const long k = static_cast<long>(e.seq());
    if (k == next_k_ - 1 && last_command_) {  // a retransmission: the same command again
      command_pub_->publish(*last_command_);
      return;
    }
    if (k < next_k_) return;
    estimate_ = e;
    try_step();
  }

  void try_step() {
    if (!reference_ || !estimate_ || !node_->active()) return;
    if (reference_->seq() != estimate_->seq() || static_cast<long>(reference_->seq()) != next_k_) return;
    const long k = next_k_;
    const double t = run_.time_of(k);
    trajectory::ReferencePoint ref{wire::to_vec(reference_->q()), wire::to_vec(reference_->q_dot()),
                                   wire::to_vec(reference_->q_ddot())};
    const observer::Estimate est{wire::to_vec(estimate_->q()), wire::to_vec(estimate_->q_dot())};
    const control::ControllerOutput out = control::step(*controller_, state_, ref, est, run_.period());

    omni_msgs::msg::WheelCommand cmd;
    cmd.stamp(estimate_->stamp());
    cmd.seq(static_cast<uint64_t>(k));
    cmd.torque(wire::to_array(out.torque));
    cmd.wheel_speed_rpm(wire::to_array(out.wheel_speed_rpm));
    cmd.mode(0);
    omni_msgs::msg::ControllerStatus status;
    status.stamp(estimate_->stamp());
    status.seq(static_cast<uint64_t>(k));
    status.t(t);
    status.q_err(wire::to_array(out.error));
    status.q_err_dot(wire::to_array(out.error_dot));
    status.s(wire::to_array(out.combined_error));
    status.d_hat(wire::to_array(out.d_hat));
    status.weight_norm(wire::to_array(out.weight_norm));
    status.mode(controller_->params.kind == control::ControllerKind::Intelligent ? 1 : 0);
    status.fault(0);
    if (log_) log_->add(bringup::make_row(t, est, ref, out));
    status_pub_->publish(status);
    command_pub_->publish(cmd);
    last_command_ = cmd;
    ++next_k_;
    if (next_k_ >= run_.steps()) {
      if (log_) log_->commit();
      node_->finished();
    }
  }

  core::Node* node_ = nullptr;
  bringup::RunParams run_;
  std::optional<control::Controller> controller_;
  control::ControllerState state_;
  long next_k_ = 0;
  std::optional<omni_msgs::msg::Reference> reference_;
  std::optional<omni_msgs::msg::StateEstimate> estimate_;
  std::optional<omni_msgs::msg::WheelCommand> last_command_;
  std::unique_ptr<bringup::LogWriter> log_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::WheelCommand>> command_pub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::ControllerStatus>> status_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::Reference>> reference_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::StateEstimate>> estimate_sub_;
};

void validate(const params::ParameterSet& p) {
  bringup::load_run(p);
  bringup::load_controller(p);
  p.check_all_used();
}

}  // namespace

OMNI_REGISTER_COMPONENT(ControllerComponent, "controller", "controller",
                        "controller (intelligent | conventional): reference + state_estimate -> wheel_command, "
                        "controller_status; writes the run log",
                        validate);

}  // namespace omni::components
