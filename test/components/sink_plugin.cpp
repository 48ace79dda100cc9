// A second component library for the component-library test: a sink in the controller's
// namespace that counts wheel_command and controller_status samples and finishes after the
// run's last step; it prints its counts (and the process's serialisations) at shutdown.
#include <cstdio>

#include <omni/core/component.hpp>
#include <omni/scenario/scenario.hpp>

namespace {

class Sink final : public omni::core::Component {
 public:
  void on_configure(omni::core::Node& node) override {
    node_ = &node;
    steps_ = omni::scenario::load_run(node.params()).steps();
    commands_ = node.create_subscription<omni_msgs::msg::WheelCommand>(
        "wheel_command", [this](const omni_msgs::msg::WheelCommand&) { ++n_commands_; });
    status_ = node.create_subscription<omni_msgs::msg::ControllerStatus>(
        "controller_status", [this](const omni_msgs::msg::ControllerStatus& s) {
          ++n_status_;
          if (static_cast<long>(s.seq()) >= steps_ - 1 && !node_->is_finished()) node_->finished();
        });
  }
  void on_shutdown() override {
    std::printf("test_sink: %ld wheel_command, %ld controller_status, %llu serialisations\n", n_commands_, n_status_,
                static_cast<unsigned long long>(omni::core::debug::serialize_calls()));
    std::fflush(stdout);
  }

 private:
  omni::core::Node* node_ = nullptr;
  long steps_ = 0, n_commands_ = 0, n_status_ = 0;
  std::shared_ptr<omni::core::Subscription<omni_msgs::msg::WheelCommand>> commands_;
  std::shared_ptr<omni::core::Subscription<omni_msgs::msg::ControllerStatus>> status_;
};

void validate(const omni::params::ParameterSet& p) { omni::scenario::load_run(p); }

}  // namespace

OMNI_REGISTER_COMPONENT(Sink, "test_sink", "test_sink", "counts wheel_command and controller_status (a test)", validate);
