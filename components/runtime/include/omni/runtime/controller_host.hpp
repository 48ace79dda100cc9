// The runtime's half of every controller component. A controller adds only its law: one
// step from the reference and the state estimate of step k to a wheel torque (for the
// paper's controllers, Eqs. 18-24 through control::step). The host owns the rest:
//
//   inputs    `reference` and `state_estimate` of step k: the input guard, repeats answered
//             with the cached command, the end of the run, the join of both (step_input.hpp)
//   outputs   `wheel_command` (with the liveliness lease the plant side watches) and
//             `controller_status`, each step; a zero command on a fault
//   health    realtime: the state_estimate DDS deadline and the input watchdog (zero command,
//             resume on the next estimate); the age of the poses used (late inputs: older than
//             a period), with delay_compensation: predict, the pose predicted forward by its
//             age; /diagnostics; the end-of-run summary
//   files     the 34-column run log (run_log.hpp); checkpoints of what the law learnt, and
//             after a respawn the replay of the logged steps since the checkpoint
//   optional  `hardware_status` of a robot bridge, folded into every status
//
// A law is registered as a component with one line:
//
//   MyParams load_config(const omni::params::ParameterSet& p);   // reads and validates its keys
//   class MyLaw : public omni::runtime::ControlLaw { explicit MyLaw(const MyParams&); ... };
//   OMNI_REGISTER_CONTROL_LAW(MyLaw, load_config, "my_law", "controller", "what it is");
//
// Its load_config serves both on_configure and `omni launch --check` (the validator): the
// host reads its own keys (run.*, timing.*, limits.*, checkpoint.*), the law its own, and then
// every key of the node's section must have been read by one of them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "omni/controller/controller.hpp"
#include "omni/core/component.hpp"
#include "omni/runtime/checkpointing.hpp"
#include "omni/scenario/params.hpp"
#include "omni/scenario/limits.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/scenario/timing.hpp"

namespace omni::runtime {

// What checkpoint.file saves and checkpoint.resume restores: a law's learnt state.
struct LearntState {
  const control::Controller* controller = nullptr;
  control::ControllerState* state = nullptr;
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  // One control period of `dt` seconds. Called once per step, in step order (and, after a
  // respawn, again for the logged steps since the checkpoint); never from two threads.
  virtual control::ControllerOutput step(const trajectory::ReferencePoint& reference,
                                         const observer::Estimate& estimate, double dt) = 0;
  // controller_status.mode: 1 for a law that learns online (the paper's intelligent
  // controller), 0 otherwise.
  virtual uint8_t status_mode() const { return 0; }
  // The state checkpoints keep; {} (the default): the law learns nothing, and a
  // checkpoint.file set for it is refused at configure time.
  virtual LearntState learnt_state() { return {}; }
  // The law's keys that may change while it runs (its node's parameter services take them);
  // apply_parameters then gets the node's parameters with the change, at the start of the
  // next control period, before that period's step. {} (the default): none.
  virtual std::vector<std::string> runtime_parameters() const { return {}; }
  virtual void apply_parameters(const params::ParameterSet&) {}
};

// The host's keys that may change while it runs: the input guard's limits.
const std::vector<std::string>& host_runtime_parameters();

class ControllerHost : public core::Component {
 public:
  ControllerHost();
  ~ControllerHost() override;
  void on_configure(core::Node& node) final;
  void on_activate() final;
  void on_shutdown() final;

  // The host's keys.
  struct Config {
    sim::RunParams run;
    scenario::TimingParams timing;
    scenario::InputLimits limits;
    CheckpointConfig checkpoint;
    // robot.* and delay_compensation*: the pose the law sees, predicted forward by its age
    // from the commands sent (control/delay_predictor.hpp), for every law alike.
    control::ControllerParams prediction;
  };
  // Reads the host's keys and, through `make_law`, the law's (in the order the controller's
  // keys have always been read); then requires every key of the section to have been read by
  // one of them. What the validator and on_configure both run.
  template <class MakeLaw>
  static auto configure(const params::ParameterSet& p, Config& host, MakeLaw&& make_law) {
    host.run = scenario::load_run(p);
    auto law = make_law(p);
    host.timing = scenario::load_timing(p);
    host.limits = scenario::load_limits(p);
    host.checkpoint = load_checkpoint_config(p);
    host.prediction.robot = scenario::load_robot(p);
    scenario::load_delay_compensation(p, host.prediction);
    p.check_all_used();
    return law;
  }

 protected:
  // The law for the node's parameters (its load_config reads and validates them). `node`: the
  // node being configured (its options, e.g. sibling_params), nullptr when only validating.
  virtual std::unique_ptr<ControlLaw> make_law(const params::ParameterSet& p, const core::Node* node) = 0;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The topics of every controller: it waits for `reference` and `state_estimate` and
// publishes `wheel_command` and `controller_status` (hardware_status is optional).
core::ComponentTopics controller_topics(const params::ParameterSet&);

template <class Law, auto LoadConfig>
class LawComponent final : public ControllerHost {
 protected:
  std::unique_ptr<ControlLaw> make_law(const params::ParameterSet& p, const core::Node*) override {
    return std::make_unique<Law>(LoadConfig(p));
  }
};

template <auto LoadConfig>
void validate_law(const params::ParameterSet& p) {
  ControllerHost::Config host;
  ControllerHost::configure(p, host, [](const params::ParameterSet& q) { return LoadConfig(q); });
}

}  // namespace omni::runtime

// One line per control law: the law's class, its load_config, the plugin name, the default
// node name (its section in parameter files) and a one-line summary.
#define OMNI_REGISTER_CONTROL_LAW(Law, load_config, plugin, node, summary)                               \
  using OMNI_REGISTER_COMPONENT_CONCAT(omni_law_component_, __LINE__) =                                  \
      ::omni::runtime::LawComponent<Law, load_config>;                                                    \
  OMNI_REGISTER_COMPONENT(OMNI_REGISTER_COMPONENT_CONCAT(omni_law_component_, __LINE__), plugin, node, summary, \
                          ::omni::runtime::validate_law<load_config>);                                    \
  OMNI_REGISTER_COMPONENT_TOPICS(plugin, ::omni::runtime::controller_topics)
