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
#include <chrono>
#include <cstdio>
#include <optional>

#include "omni/bringup/direct_runner.hpp"
#include "omni/bringup/lockstep.hpp"
#include "omni/bringup/timing.hpp"
#include "omni/bringup/validation.hpp"
#include "omni/bringup/wire.hpp"
#include "omni/core/component.hpp"

namespace omni::components {
namespace {

using params::Range;

class PlantSimulator final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    run_ = bringup::load_run(node.params());
    config_ = bringup::load_plant(node.params(), run_);
    retransmit_ = std::chrono::microseconds(static_cast<long>(
        1000.0 * node.params().get_double("lockstep.retransmit_ms", Range::open_closed(0.0, 600000.0),
                                          bringup::kDefaultRetransmitMs)));
    clock_topic_ = node.params().get_string("clock_topic", {}, bringup::kDefaultClockTopic);
    min_clock_readers_ = node.params().get_int("lockstep.min_clock_subscribers", Range::closed(1, 1000), 1);
    max_speed_ = node.params().get_double("lockstep.max_speed", Range::closed(0.0, 1e6), 0.0);
    timing_ = bringup::load_timing(node.params());
    limits_ = bringup::load_limits(node.params());
    guard_ = bringup::InputGuard(node.resolve("wheel_command"));
    if (timing_.mode == bringup::TimeMode::Realtime)
      deadlines_.emplace(node.fully_qualified_name() + " wheel_command", timing_.wall(run_.period()).count() * 1e-9);
    node.params().check_all_used();
    trajectory::TrajectoryParams traj;
    if (config_.initial == bringup::InitialState::OnReference) {
      // The paper starts on the reference: read the trajectory's own section.
      const params::ParameterSet tp = node.options().sibling_params("trajectory");
      traj = bringup::load_trajectory(tp);
    }
    stepper_.emplace(config_, run_);
    state_ = bringup::initial_state(config_, traj);
    measured_pub_ = node.create_publisher<omni_msgs::msg::MeasuredPose>("measured_pose");
    truth_pub_ = node.create_publisher<omni_msgs::msg::GroundTruth>("ground_truth");
    clock_pub_ = node.create_publisher<rosgraph_msgs::msg::Clock>(clock_topic_);
    command_sub_ = node.create_subscription<omni_msgs::msg::WheelCommand>(
        "wheel_command", [this](const omni_msgs::msg::WheelCommand& c) { on_command(c); });
  }

  void on_shutdown() override {
    if (deadlines_) std::fprintf(stderr, "%s\n", deadlines_->summary().c_str());
    if (guard_.dropped() > 0) std::fprintf(stderr, "%s input %s\n", node_->fully_qualified_name().c_str(), guard_.summary().c_str());
  }

  void on_activate() override {
    if (!started_) {
      startup_deadline_ = std::chrono::steady_clock::now() + bringup::kStartupMatchTimeout;
      wait_for_graph();
    } else if (realtime()) {
      // Resume on the wall clock from where we paused.
      period_start_ = std::chrono::steady_clock::now();
      schedule_period_end();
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
    return command_sub_->matched_publishers() > 0 &&
           clock_pub_->raw().matched_subscriptions() >= static_cast<size_t>(min_clock_readers_) &&
           (measured_pub_->raw().matched_subscriptions() > 0 || truth_pub_->raw().matched_subscriptions() > 0);
  }

  void wait_for_graph() {
    if (!node_->active()) return;
    if (graph_present() || std::chrono::steady_clock::now() > startup_deadline_) {
      started_ = true;
      period_start_ = std::chrono::steady_clock::now();
      publish_step();
      if (realtime()) schedule_period_end();
      return;
    }
    node_->post_after(std::chrono::milliseconds(5), [this] { wait_for_graph(); });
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
    measured_pub_->publish(pose);
    truth_pub_->publish(truth);
    clock_pub_->publish(clock);
    if (k_ >= run_.steps()) {
      node_->finished();
      return;
    }
    published_at_ = std::chrono::steady_clock::now();
    if (realtime()) return;  // realtime never waits, so never retransmits
    const long waiting_for = k_;
    const uint64_t generation = ++generation_;
    node_->post_after(retransmit_, [this, waiting_for, generation] {
      if (node_->active() && k_ == waiting_for && generation_ == generation && !node_->is_finished()) {
        ++retransmissions_;
        publish_step();
      }
    });
  }

  bool realtime() const { return timing_.mode == bringup::TimeMode::Realtime; }

  void schedule_period_end() {
    const auto end = period_start_ + timing_.wall(run_.period());
    const uint64_t generation = ++generation_;
    node_->post_at(end, [this, end, generation] {
      if (generation != generation_ || !node_->active() || node_->is_finished()) return;
      end_realtime_period(end);
    });
  }

  // Realtime: the control period k has elapsed on the wall clock.
  void end_realtime_period(std::chrono::steady_clock::time_point end) {
    if (!command_for_period_) {
      deadlines_->missed();
      ++periods_without_command_;
    }
    if (periods_without_command_ >= timing_.watchdog_periods) {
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
    if (!node_->is_finished()) schedule_period_end();
  }

  void on_command(const omni_msgs::msg::WheelCommand& cmd) {
    if (node_->is_finished()) return;
    // Non-finite, absurd, stale or out-of-order commands never reach the plant.
    if (guard_.check(cmd.seq(), wire::to_seconds(cmd.stamp()),
                     {{&cmd.torque(), limits_.max_torque, limits_.max_torque},
                      {&cmd.wheel_speed_rpm(), limits_.max_rpm, limits_.max_rpm}},
                     limits_.max_age) != bringup::Verdict::Accept)
      return;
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
  bringup::RunParams run_;
  bringup::PlantConfig config_;
  std::optional<bringup::PlantStepper> stepper_;
  sim::PlantState state_;
  long k_ = 0;
  bool started_ = false;
  uint64_t generation_ = 0;
  uint64_t retransmissions_ = 0;
  std::chrono::microseconds retransmit_{200000};
  std::chrono::steady_clock::time_point startup_deadline_;
  std::optional<omni_msgs::msg::WheelCommand> pending_;
  // Realtime mode.
  bringup::TimingParams timing_;
  std::optional<bringup::DeadlineMonitor> deadlines_;
  std::chrono::steady_clock::time_point period_start_, published_at_;
  bool command_for_period_ = false;
  long periods_without_command_ = 0;
  bool stopped_ = false;
  model::Vec3 held_torque_ = model::Vec3::Zero(), held_rpm_ = model::Vec3::Zero();
  bringup::InputLimits limits_;
  bringup::InputGuard guard_{"wheel_command"};
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::MeasuredPose>> measured_pub_;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::GroundTruth>> truth_pub_;
  std::shared_ptr<core::LifecyclePublisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::WheelCommand>> command_sub_;
};

void validate(const params::ParameterSet& p) {
  p.get_string("clock_topic", {}, bringup::kDefaultClockTopic);
  p.get_int("lockstep.min_clock_subscribers", Range::closed(1, 1000), 1);
  p.get_double("lockstep.max_speed", Range::closed(0.0, 1e6), 0.0);
  bringup::load_timing(p);
  bringup::load_limits(p);
  const auto run = bringup::load_run(p);
  bringup::load_plant(p, run);
  p.get_double("lockstep.retransmit_ms", Range::open_closed(0.0, 600000.0), bringup::kDefaultRetransmitMs);
  p.check_all_used();
}

}  // namespace

OMNI_REGISTER_COMPONENT(PlantSimulator, "plant", "plant",
                        "plant simulator (lockstep time owner): wheel_command -> measured_pose, ground_truth, /clock",
                        validate);

}  // namespace omni::components
