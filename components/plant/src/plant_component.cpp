// Plant simulator component. Publishes the measured pose, the ground truth and the clock of
// each control step. Torque-driven or wheel-speed-driven plant.
//
// Lockstep (lockstep.hpp): owns time; advances one control period (RK4 at the plant rate)
// when that step's wheel command has arrived; lockstep.max_speed (sim seconds per wall
// second, 0 = unbounded) caps how fast, as Gazebo's real-time factor does, so that a live
// monitor or a slow process on the domain can keep up with a lockstep run.
// Realtime (timing.hpp): paced by the wall clock (scaled by time_scale). At the end of each
// control period on the wall clock it integrates that period at the plant rate with the
// command that arrived in time for it (zero-order hold from the period's start, as a motor
// driver latches its set points at the control tick), then publishes the next step. A
// command that misses its period is a deadline miss: the previous command is held; after
// watchdog_periods without a fresh command the robot is stopped (zero command).
// Teleoperation (teleop.enabled, realtime only): the robot follows geometry_msgs/Twist on
// /<ns>/cmd_vel instead of wheel_command (sim/teleop.hpp), and stops when no Twist has come
// for teleop.timeout.
#include <chrono>
#include <cstdio>
#include <optional>

#include "omni/runtime/diagnostics.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/steppers.hpp"
#include "omni/runtime/lockstep.hpp"
#include "omni/runtime/time_owner.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/input_guard.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/twist_input.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/core/component.hpp"
#include "omni/sim/teleop.hpp"

namespace omni::components {
namespace {

using params::Range;

struct TeleopConfig : runtime::TeleopKeys {
  bool enabled = false;
};

TeleopConfig load_teleop(const params::ParameterSet& p, const scenario::TimingParams& timing) {
  TeleopConfig t;
  t.enabled = p.get_bool("teleop.enabled", false);
  static_cast<runtime::TeleopKeys&>(t) = runtime::load_teleop_keys(p);
  if (t.enabled && timing.mode != scenario::TimeMode::Realtime)
    throw params::ConfigError(p.origin("teleop.enabled"), "teleop.enabled",
                              "teleoperation needs time_mode: realtime (a lockstep plant advances only on wheel commands)");
  return t;
}

// Everything the simulator reads, for on_configure and the validator alike.
struct Config {
  sim::RunParams run;
  sim::PlantConfig plant;
  std::chrono::microseconds retransmit{200000};
  std::string clock_topic;
  int min_clock_readers = 1;
  double max_speed = 0.0;
  scenario::TimingParams timing;
  scenario::InputLimits limits;
  TeleopConfig teleop;
};

Config load_config(const params::ParameterSet& p) {
  Config c;
  c.run = scenario::load_run(p);
  c.plant = scenario::load_plant(p, c.run);
  c.retransmit = std::chrono::microseconds(static_cast<long>(
      1000.0 * p.get_double("lockstep.retransmit_ms", Range::open_closed(0.0, 600000.0), runtime::kDefaultRetransmitMs)));
  c.clock_topic = p.get_string("clock_topic", {}, runtime::kDefaultClockTopic);
  c.min_clock_readers = p.get_int("lockstep.min_clock_subscribers", Range::closed(1, 1000), 1);
  c.max_speed = p.get_double("lockstep.max_speed", Range::closed(0.0, 1e6), 0.0);
  c.timing = scenario::load_timing(p);
  c.limits = scenario::load_limits(p);
  c.teleop = load_teleop(p, c.timing);
  p.check_all_used();
  return c;
}

class PlantSimulator final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    const Config c = load_config(node.params());
    run_ = c.run;
    config_ = c.plant;
    retransmit_ = c.retransmit;
    clock_topic_ = c.clock_topic;
    min_clock_readers_ = c.min_clock_readers;
    max_speed_ = c.max_speed;
    timing_ = c.timing;
    limits_ = c.limits;
    teleop_ = c.teleop;
    guard_ = runtime::InputGuard(node.resolve("wheel_command"));
    commanders_ = runtime::load_commanders(node.params(), run_, timing_);
    if (timing_.mode == scenario::TimeMode::Realtime && !teleop_.enabled)
      deadlines_.emplace(node.fully_qualified_name() + " wheel_command", timing_.wall(run_.period()).count() * 1e-9);
    trajectory::TrajectoryParams traj;
    if (config_.initial == sim::InitialState::OnReference) {
      // The paper starts on the reference: read the trajectory's own section.
      const params::ParameterSet tp = node.options().sibling_params("trajectory");
      traj = scenario::load_trajectory(tp);
    }
    time_.configure(node, [this] { return graph_present(); });
    stepper_.emplace(config_, run_);
    state_ = sim::initial_state(config_, traj);
    measured_pub_ = node.create_publisher<omni_msgs::msg::MeasuredPose>("measured_pose");
    truth_pub_ = node.create_publisher<omni_msgs::msg::GroundTruth>("ground_truth");
    clock_pub_ = node.create_publisher<rosgraph_msgs::msg::Clock>(clock_topic_);
    // Realtime: DDS DEADLINE and LIVELINESS on wheel_command. The reader requests the
    // controller's lease (0.1 s), so Fast DDS declares a writer not alive 0.1 s after its last
    // assertion, and only writers that assert liveliness at least that often can command the
    // robot. Lockstep: no wall-clock QoS (time is the simulator's steps).
    core::QosProfile command_qos = core::control_path_qos();
    core::SubscriptionEvents command_events;
    if (deadlines_) {
      command_qos = core::realtime_qos(runtime::input_deadline(timing_, run_.period()), core::kCommandLivelinessLease);
      command_events.liveliness_changed = [this](const core::LivelinessChangedStatus& st) { on_command_liveliness(st); };
    }
    command_sub_ = node.create_subscription<omni_msgs::msg::WheelCommand>(
        "wheel_command",
        [this](const omni_msgs::msg::WheelCommand& c, const core::MessageInfo& info) { on_command(c, info); },
        command_qos, command_events);
    guard_.count_malformed_of(command_sub_->malformed_counter());
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { fill_diagnostics(s); });
    if (teleop_.enabled) {
      teleop_torque_plant_.emplace(config_.torque);
      teleop_wheel_plant_.emplace(config_.wheel_speed);
      twist_in_ = runtime::TwistInput(teleop_.limits);
      cmd_vel_sub_ = node.create_subscription<geometry_msgs::msg::Twist>(
          "cmd_vel", [this](const geometry_msgs::msg::Twist& t) { twist_in_.on_twist(t); });
      std::fprintf(stderr, "%s: teleoperation: following %s (limits %.2f m/s, %.2f rad/s; stop after %.2f s without one)\n",
                   node.fully_qualified_name().c_str(), node.resolve("cmd_vel").c_str(), teleop_.limits.max_linear_speed,
                   teleop_.limits.max_angular_speed, teleop_.timeout);
    }
  }

  void on_shutdown() override {
    diagnostics_.shutdown();
    if (deadlines_) std::fprintf(stderr, "%s\n", deadlines_->summary().c_str());
    if (guard_.dropped() > 0) std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), guard_.summary().c_str());
    if (commanders_.commanders() > 1) std::fprintf(stderr, "%s %s\n", node_->fully_qualified_name().c_str(), commanders_.summary().c_str());
    if (teleop_.enabled)
      std::fprintf(stderr, "%s input %s: %llu accepted, non_finite %llu, limited %llu; wheel commands ignored %llu; stopped %llu times\n",
                   node_->fully_qualified_name().c_str(), node_->resolve("cmd_vel").c_str(), (unsigned long long)twist_in_.accepted(),
                   (unsigned long long)twist_in_.non_finite(), (unsigned long long)twist_in_.limited(),
                   (unsigned long long)commands_ignored_, (unsigned long long)teleop_stops_);
  }

  void on_activate() override {
    diagnostics_.start();
    if (!started_) {
      // Lockstep retransmits a lost step; realtime waits for the rest of the graph to match.
      const auto settle = realtime() ? std::chrono::nanoseconds(runtime::kRealtimeStartSettle) : std::chrono::nanoseconds(0);
      time_.wait_for_graph(settle, [this] {
        if (!graph_present())  // never silent: what the graph still lacks, by topic and by peer
          std::fprintf(stderr, "%s: starting after %.0f s without %s\n", node_->fully_qualified_name().c_str(),
                       std::chrono::duration<double>(runtime::kStartupMatchTimeout).count(), missing_links().c_str());
        started_ = true;
        period_start_ = std::chrono::steady_clock::now();
        publish_step();
        if (realtime()) run_periods();
      });
    } else if (realtime()) {
      // Resume on the wall clock from where we paused.
      period_start_ = std::chrono::steady_clock::now();
      run_periods();
    } else if (pending_) {
      lockstep_command(*pending_);  // a command that came while inactive
    } else {
      publish_step();  // resume: the graph may have missed step k while we were inactive
    }
  }

 private:
  // Before step 0: wait (briefly) until the graph is there — a controller that commands
  // us, a clock reader (trajectory) and a pose or ground-truth reader (observer) — so that
  // step 0 is not lost to discovery; retransmission covers the links this cannot see.
  bool graph_present() const {
    if (teleop_.enabled)  // a teleoperator may come at any time: wait only for a pose reader
      return measured_pub_->raw().matched_subscriptions() > 0 || truth_pub_->raw().matched_subscriptions() > 0;
    return command_sub_->matched_publishers() > 0 &&
           clock_pub_->raw().matched_subscriptions() >= static_cast<size_t>(min_clock_readers_) &&
           (measured_pub_->raw().matched_subscriptions() > 0 || truth_pub_->raw().matched_subscriptions() > 0);
  }

  // The links graph_present() still misses, as "a publisher of /omni/wheel_command (the
  // controller), ...".
  std::string missing_links() const {
    std::string m;
    const auto add = [&m](const std::string& what) { m += (m.empty() ? "" : ", ") + what; };
    if (!teleop_.enabled && command_sub_->matched_publishers() == 0)
      add("a publisher of " + node_->resolve("wheel_command") + " (the controller or a bridge)");
    if (!teleop_.enabled && clock_pub_->raw().matched_subscriptions() < static_cast<size_t>(min_clock_readers_))
      add(std::to_string(min_clock_readers_) + " reader(s) of " + node_->resolve(clock_topic_) + " (the trajectory; " +
          std::to_string(clock_pub_->raw().matched_subscriptions()) + " matched)");
    if (measured_pub_->raw().matched_subscriptions() == 0 && truth_pub_->raw().matched_subscriptions() == 0)
      add("a reader of " + node_->resolve("measured_pose") + " or " + node_->resolve("ground_truth") + " (the observer)");
    return m.empty() ? std::string("nothing") : m;
  }

  void publish_step() {
    const double t = run_.time_of(k_);
    const auto stamp = wire::to_time(t);
    omni_msgs::msg::MeasuredPose pose;
    pose.stamp(stamp);
    pose.seq(static_cast<uint64_t>(k_));
    pose.q(wire::to_array(state_.q));
    omni_msgs::msg::GroundTruth truth;
    truth.stamp(stamp);
    truth.seq(static_cast<uint64_t>(k_));
    truth.q(wire::to_array(state_.q));
    truth.q_dot(wire::to_array(state_.q_dot));
    truth.disturbance(wire::to_array(sim::friction_acceleration(config_.torque.friction, state_.q_dot)));
    rosgraph_msgs::msg::Clock clock;
    clock.clock(stamp);
    // Order matters for nothing downstream (each component waits for what it needs), but
    // publishing the clock last lets a monitor see a complete step when it sees the tick.
    if (k_ >= run_.steps()) {
      // The end of the run, marked as such (MessageInfo::end_of_run): the components finish
      // on this marker only, never on a large seq.
      measured_pub_->publish_end_of_run(pose);
      truth_pub_->publish_end_of_run(truth);
      clock_pub_->publish_end_of_run(clock);
      node_->finished();
      return;
    }
    measured_pub_->publish(pose);
    truth_pub_->publish(truth);
    clock_pub_->publish(clock);
    published_at_ = std::chrono::steady_clock::now();
    if (realtime()) return;  // realtime never waits, so never retransmits
    const long waiting_for = k_;
    const uint64_t generation = ++generation_;
    if (waiting_step_ != k_) {
      waiting_step_ = k_;
      waiting_since_ = published_at_;
      waiting_noticed_ = false;
    }
    node_->post_after(time_.retransmit_delay(commanded_, retransmit_), [this, waiting_for, generation] {
      if (node_->active() && k_ == waiting_for && generation_ == generation && !node_->is_finished()) {
        const auto waited = std::chrono::steady_clock::now() - waiting_since_;
        if (!waiting_noticed_ && waited > kStillWaitingNotice) {  // a graph that waits says for what
          waiting_noticed_ = true;
          std::fprintf(stderr,
                       "%s: step %ld: still waiting after %.1f s for wheel_command %ld on %s (%zu publisher(s) matched: %s)\n",
                       node_->fully_qualified_name().c_str(), k_, std::chrono::duration<double>(waited).count(), k_,
                       node_->resolve("wheel_command").c_str(), command_sub_->matched_publishers(),
                       command_sub_->matched_publishers() == 0 ? "none: is a controller running?"
                                                                : "the controller has not answered this step");
        }
        ++retransmissions_;
        time_.repeated(commanded_);
        publish_step();
      }
    });
  }

  bool realtime() const { return timing_.mode == scenario::TimeMode::Realtime; }

  void run_periods() {
    time_.run_periods(period_start_, timing_.wall(run_.period()), [this](std::chrono::steady_clock::time_point end) {
      end_realtime_period(end);
      return true;
    });
  }

  // Realtime: the control period k has elapsed on the wall clock.
  void end_realtime_period(std::chrono::steady_clock::time_point end) {
    if (teleop_.enabled) {
      teleop_command(end);
    } else if (!command_for_period_) {
      deadlines_->missed();
      ++periods_without_command_;
    }
    if (!teleop_.enabled && periods_without_command_ >= timing_.watchdog_periods) {
      // Watchdog: the controller has gone quiet; stop the robot.
      if (!stopped_) std::fprintf(stderr, "%s: no wheel command for %ld periods: commanding zero\n",
                                  node_->fully_qualified_name().c_str(), periods_without_command_);
      stopped_ = true;
      held_torque_.setZero();
      held_rpm_.setZero();
    }
    stepper_->advance(state_, held_torque_, held_rpm_);
    command_for_period_ = false;
    ++k_;
    period_start_ = end;
    publish_step();
  }

  // Teleoperation: the command held over the period that starts now, from the newest Twist.
  void teleop_command(std::chrono::steady_clock::time_point now) {
    if (!twist_in_.fresh(now, timing_.wall(teleop_.timeout))) {
      if (!stopped_ && twist_in_.have()) ++teleop_stops_;
      stopped_ = true;
      held_torque_.setZero();
      held_rpm_.setZero();
      // The torque plant brakes actively (a velocity servo to zero), as a robot's drive does.
      if (config_.kind == sim::PlantKind::Torque)
        held_torque_ = sim::teleop_torque(*teleop_torque_plant_, state_, model::Vec3::Zero(), teleop_.gain);
      return;
    }
    stopped_ = false;
    held_torque_ = sim::teleop_torque(*teleop_torque_plant_, state_, twist_in_.twist(), teleop_.gain);
    held_rpm_ = sim::teleop_motor_rpm(*teleop_wheel_plant_, twist_in_.twist());
  }

  // Realtime: a wheel_command writer lost its liveliness (its process died or hung: no
  // assertion for the 0.1 s lease) or the last one left: stop the robot at once, without
  // waiting for the watchdog (which stays as the second line). The next fresh command, from
  // the same controller or a respawned one, resumes (on_command).
  void on_command_liveliness(const core::LivelinessChangedStatus& st) {
    command_writers_alive_ = st.alive_count;
    if (node_->is_finished()) return;
    if (runtime::TimeOwner::command_writer_lost(st, node_->fully_qualified_name(), liveliness_stops_ > 0)) {
      ++liveliness_stops_;
      stopped_ = true;
      held_torque_.setZero();
      held_rpm_.setZero();
    }
  }

  void fill_diagnostics(runtime::DiagnosticStatus& s) {
    runtime::add_guard(s, guard_);
    if (cmd_vel_sub_) runtime::add_malformed(s, node_->resolve("cmd_vel"), *cmd_vel_sub_);
    runtime::add_command_writers(s, commanders_, command_sub_->matched_publishers());
    runtime::add_value(s, "step", static_cast<uint64_t>(k_));
    if (deadlines_) {
      runtime::add_value(s, "deadline_misses", deadlines_->misses());
      runtime::add_value(s, "wheel_command dds_deadline_misses", command_sub_->deadline_misses());
      runtime::add_value(s, "wheel_command writers_alive", std::to_string(command_writers_alive_));
      runtime::add_value(s, "liveliness_stops", liveliness_stops_);
      runtime::add_value(s, "stopped", stopped_ ? "true" : "false");
      if (deadlines_->misses() > 0) runtime::raise_level(s, runtime::diagnostic_level::WARN, "deadlines missed");
      if (stopped_) runtime::raise_level(s, runtime::diagnostic_level::ERROR, "robot stopped: no live wheel command");
    }
  }

  // The plant's own clock and expectation for a command: its step k_ and the sim time of it
  // (realtime: plus the part of the period elapsed on the wall clock).
  runtime::Expectation command_expectation() const {
    runtime::Expectation e;
    e.expected = k_;
    e.now = run_.time_of(k_);
    if (realtime() && started_)
      e.now += std::chrono::duration<double>(std::chrono::steady_clock::now() - period_start_).count() * timing_.time_scale;
    e.window = runtime::seq_window(limits_.max_future, run_.control_rate);
    e.max_future = limits_.max_future;
    e.steps = run_.steps();  // a command never ends the run
    e.end_writer = ~0ULL;
    return e;
  }

  void on_command(const omni_msgs::msg::WheelCommand& cmd, const core::MessageInfo& info) {
    if (node_->is_finished()) return;
    if (teleop_.enabled) {
      ++commands_ignored_;  // teleoperated: the controller's commands do not drive the robot
      return;
    }
    // Only the launch's commanders drive the robot, the highest-priority one that holds it; a
    // stranger's command is counted and named, a preempted one counted.
    const int commander = commanders_.admit(info, cmd.seq(), guard_, node_->fully_qualified_name());
    if (commander < 0) return;
    // Non-finite, absurd, stale, out-of-order or future commands never reach the plant.
    const runtime::Expectation e = command_expectation();
    if (guard_.check(runtime::origin_of(info), cmd.seq(), wire::to_seconds(cmd.stamp()),
                     {{&cmd.torque(), limits_.max_torque, limits_.max_torque},
                      {&cmd.wheel_speed_rpm(), limits_.max_rpm, limits_.max_rpm}},
                     limits_.max_age, &e) != runtime::Verdict::Accept)
      return;
    if (!realtime() || static_cast<long>(cmd.seq()) <= k_) commanders_.drove(commander, cmd.seq(), node_->fully_qualified_name());
    if (realtime()) {
      // The command for the current period latches until its end; a late one (for an
      // earlier period) still becomes the held command, but the period counts as missed.
      if (node_->is_finished() || static_cast<long>(cmd.seq()) > k_) return;
      if (static_cast<long>(cmd.seq()) == k_) {
        deadlines_->arrived(k_, std::chrono::steady_clock::now());
        command_for_period_ = true;
      }
      held_torque_ = wire::to_vec(cmd.torque());
      held_rpm_ = wire::to_vec(cmd.wheel_speed_rpm());
      periods_without_command_ = 0;
      if (stopped_)
        std::fprintf(stderr, "%s: wheel_command again (seq %llu): resuming\n", node_->fully_qualified_name().c_str(),
                     static_cast<unsigned long long>(cmd.seq()));
      stopped_ = false;
      return;
    }
    lockstep_command(cmd);
  }

  // Lockstep: the command of step k advances the plant one control period.
  void lockstep_command(const omni_msgs::msg::WheelCommand& cmd) {
    if (node_->is_finished() || static_cast<long>(cmd.seq()) != k_) return;  // old or ahead
    if (!node_->active()) {
      pending_ = cmd;
      return;
    }
    pending_.reset();
    commanded_ = true;
    stepper_->advance(state_, wire::to_vec(cmd.torque()), wire::to_vec(cmd.wheel_speed_rpm()));
    ++k_;
    if (max_speed_ > 0.0) {
      // Paced lockstep: step k+1 no sooner than period / max_speed after step k.
      const auto earliest =
          published_at_ + std::chrono::nanoseconds(static_cast<int64_t>(run_.period() / max_speed_ * 1e9));
      if (std::chrono::steady_clock::now() < earliest) {
        const long step = k_;
        node_->post_at(earliest, [this, step] {
          if (node_->active() && k_ == step && !node_->is_finished()) publish_step();
        });
        return;
      }
    }
    publish_step();
  }

  core::Node* node_ = nullptr;
  std::string clock_topic_;
  // Readers of the clock to wait for before step 0: the trajectory, plus any monitor or
  // recorder that must see the run from its first message (it subscribes to the clock
  // last, once its other subscriptions are matched).
  int min_clock_readers_ = 1;
  double max_speed_ = 0.0;  // lockstep.max_speed; 0: as fast as the graph answers
  sim::RunParams run_;
  sim::PlantConfig config_;
  std::optional<sim::PlantStepper> stepper_;
  sim::PlantState state_;
  long k_ = 0;
  bool started_ = false;
  runtime::TimeOwner time_;
  uint64_t generation_ = 0;  // of the lockstep step waiting for its command (retransmission)
  // Lockstep: the step whose command is awaited, since when, and whether that was reported.
  static constexpr std::chrono::seconds kStillWaitingNotice{5};
  long waiting_step_ = -1;
  std::chrono::steady_clock::time_point waiting_since_{};
  bool waiting_noticed_ = false;
  uint64_t retransmissions_ = 0;
  std::chrono::microseconds retransmit_{200000};
  bool commanded_ = false;  // a lockstep command was applied
  std::optional<omni_msgs::msg::WheelCommand> pending_;
  // Realtime mode.
  scenario::TimingParams timing_;
  std::optional<runtime::DeadlineMonitor> deadlines_;
  std::chrono::steady_clock::time_point period_start_, published_at_;
  bool command_for_period_ = false;
  long periods_without_command_ = 0;
  bool stopped_ = false;
  model::Vec3 held_torque_ = model::Vec3::Zero(), held_rpm_ = model::Vec3::Zero();
  scenario::InputLimits limits_;
  runtime::InputGuard guard_{"wheel_command"};
  runtime::CommandWriters commanders_{std::vector<runtime::Commander>{}};  // load_commanders
  int command_writers_alive_ = 0;
  uint64_t liveliness_stops_ = 0;
  runtime::DiagnosticsPublisher diagnostics_;
  // Teleoperation.
  TeleopConfig teleop_;
  std::optional<sim::TorquePlant> teleop_torque_plant_;
  std::optional<sim::WheelSpeedPlant> teleop_wheel_plant_;
  runtime::TwistInput twist_in_;
  uint64_t commands_ignored_ = 0, teleop_stops_ = 0;
  std::shared_ptr<core::Subscription<geometry_msgs::msg::Twist>> cmd_vel_sub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::MeasuredPose>> measured_pub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::GroundTruth>> truth_pub_;
  std::shared_ptr<core::LifecyclePublisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::WheelCommand>> command_sub_;
};

void validate(const params::ParameterSet& p) { load_config(p); }

// Teleoperated, the plant follows cmd_vel (from outside the launch: a teleop node), and
// wheel_command is not needed.
core::ComponentTopics topics(const params::ParameterSet& p) {
  const bool teleop = load_teleop(p, scenario::load_timing(p)).enabled;
  const std::string clock = p.get_string("clock_topic", {}, runtime::kDefaultClockTopic);
  return {teleop ? std::vector<std::string>{} : std::vector<std::string>{"wheel_command"},
          {"measured_pose", "ground_truth", clock}};
}

}  // namespace

OMNI_REGISTER_COMPONENT(PlantSimulator, "plant", "plant",
                        "plant simulator (lockstep time owner): wheel_command -> measured_pose, ground_truth, /clock",
                        validate);
OMNI_REGISTER_COMPONENT_TOPICS("plant", topics);

}  // namespace omni::components
