// Controller component: the paper's controllers as a law of the runtime's controller host
// (omni/runtime/controller_host.hpp), which owns the inputs, the outputs, the realtime
// health, the run log and the checkpoints. controller.type selects the law: intelligent
// (Eqs. 18-24: the adaptive RBF compensation, Eqs. 22-24), conventional (computed torque,
// Eq. 18 with d_hat = 0), pid or sliding_mode; all through control::step.
#include <memory>

#include "omni/controller/controller.hpp"
#include "omni/runtime/controller_host.hpp"
#include "omni/scenario/scenario.hpp"

namespace omni::components {
namespace {

class PaperLaw final : public runtime::ControlLaw {
 public:
  explicit PaperLaw(const control::ControllerParams& p) : controller_(p) {}

  control::ControllerOutput step(const trajectory::ReferencePoint& reference, const observer::Estimate& estimate,
                                 double dt) override {
    return control::step(controller_, state_, reference, estimate, dt);
  }
  uint8_t status_mode() const override { return controller_.params.kind == control::ControllerKind::Intelligent ? 1 : 0; }
  runtime::LearntState learnt_state() override { return {&controller_, &state_}; }

 private:
  control::Controller controller_;
  control::ControllerState state_;
};

control::ControllerParams load_config(const params::ParameterSet& p) { return scenario::load_controller(p); }

}  // namespace

OMNI_REGISTER_CONTROL_LAW(PaperLaw, load_config, "controller", "controller",
                          "controller (intelligent | conventional | pid | sliding_mode): reference + state_estimate -> "
                          "wheel_command, controller_status; writes the run log");

}  // namespace omni::components
