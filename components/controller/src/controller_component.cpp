// Controller component: reference + state estimate of a step -> wheel command and status
// (Eqs. 18-24 via the algorithm layer); owns the run log (34 columns, as omni simulate).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include "omni/scenario/checkpoint.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/scenario/log_format.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/input_guard.hpp"
#include "omni/runtime/wire.hpp"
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
    run_ = scenario::load_run(node.params());
    controller_.emplace(scenario::load_controller(node.params()));
    timing_ = scenario::load_timing(node.params());
    limits_ = scenario::load_limits(node.params());
    reference_guard_ = runtime::InputGuard(node.resolve("reference"));
    estimate_guard_ = runtime::InputGuard(node.resolve("state_estimate"));
    checkpoint_file_ = node.params().get_string("checkpoint.file", {}, "");
    checkpoint_every_ = node.params().get_int("checkpoint.every", params::Range::closed(1, 1000000), 50);
    const bool resume = node.params().get_bool("checkpoint.resume", false);
    node.params().check_all_used();
    if (resume) {
      // A respawned controller continues with what it had learnt; a fresh run starts from
      // zero weights unless asked (--resume), so reproductions stay reproductions.
      if (checkpoint_file_.empty())
        throw params::ConfigError(node.params().origin("checkpoint.resume"), node.name() + ".checkpoint.resume",
                                  "resuming needs checkpoint.file");
      try {
        if (::access(checkpoint_file_.c_str(), F_OK) != 0) {
          // Killed before its first checkpoint: nothing learnt to resume.
          std::fprintf(stderr, "%s: no checkpoint %s yet: starting from zero weights\n",
                       node.fully_qualified_name().c_str(), checkpoint_file_.c_str());
          throw std::logic_error("none");
        }
        const auto k = scenario::checkpoint::load_controller(checkpoint_file_, *controller_, state_);
        std::fprintf(stderr, "%s: resumed from %s (saved at step %llu)\n", node.fully_qualified_name().c_str(),
                     checkpoint_file_.c_str(), static_cast<unsigned long long>(k));
      } catch (const scenario::checkpoint::CheckpointError& e) {
        throw params::ConfigError(checkpoint_file_, node.name() + ".checkpoint.resume",
                                  std::string("cannot resume: ") + e.what());
      } catch (const std::logic_error&) {
      }
    }
    if (timing_.mode == scenario::TimeMode::Realtime)
      deadlines_.emplace(node.fully_qualified_name() + " inputs", timing_.wall(run_.period()).count() * 1e-9);
    // Realtime: DDS DEADLINE on state_estimate (runtime::input_deadline: 1.5 periods of wall
    // clock), and the wheel_command writer's liveliness lease that the plant side watches.
    // Lockstep arms no wall-clock deadline: there, time is the simulator's steps.
    core::QosProfile command_qos = core::control_path_qos(), estimate_qos = core::control_path_qos();
    command_qos.liveliness_lease = core::kCommandLivelinessLease;
    core::SubscriptionEvents estimate_events;
    if (timing_.mode == scenario::TimeMode::Realtime) {
      command_qos = core::realtime_qos(runtime::input_deadline(timing_, run_.period()), core::kCommandLivelinessLease);
      estimate_qos = core::realtime_qos(runtime::input_deadline(timing_, run_.period()));
      estimate_events.deadline_missed = [this](const core::DeadlineMissedStatus& st) { on_estimate_deadline(st); };
    }
    command_pub_ = node.create_publisher<omni_msgs::msg::WheelCommand>("wheel_command", command_qos);
    status_pub_ = node.create_publisher<omni_msgs::msg::ControllerStatus>("controller_status");
    reference_sub_ = node.create_subscription<omni_msgs::msg::Reference>(
        "reference", [this](const omni_msgs::msg::Reference& r) { on_reference(r); });
    estimate_sub_ = node.create_subscription<omni_msgs::msg::StateEstimate>(
        "state_estimate", [this](const omni_msgs::msg::StateEstimate& e) { on_estimate(e); }, estimate_qos,
        estimate_events);
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { fill_diagnostics(s); });
    // Optional: a hardware bridge's latched fault and error count, folded into every status.
    hardware_sub_ = node.create_subscription<omni_msgs::msg::HardwareStatus>(
        "hardware_status", [this](const omni_msgs::msg::HardwareStatus& h) {
          hardware_fault_ = h.fault();
          hardware_errors_ = h.timeouts() + h.http_errors() + h.connection_errors() + h.malformed() + h.non_finite();
        });
    if (!node.options().log_dir.empty()) {
      log_ = std::make_unique<scenario::LogWriter>(node.options().log_dir + "/" + log_name_for(node.ns()));
    }
  }

  void on_activate() override {
    diagnostics_.start();
    if (deadlines_) {
      last_input_ = std::chrono::steady_clock::now();
      watchdog();
    }
  }

  void on_shutdown() override {
    diagnostics_.shutdown();
    save_checkpoint();
    if (deadlines_) std::fprintf(stderr, "%s\n", deadlines_->summary().c_str());
    for (const auto* g : {&reference_guard_, &estimate_guard_})
      if (g->dropped() > 0) std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), g->summary().c_str());
    // An interrupted run leaves no half-written log behind (LogWriter removes its .tmp).
    log_.reset();
  }

 private:
  void on_reference(const omni_msgs::msg::Reference& r) {
    if (!node_->active()) return;  // not consumed: the lockstep retransmission brings it again
    const runtime::Verdict v = reference_guard_.check(
        r.seq(), wire::to_seconds(r.stamp()),
        {{&r.q(), limits_.max_position, limits_.max_angle},
         {&r.q_dot(), limits_.max_velocity, limits_.max_velocity},
         {&r.q_ddot(), limits_.max_acceleration, limits_.max_acceleration}},
        limits_.max_age);
    if (v == runtime::Verdict::Drop) return;  // counted, never used
    if (v == runtime::Verdict::Repeat || static_cast<long>(r.seq()) < next_k_) {
      try_step();
      return;
    }
    reference_ = r;
    try_step();
  }

  void on_estimate(const omni_msgs::msg::StateEstimate& e) {
    if (!node_->active()) return;
    const long k = static_cast<long>(e.seq());
    const runtime::Verdict v = estimate_guard_.check(
        e.seq(), wire::to_seconds(e.stamp()),
        {{&e.q(), limits_.max_position, limits_.max_angle}, {&e.q_dot(), limits_.max_velocity, limits_.max_velocity}},
        limits_.max_age);
    if (v == runtime::Verdict::Drop) return;  // counted, never used
    if (v == runtime::Verdict::Repeat) {
      if (k == next_k_ - 1 && last_command_) command_pub_->publish(*last_command_);  // retransmission
      else try_step();
      return;
    }
    if (k >= run_.steps()) {  // the observer passes on the end of the run
      finish();
      return;
    }
    if (k < next_k_) return;
    estimate_ = e;
    try_step();
  }

  void try_step() {
    if (!reference_ || !estimate_ || !node_->active()) return;
    // Lockstep delivers every step in order; realtime may skip one (counted as a miss).
    if (reference_->seq() != estimate_->seq() || static_cast<long>(reference_->seq()) < next_k_) return;
    const long k = static_cast<long>(reference_->seq());
    if (deadlines_) {
      last_input_ = std::chrono::steady_clock::now();
      deadlines_->arrived(k, last_input_);
      if (deadline_stop_)
        std::fprintf(stderr, "%s: state_estimate back (step %ld): resuming\n", node_->fully_qualified_name().c_str(), k);
      stopped_ = false;
      deadline_stop_ = false;
    }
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
    status.fault(out.fault ? 2 : 0);  // 2: non-finite or out-of-range value, commanding zero
    status.deadline_misses(deadlines_ ? static_cast<uint32_t>(deadlines_->misses()) : 0);
    status.dropped_samples(static_cast<uint32_t>(reference_guard_.dropped() + estimate_guard_.dropped()));
    status.hardware_fault(hardware_fault_);
    status.hardware_errors(hardware_errors_);
    if (out.fault && !fault_reported_) {
      fault_reported_ = true;
      std::fprintf(stderr, "%s: FAULT at step %ld: non-finite or out-of-range value; commanding zero\n",
                   node_->fully_qualified_name().c_str(), k);
    }
    if (log_) log_->add(scenario::make_row(t, est, ref, out));
    status_pub_->publish(status);
    command_pub_->publish(cmd);
    last_command_ = cmd;
    next_k_ = k + 1;
    if (!checkpoint_file_.empty() && next_k_ % checkpoint_every_ == 0) save_checkpoint();
  }

  // The weights periodically and at shutdown, atomically (bringup/checkpoint.hpp).
  void save_checkpoint() {
    if (checkpoint_file_.empty() || next_k_ == 0) return;
    try {
      scenario::checkpoint::save_controller(checkpoint_file_, *controller_, state_, static_cast<uint64_t>(next_k_));
    } catch (const scenario::checkpoint::CheckpointError& e) {
      std::fprintf(stderr, "%s: checkpoint not saved: %s\n", node_->fully_qualified_name().c_str(), e.what());
    }
  }

  void finish() {
    if (node_->is_finished()) return;
    if (log_) log_->commit();
    node_->finished();
  }

  // Realtime, DDS DEADLINE: no state estimate for input_deadline (1.5 periods, i.e. half a
  // period past the one that was due): command zero at once and report fault 3 in
  // controller_status; the next estimate resumes control (try_step). The watchdog below
  // (watchdog_periods, on both inputs) stays as the second line.
  void on_estimate_deadline(const core::DeadlineMissedStatus& st) {
    ++estimate_deadline_misses_;
    if (node_->is_finished() || !node_->active() || next_k_ == 0 || stopped_) return;
    stopped_ = true;
    deadline_stop_ = true;
    const double since_ms =
        st.last_sample_steady_ns == 0
            ? 0.0
            : (std::chrono::steady_clock::now().time_since_epoch().count() - st.last_sample_steady_ns) * 1e-6;
    std::fprintf(stderr, "%s: FAULT: state_estimate deadline missed (none for %.1f ms): commanding zero\n",
                 node_->fully_qualified_name().c_str(), since_ms);
    publish_stop(3);  // 3: state_estimate deadline missed
  }

  void publish_stop(uint8_t fault) {
    omni_msgs::msg::WheelCommand zero;
    // The newest estimate's stamp: a zero stamp would be dropped as stale by the plant side.
    if (estimate_) zero.stamp(estimate_->stamp());
    zero.seq(static_cast<uint64_t>(next_k_));
    zero.mode(1);  // stop
    command_pub_->publish(zero);
    omni_msgs::msg::ControllerStatus status;
    if (estimate_) status.stamp(estimate_->stamp());
    status.seq(static_cast<uint64_t>(next_k_));
    status.fault(fault);
    status.hardware_fault(hardware_fault_);
    status.hardware_errors(hardware_errors_);
    status.deadline_misses(deadlines_ ? static_cast<uint32_t>(deadlines_->misses()) : 0);
    status.dropped_samples(static_cast<uint32_t>(reference_guard_.dropped() + estimate_guard_.dropped()));
    status_pub_->publish(status);
    last_fault_ = fault;
  }

  void fill_diagnostics(runtime::DiagnosticStatus& s) {
    runtime::add_guard(s, reference_guard_);
    runtime::add_guard(s, estimate_guard_);
    runtime::add_value(s, "deadline_misses", deadlines_ ? deadlines_->misses() : 0);
    runtime::add_value(s, "state_estimate dds_deadline_misses", estimate_deadline_misses_);
    const uint8_t fault = fault_reported_ ? 2 : stopped_ ? last_fault_ : 0;
    runtime::add_value(s, "fault", fault);
    runtime::add_value(s, "steps", static_cast<uint64_t>(next_k_));
    if (deadlines_ && deadlines_->misses() > 0) runtime::raise_level(s, runtime::diagnostic_level::WARN, "deadlines missed");
    if (fault == 1) runtime::raise_level(s, runtime::diagnostic_level::ERROR, "inputs stale: commanding zero");
    if (fault == 2) runtime::raise_level(s, runtime::diagnostic_level::ERROR, "fault: non-finite or out-of-range value, commanding zero");
    if (fault == 3) runtime::raise_level(s, runtime::diagnostic_level::ERROR, "state_estimate deadline missed: commanding zero");
  }

  // Realtime: when inputs stop coming for watchdog_periods, command zero and say so.
  void watchdog() {
    if (node_->is_finished() || !node_->active()) return;
    const auto now = std::chrono::steady_clock::now();
    if (!stopped_ && next_k_ > 0 && now - last_input_ > timing_.wall(timing_.watchdog_periods * run_.period())) {
      stopped_ = true;
      last_fault_ = 1;
      std::fprintf(stderr, "%s: no fresh input for %.3g periods: commanding zero\n", node_->fully_qualified_name().c_str(),
                   timing_.watchdog_periods);
      omni_msgs::msg::WheelCommand zero;
      if (estimate_) zero.stamp(estimate_->stamp());  // a zero stamp is dropped as stale by the plant side
      zero.seq(static_cast<uint64_t>(next_k_));
      zero.mode(1);  // stop
      command_pub_->publish(zero);
      omni_msgs::msg::ControllerStatus status;
      status.seq(static_cast<uint64_t>(next_k_));
      status.fault(1);  // inputs stale
      status.hardware_fault(hardware_fault_);
      status.hardware_errors(hardware_errors_);
      status.deadline_misses(static_cast<uint32_t>(deadlines_->misses()));
      status_pub_->publish(status);
    }
    node_->post_after(timing_.wall(run_.period()), [this] { watchdog(); });
  }

  core::Node* node_ = nullptr;
  sim::RunParams run_;
  std::optional<control::Controller> controller_;
  control::ControllerState state_;
  long next_k_ = 0;
  std::optional<omni_msgs::msg::Reference> reference_;
  std::optional<omni_msgs::msg::StateEstimate> estimate_;
  std::optional<omni_msgs::msg::WheelCommand> last_command_;
  std::unique_ptr<scenario::LogWriter> log_;
  scenario::TimingParams timing_;
  scenario::InputLimits limits_;
  runtime::InputGuard reference_guard_{"reference"}, estimate_guard_{"state_estimate"};
  bool fault_reported_ = false;
  std::string checkpoint_file_;
  int checkpoint_every_ = 50;
  std::optional<runtime::DeadlineMonitor> deadlines_;
  std::chrono::steady_clock::time_point last_input_;
  bool stopped_ = false;
  bool deadline_stop_ = false;             // stopped by the state_estimate DDS deadline
  uint8_t last_fault_ = 0;                 // fault code of the latest stop
  uint64_t estimate_deadline_misses_ = 0;  // DDS deadline misses on state_estimate
  runtime::DiagnosticsPublisher diagnostics_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::WheelCommand>> command_pub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::ControllerStatus>> status_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::Reference>> reference_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::StateEstimate>> estimate_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::HardwareStatus>> hardware_sub_;
  uint8_t hardware_fault_ = 0;
  uint32_t hardware_errors_ = 0;
};

void validate(const params::ParameterSet& p) {
  scenario::load_run(p);
  scenario::load_controller(p);
  scenario::load_timing(p);
  scenario::load_limits(p);
  p.get_string("checkpoint.file", {}, "");
  p.get_int("checkpoint.every", params::Range::closed(1, 1000000), 50);
  p.get_bool("checkpoint.resume", false);
  p.check_all_used();
}

}  // namespace

OMNI_REGISTER_COMPONENT(ControllerComponent, "controller", "controller",
                        "controller (intelligent | conventional): reference + state_estimate -> wheel_command, "
                        "controller_status; writes the run log",
                        validate);

}  // namespace omni::components
