// The controller host (controller_host.hpp): the inputs, outputs, health and files of every
// controller component around its law.
#include "omni/runtime/controller_host.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "omni/controller/delay_predictor.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/runtime/faults.hpp"
#include "omni/runtime/input_age.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/run_log.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/runtime/watchdog.hpp"
#include "omni/runtime/wire.hpp"

namespace omni::runtime {

struct ControllerHost::Impl {
  explicit Impl(ControllerHost& host) : host(host) {}

  void configure(core::Node& node) {
    node_ = &node;
    law_ = ControllerHost::configure(node.params(), cfg_, [this, &node](const params::ParameterSet& p) { return host.make_law(p, &node); });
    const LearntState learnt = law_->learnt_state();
    if (learnt.controller == nullptr && !cfg_.checkpoint.file.empty())
      throw params::ConfigError(node.params().origin("checkpoint.file"), node.params().node_name() + ".checkpoint.file",
                                "this controller learns nothing to checkpoint");
    if (learnt.controller != nullptr) checkpoints_.configure(node, cfg_.checkpoint, *learnt.controller, *learnt.state);
    const control::ControllerParams& pc = cfg_.prediction;
    predictor_ = control::DelayPredictor({pc.robot, pc.prediction_gear_ratio, pc.prediction_motor_lag, pc.max_prediction});
    ages_ = InputAge(cfg_.run.period());
    const Pace pace = pace_of(cfg_.run, cfg_.timing, cfg_.limits);
    reference_in_.emplace(node.resolve("reference"), cfg_.run.steps(), pace);
    estimate_in_.emplace(node.resolve("state_estimate"), cfg_.run.steps(), pace);
    const bool realtime = cfg_.timing.mode == scenario::TimeMode::Realtime;
    // Realtime: DDS DEADLINE on state_estimate (1.5 periods of wall clock) and the
    // wheel_command writer's liveliness lease that the plant side watches. Lockstep arms no
    // wall-clock deadline: there, time is the simulator's steps.
    core::QosProfile command_qos = core::control_path_qos(), estimate_qos = core::control_path_qos();
    command_qos.liveliness_lease = core::kCommandLivelinessLease;
    core::SubscriptionEvents estimate_events;
    if (realtime) {
      const auto deadline = input_deadline(cfg_.timing, cfg_.run.period());
      command_qos = core::realtime_qos(deadline, core::kCommandLivelinessLease);
      estimate_qos = core::realtime_qos(deadline);
      estimate_events.deadline_missed = [this](const core::DeadlineMissedStatus& st) { on_estimate_deadline(st); };
      deadlines_.emplace(node.fully_qualified_name() + " inputs", cfg_.timing.wall(cfg_.run.period()).count() * 1e-9);
      watchdog_.configure(node, cfg_.timing.wall(cfg_.run.period()),
                          cfg_.timing.wall(cfg_.timing.watchdog_periods * cfg_.run.period()),
                          [this] { return !stopped_ && out_.next() > 0; }, [this] { on_inputs_stale(); });
    }
    command_pub_ = node.create_publisher<omni_msgs::msg::WheelCommand>("wheel_command", command_qos);
    // Started by omni launch: the launch's commander token on every command (the plant side
    // accepts commands only with it).
    if (const core::Gid token = command_token_from_env(); token != core::Gid{}) command_pub_->raw().set_sender_token(token);
    status_pub_ = node.create_publisher<omni_msgs::msg::ControllerStatus>("controller_status");
    reference_sub_ = node.create_subscription<omni_msgs::msg::Reference>(
        "reference",
        [this](const omni_msgs::msg::Reference& r, const core::MessageInfo& info) { on_reference(r, origin_of(info)); });
    estimate_sub_ = node.create_subscription<omni_msgs::msg::StateEstimate>(
        "state_estimate",
        [this](const omni_msgs::msg::StateEstimate& e, const core::MessageInfo& info) { on_estimate(e, origin_of(info)); },
        estimate_qos, estimate_events);
    reference_in_->guard().count_malformed_of(reference_sub_->malformed_counter());
    estimate_in_->guard().count_malformed_of(estimate_sub_->malformed_counter());
    // Optional: a hardware bridge's latched fault and error count, folded into every status.
    hardware_sub_ = node.create_subscription<omni_msgs::msg::HardwareStatus>(
        "hardware_status", [this](const omni_msgs::msg::HardwareStatus& h) {
          hardware_fault_ = h.fault();
          hardware_errors_ = h.timeouts() + h.http_errors() + h.connection_errors() + h.malformed() + h.non_finite();
        });
    diagnostics_.configure(node, [this](DiagnosticStatus& s) { fill_diagnostics(s); });
    // Run-time parameters (the node's set_parameters, --set-at): the law's and the input
    // guard's limits, applied at the start of the next step (try_step).
    std::vector<std::string> runtime_keys = law_->runtime_parameters();
    for (const auto& k : host_runtime_parameters()) runtime_keys.push_back(k);
    node.declare_runtime_parameters(runtime_keys, [this](const params::ParameterSet& p, const std::vector<std::string>&) {
      cfg_.limits = scenario::load_limits(p);
      law_->apply_parameters(p);
    });
    // Respawned (--resume): continue the log of the process before, after its last row.
    log_.open(node, cfg_.checkpoint.resume);
    if (log_.kept_rows() > 0) {
      last_logged_step_ = std::lround(log_.last_time() * cfg_.run.control_rate);
      replay_from_ = checkpoints_.resumed_next();  // -1: not resumed from a checkpoint
      resumed_log_next_ = last_logged_step_ + 1;
    }
  }

  void activate() {
    diagnostics_.start();
    if (deadlines_) watchdog_.start();
  }

  void shutdown() {
    diagnostics_.shutdown();
    const LearntState learnt = law_ ? law_->learnt_state() : LearntState{};
    if (learnt.controller != nullptr) checkpoints_.save(out_.next(), *learnt.controller, *learnt.state);
    if (deadlines_) {
      std::fprintf(stderr, "%s\n", deadlines_->summary().c_str());
      std::fprintf(stderr, "%s: %s\n", node_->fully_qualified_name().c_str(),
                   ages_.summary(cfg_.prediction.predict_by_age ? "poses used (predicted forward by their age)" : "poses used")
                       .c_str());
    }
    if (missing_from_ >= 0)
      std::fprintf(stderr, "%s: missing steps %ld-%ld (%ld steps, while the controller was restarted)\n",
                   node_->fully_qualified_name().c_str(), missing_from_, missing_to_, missing_to_ - missing_from_ + 1);
    for (const auto& in : {reference_in_, estimate_in_})
      if (in && in->guard().dropped() > 0)
        std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), in->guard().summary().c_str());
    log_.close();  // an interrupted run leaves no half-written log behind
  }

  // --- inputs ---
  // The step the inputs are expected at: the next to compute, or, resumed from a checkpoint,
  // the step after the continued log's last row (the steps in between are replayed).
  long expected_step() const { return replay_from_ >= 0 ? std::max(out_.next(), resumed_log_next_) : out_.next(); }

  void on_reference(const omni_msgs::msg::Reference& r, const SampleOrigin& from) {
    if (!node_->active()) return;  // not consumed: the lockstep retransmission brings it again
    const Action a = reference_in_->judge(from, r.seq(), wire::to_seconds(r.stamp()),
                                          {{&r.q(), cfg_.limits.max_position, cfg_.limits.max_angle},
                                           {&r.q_dot(), cfg_.limits.max_velocity, cfg_.limits.max_velocity},
                                           {&r.q_ddot(), cfg_.limits.max_acceleration, cfg_.limits.max_acceleration}},
                                          cfg_.limits.max_age, out_.next(), expected_step());
    if (a == Action::Drop) return;  // counted, never used
    if (a == Action::Compute || a == Action::EndOfRun) join_.put_first(static_cast<long>(r.seq()), r);
    try_step();
  }

  void on_estimate(const omni_msgs::msg::StateEstimate& e, const SampleOrigin& from) {
    if (!node_->active()) return;
    const Action a = estimate_in_->judge(from, e.seq(), wire::to_seconds(e.stamp()),
                                         {{&e.q(), cfg_.limits.max_position, cfg_.limits.max_angle},
                                          {&e.q_dot(), cfg_.limits.max_velocity, cfg_.limits.max_velocity}},
                                         cfg_.limits.max_age, out_.next(), expected_step());
    switch (a) {
      case Action::Drop:
      case Action::Ignore: return;
      case Action::Republish:  // a retransmission of the step computed last
        if (out_.message()) command_pub_->publish(*out_.message());
        return;
      case Action::EndOfRun: finish(); return;  // the observer passes on the end of the run
      case Action::Compute:
        join_.put_second(static_cast<long>(e.seq()), e);
        try_step();
        return;
    }
  }

  // --- the law, once both inputs of step k are there ---
  void try_step() {
    if (!node_->active()) return;
    const auto ready = join_.ready(out_.next());  // realtime may skip a step (counted as a miss)
    if (!ready) return;
    const long k = *ready;
    // A parameter change takes effect at a period boundary: before step k's law step.
    if (node_->parameter_change_due(k)) node_->apply_parameter_changes(k, cfg_.run.time_of(k));
    const omni_msgs::msg::Reference& reference = join_.first();
    const omni_msgs::msg::StateEstimate& estimate = join_.second();
    if (deadlines_) input_arrived(k);
    const trajectory::ReferencePoint ref{wire::to_vec(reference.q()), wire::to_vec(reference.q_dot()),
                                         wire::to_vec(reference.q_ddot())};
    const observer::Estimate est{wire::to_vec(estimate.q()), wire::to_vec(estimate.q_dot())};
    // The pose's age at this step: the step's time minus the pose's acquisition stamp (the
    // observer passes the measurement's stamp on). Older than one period: a late input.
    const double age = cfg_.run.time_of(k) - wire::to_seconds(estimate.stamp());
    if (ages_.add(age)) ++late_inputs_;
    // Delay compensation: the law sees where the robot is now (the log keeps the pose as
    // measured).
    const control::ControllerParams& pc = cfg_.prediction;
    observer::Estimate now = est;
    if (pc.predict_by_age) {
      predictor_.measured(wire::to_seconds(estimate.stamp()), est.q);
      // The command's way to the robot: as set, or (negative) the link's one-way delay as
      // the youngest poses show it (their 10th percentile of age: a symmetric link).
      const double lead = pc.prediction_lead >= 0.0 ? pc.prediction_lead : ages_.percentile(0.1);
      now.q = predictor_.predict(cfg_.run.time_of(k), lead);
    }
    if (replay_from_ >= 0) replay(k);
    const control::ControllerOutput out = checked_step(ref, now);
    if (pc.predict_by_age) predictor_.commanded(cfg_.run.time_of(k), out.wheel_speed_rpm);
    publish_step(k, estimate.stamp(), ref, est, out);
  }

  // The law's step, trusted only when its command is finite: a law that returns a
  // non-finite torque or speed commands zero from then on (as the paper's law latches its
  // own fault), and the status names the fault.
  control::ControllerOutput checked_step(const trajectory::ReferencePoint& ref, const observer::Estimate& est) {
    const auto finite = [](const model::Vec3& v) { return v.allFinite(); };
    if (!law_faulted_) {
      control::ControllerOutput out = law_->step(ref, est, cfg_.run.period());
      if (finite(out.torque) && finite(out.wheel_speed_rpm)) return out;
      law_faulted_ = true;
    }
    control::ControllerOutput fault;
    fault.error = est.q - ref.q;
    fault.error_dot = est.q_dot - ref.q_dot;
    fault.fault = true;
    return fault;  // zero torque, zero rpm
  }

  // --- outputs ---
  void publish_step(long k, const builtin_interfaces::msg::Time& stamp, const trajectory::ReferencePoint& ref,
                    const observer::Estimate& est, const control::ControllerOutput& out) {
    const double t = cfg_.run.time_of(k);
    omni_msgs::msg::WheelCommand cmd;
    cmd.stamp(stamp);
    cmd.seq(static_cast<uint64_t>(k));
    cmd.torque(wire::to_array(out.torque));
    cmd.wheel_speed_rpm(wire::to_array(out.wheel_speed_rpm));
    cmd.mode(0);
    omni_msgs::msg::ControllerStatus status = status_base(k, stamp);
    status.t(t);
    status.q_err(wire::to_array(out.error));
    status.q_err_dot(wire::to_array(out.error_dot));
    status.s(wire::to_array(out.combined_error));
    status.d_hat(wire::to_array(out.d_hat));
    status.weight_norm(wire::to_array(out.weight_norm));
    status.mode(law_->status_mode());
    status.fault(code(out.fault ? ControllerFault::NonFinite : ControllerFault::None));
    if (out.fault && !fault_reported_) {
      fault_reported_ = true;
      std::fprintf(stderr, "%s: FAULT at step %ld: non-finite or out-of-range value; commanding zero\n",
                   node_->fully_qualified_name().c_str(), k);
    }
    note_gap(k);
    log_.add(scenario::make_row(t, est, ref, out));
    status_pub_->publish(status);
    command_pub_->publish(cmd);
    out_.computed(k, cmd);
    const LearntState learnt = law_->learnt_state();
    if (learnt.controller != nullptr) checkpoints_.after_step(out_.next(), *learnt.controller, *learnt.state);
  }

  omni_msgs::msg::ControllerStatus status_base(long k, const builtin_interfaces::msg::Time& stamp) const {
    omni_msgs::msg::ControllerStatus status;
    status.stamp(stamp);
    status.seq(static_cast<uint64_t>(k));
    status.deadline_misses(deadlines_ ? static_cast<uint32_t>(deadlines_->misses() + late_inputs_) : 0);
    status.dropped_samples(
        static_cast<uint32_t>(reference_in_->guard().dropped() + estimate_in_->guard().dropped()));
    status.hardware_fault(hardware_fault_);
    status.hardware_errors(hardware_errors_);
    return status;
  }

  // Zero command and a status naming the fault. The newest estimate's stamp: a zero stamp
  // would be dropped as stale by the plant side.
  void publish_stop(ControllerFault fault) {
    const builtin_interfaces::msg::Time stamp = join_.has_second() ? join_.second().stamp() : builtin_interfaces::msg::Time{};
    omni_msgs::msg::WheelCommand zero;
    zero.stamp(stamp);
    zero.seq(static_cast<uint64_t>(out_.next()));
    zero.mode(1);  // stop
    command_pub_->publish(zero);
    if (cfg_.prediction.predict_by_age) predictor_.commanded(cfg_.run.time_of(out_.next()), model::Vec3::Zero());
    omni_msgs::msg::ControllerStatus status = status_base(out_.next(), stamp);
    status.fault(code(fault));
    status_pub_->publish(status);
    stopped_ = true;
    last_fault_ = fault;
  }

  // Resumed from the checkpoint of step c (saved every checkpoint.every steps) with the log of
  // the process before, which holds every step it computed after c: the inputs of those steps
  // (q, q_dot, q_d, q_d_dot, q_d_ddot, written round-trip exact) go through the same law
  // again, once, before step k, so that the state is the one an uninterrupted run has at k
  // (checkpoint.every > 1 loses nothing). A logged output that differs is reported.
  void replay(long k) {
    const long from = replay_from_;
    replay_from_ = -1;
    std::vector<scenario::LogRow> rows;
    try {
      rows = scenario::read_log(log_.tmp_path());
    } catch (const scenario::LogError& e) {
      std::fprintf(stderr, "%s: cannot replay the log: %s\n", node_->fully_qualified_name().c_str(), e.what());
      return;
    }
    long replayed = 0, first = -1, last = -1, differ = 0;
    for (const auto& r : rows) {
      const long j = std::lround(r[scenario::col::t] * cfg_.run.control_rate);
      if (j < from || j >= k) continue;
      const auto v = [&r](int c) { return model::Vec3(r[c], r[c + 1], r[c + 2]); };
      const trajectory::ReferencePoint ref{v(scenario::col::q_d), v(scenario::col::q_d_dot), v(scenario::col::q_d_ddot)};
      const observer::Estimate est{v(scenario::col::q), v(scenario::col::q_dot)};
      const control::ControllerOutput out = law_->step(ref, est, cfg_.run.period());
      if (out.torque != v(scenario::col::torque)) ++differ;
      if (first < 0) first = j;
      last = j;
      ++replayed;
    }
    if (replayed > 0)
      std::fprintf(stderr, "%s: replayed steps %ld-%ld from the log onto the checkpoint of step %ld%s\n",
                   node_->fully_qualified_name().c_str(), first, last, from,
                   differ ? (" (" + std::to_string(differ) + " outputs differ from the log)").c_str() : "");
  }

  // Realtime: the steps while the process before was dead (or not yet restarted) could not
  // be computed; the first step after a restart names that range, and the summary and
  // /diagnostics keep it. Lockstep has no gap: the simulator waits for the restarted one.
  void note_gap(long k) {
    if (last_logged_step_ < 0) return;
    const long first_missing = last_logged_step_ + 1;
    last_logged_step_ = -1;  // once, at the first step after the restart
    if (k <= first_missing) return;
    missing_from_ = first_missing;
    missing_to_ = k - 1;
    std::fprintf(stderr, "%s: restarted at step %ld: steps %ld-%ld were not computed (the log holds every other row)\n",
                 node_->fully_qualified_name().c_str(), k, missing_from_, missing_to_);
  }

  void finish() {
    if (node_->is_finished()) return;
    log_.commit();
    node_->finished();
  }

  // --- realtime health ---
  void input_arrived(long k) {
    const auto now = std::chrono::steady_clock::now();
    watchdog_.feed(now);
    deadlines_->arrived(k, now);
    if (deadline_stop_)
      std::fprintf(stderr, "%s: state_estimate back (step %ld): resuming\n", node_->fully_qualified_name().c_str(), k);
    stopped_ = false;
    deadline_stop_ = false;
  }

  // DDS DEADLINE: no state estimate for 1.5 periods: command zero at once; the next estimate
  // resumes control. The watchdog (watchdog_periods, on both inputs) stays as the second line.
  void on_estimate_deadline(const core::DeadlineMissedStatus& st) {
    ++estimate_deadline_misses_;
    if (node_->is_finished() || !node_->active() || out_.next() == 0 || stopped_) return;
    const double since_ms =
        st.last_sample_steady_ns == 0
            ? 0.0
            : (std::chrono::steady_clock::now().time_since_epoch().count() - st.last_sample_steady_ns) * 1e-6;
    std::fprintf(stderr, "%s: FAULT: state_estimate deadline missed (none for %.1f ms): commanding zero\n",
                 node_->fully_qualified_name().c_str(), since_ms);
    deadline_stop_ = true;
    publish_stop(ControllerFault::EstimateDeadline);
  }

  void on_inputs_stale() {
    std::fprintf(stderr, "%s: no fresh input for %.3g periods: commanding zero\n", node_->fully_qualified_name().c_str(),
                 cfg_.timing.watchdog_periods);
    publish_stop(ControllerFault::InputsStale);
  }

  void fill_diagnostics(DiagnosticStatus& s) {
    add_guard(s, reference_in_->guard());
    add_guard(s, estimate_in_->guard());
    add_malformed(s, node_->resolve("hardware_status"), *hardware_sub_);
    add_value(s, "deadline_misses", deadlines_ ? deadlines_->misses() + late_inputs_ : 0);
    // Late inputs: steps whose pose was older than one control period (counted in
    // deadline_misses too), and the age distribution of the poses the steps used.
    char ms[32];
    const auto fmt = [&ms](double seconds) {
      std::snprintf(ms, sizeof ms, "%.2f", 1e3 * seconds);
      return std::string(ms);
    };
    add_value(s, "late_input", late_inputs_);
    add_value(s, "late_input age_p50_ms", fmt(ages_.percentile(0.5)));
    add_value(s, "late_input age_p99_ms", fmt(ages_.percentile(0.99)));
    add_value(s, "late_input age_max_ms", fmt(ages_.max()));
    if (late_inputs_ > 0) raise_level(s, diagnostic_level::WARN, "late inputs: poses older than a period");
    add_value(s, "state_estimate dds_deadline_misses", estimate_deadline_misses_);
    const ControllerFault fault =
        fault_reported_ ? ControllerFault::NonFinite : stopped_ ? last_fault_ : ControllerFault::None;
    add_value(s, "fault", code(fault));
    add_value(s, "steps", static_cast<uint64_t>(out_.next()));
    if (missing_from_ >= 0) {
      add_value(s, "missing_steps", std::to_string(missing_from_) + "-" + std::to_string(missing_to_));
      raise_level(s, diagnostic_level::WARN, "steps missing while restarted");
    }
    if (deadlines_ && deadlines_->misses() > 0) raise_level(s, diagnostic_level::WARN, "deadlines missed");
    if (fault == ControllerFault::InputsStale) raise_level(s, diagnostic_level::ERROR, "inputs stale: commanding zero");
    if (fault == ControllerFault::NonFinite)
      raise_level(s, diagnostic_level::ERROR, "fault: non-finite or out-of-range value, commanding zero");
    if (fault == ControllerFault::EstimateDeadline)
      raise_level(s, diagnostic_level::ERROR, "state_estimate deadline missed: commanding zero");
  }

  ControllerHost& host;
  core::Node* node_ = nullptr;
  Config cfg_;
  std::unique_ptr<ControlLaw> law_;
  std::optional<StepInput> reference_in_, estimate_in_;
  long last_logged_step_ = -1;                // resumed: the last step in the continued log
  long replay_from_ = -1;                     // resumed: the checkpoint's step, until replay()
  long resumed_log_next_ = 0;                 // resumed: the step after the continued log's last row
  long missing_from_ = -1, missing_to_ = -1;  // realtime: the steps lost to a restart
  StepJoin<omni_msgs::msg::Reference, omni_msgs::msg::StateEstimate> join_;
  StepOutput<omni_msgs::msg::WheelCommand> out_;
  RunLog log_;
  Checkpointing checkpoints_;
  DiagnosticsPublisher diagnostics_;
  std::optional<DeadlineMonitor> deadlines_;
  InputWatchdog watchdog_;
  bool fault_reported_ = false;
  bool law_faulted_ = false;  // the law returned a non-finite command: zero from then on
  bool stopped_ = false;
  bool deadline_stop_ = false;  // stopped by the state_estimate DDS deadline
  ControllerFault last_fault_ = ControllerFault::None;
  uint64_t estimate_deadline_misses_ = 0;
  InputAge ages_;
  uint64_t late_inputs_ = 0;
  control::DelayPredictor predictor_;
  uint8_t hardware_fault_ = 0;
  uint32_t hardware_errors_ = 0;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::WheelCommand>> command_pub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::ControllerStatus>> status_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::Reference>> reference_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::StateEstimate>> estimate_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::HardwareStatus>> hardware_sub_;
};

ControllerHost::ControllerHost() : impl_(std::make_unique<Impl>(*this)) {}
ControllerHost::~ControllerHost() = default;
void ControllerHost::on_configure(core::Node& node) { impl_->configure(node); }
void ControllerHost::on_activate() { impl_->activate(); }
void ControllerHost::on_shutdown() { impl_->shutdown(); }

const std::vector<std::string>& host_runtime_parameters() {
  static const std::vector<std::string> keys = {"limits.max_position", "limits.max_angle", "limits.max_velocity",
                                                "limits.max_acceleration", "limits.max_age"};
  return keys;
}

core::ComponentTopics controller_topics(const params::ParameterSet&) {
  return {{"reference", "state_estimate"}, {"wheel_command", "controller_status"}};
}

}  // namespace omni::runtime
