// Controller component: the paper's controllers as a law of the runtime's controller host
// (omni/runtime/controller_host.hpp), which owns the inputs, the outputs, the realtime
// health, the run log and the checkpoints. controller.type selects the law: intelligent
// (Eqs. 18-24: the adaptive RBF compensation, Eqs. 22-24), intelligent_robust (the same law
// with its range and rate set by control::design_robust from the scenario), conventional
// (computed torque, Eq. 18 with d_hat = 0), pid or sliding_mode; all through control::step.
#include <memory>

#include "omni/controller/controller.hpp"
#include "omni/runtime/controller_host.hpp"
#include "omni/scenario/scenario.hpp"

namespace omni::components {
namespace {

control::ControllerParams load_config(const params::ParameterSet& p, const core::Node* node);

class PaperLaw final : public runtime::ControlLaw {
 public:
  PaperLaw(const control::ControllerParams& p, const core::Node* node) : controller_(p), node_(node) {}

  control::ControllerOutput step(const trajectory::ReferencePoint& reference, const observer::Estimate& estimate,
                                 double dt) override {
    return control::step(controller_, state_, reference, estimate, dt);
  }
  uint8_t status_mode() const override {  // 1: an RBF network (either intelligent law)
    const auto k = controller_.params.kind;
    return k == control::ControllerKind::Intelligent || k == control::ControllerKind::IntelligentRobust ? 1 : 0;
  }
  runtime::LearntState learnt_state() override { return {&controller_, &state_}; }
  // The gains of Eqs. 20-24 and the torque bound change between steps; the network's shape,
  // the model and the learnt weights stay.
  std::vector<std::string> runtime_parameters() const override {
    return {"rbf.eta", "lambda", "rbf.weight_bound", "torque_limit"};
  }
  void apply_parameters(const params::ParameterSet& p) override {
    const control::ControllerParams c = load_config(p, node_);
    controller_.params.eta = c.eta;
    controller_.params.lambda = c.lambda;
    controller_.params.weight_bound = c.weight_bound;
    controller_.params.torque_limit = c.torque_limit;
  }

 private:
  control::Controller controller_;
  control::ControllerState state_;
  const core::Node* node_;
};

// The robust variant's range and rate come from the trajectory and the observer: from their own
// parameters, overrides included, when a node is configured (NodeOptions::sibling_params); from
// their sections of this node's files when a launch is only validated.
control::ControllerParams load_config(const params::ParameterSet& p, const core::Node* node) {
  control::ControllerParams c = scenario::load_controller(p);
  if (c.kind != control::ControllerKind::IntelligentRobust) return c;
  if (node != nullptr && node->options().sibling_params)
    control::design_robust(c, scenario::robust_design_inputs(node->options().sibling_params(scenario::kTrajectoryNode),
                                                             node->options().sibling_params(scenario::kObserverNode),
                                                             scenario::load_run(p)));
  else
    control::design_robust(c, scenario::robust_design_inputs(p));
  return c;
}

class ControllerComponent final : public runtime::ControllerHost {
 protected:
  std::unique_ptr<runtime::ControlLaw> make_law(const params::ParameterSet& p, const core::Node* node) override {
    return std::make_unique<PaperLaw>(load_config(p, node), node);
  }
};

control::ControllerParams validated(const params::ParameterSet& p) { return load_config(p, nullptr); }

}  // namespace

OMNI_REGISTER_COMPONENT(ControllerComponent, "controller", "controller",
                        "controller (intelligent | intelligent_robust | conventional | pid | smc): reference + "
                        "state_estimate -> wheel_command, controller_status; writes the run log",
                        runtime::validate_law<validated>);
OMNI_REGISTER_COMPONENT_TOPICS("controller", runtime::controller_topics);

}  // namespace omni::components
