// Hardware bridge component ("robot_bridge"): the plant simulator's place in the graph,
// taken by a real robot behind a HardwareInterface (hardware_interface.hpp).
//
// Realtime only (wall clock, scaled by time_scale): every control period it reads the
// hardware and publishes /<ns>/measured_pose (phi unwrapped: a jump of more than pi between
// samples is a wrap of 2 pi) and the clock, with the same seq/stamp contract as the
// simulator, so the trajectory, observer and controller cannot tell the difference. Each
// /<ns>/wheel_command is written to the hardware as it arrives.
//
// Safety: no fresh wheel command for command_timeout_periods (default 1.5) -> zero;
// /<ns>/estop -> zero at once and a latched fault; /<ns>/reset_fault (or deactivate and
// activate) clears it; deactivation (and SIGINT/SIGTERM through the container) -> zero.
// A period whose sample is missing or bad publishes no pose (counted), never a guess.
// /<ns>/hardware_status (omni_msgs/msg/HardwareStatus) carries the latched fault and the
// counters every control period and at once when a fault latches or clears; the
// controller folds it into /<ns>/controller_status.
//
// Move-to-start (move_to_start.enabled): once the graph is up, and before step 0 (so before
// the trajectory's clock starts), the bridge drives the robot itself from its odometry pose
// onto the reference's start q_d(0) along a minimum-jerk path at low speed, closing the
// loop on odometry (move_to_start.hpp); step 0 is published only when the robot is within
// tolerance. The graph frame is then the odometry frame (initial_pose: odometry). A fault
// meanwhile (estop, bumper, obstacle, communication) stops the robot as always; the move
// is planned again from where the robot stands once the fault is reset.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>

#include "omni/runtime/lockstep.hpp"
#include "omni/runtime/time_owner.hpp"
#include "omni/runtime/watchdog.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/runtime/deadline.hpp"
#include "omni/runtime/input_guard.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/runtime/diagnostics.hpp"
#include "omni/runtime/wire.hpp"
#include "omni/core/component.hpp"
#include "omni/core/messages.hpp"
#include "omni/hardware/hardware_interface.hpp"
#include "omni/hardware/move_to_start.hpp"
#include "omni/hardware/robotino_kinematics.hpp"
#include "omni/hardware/robotino_rest.hpp"
#include "omni/trajectory/trajectory.hpp"

namespace omni::components {
namespace {

using params::Range;

struct BridgeConfig {
  std::string type = "robotino_rest";  // robotino_rest | mock
  hardware::RobotinoRestConfig rest;
  double command_timeout_periods = 1.5;
  double stale_warn_fraction = 0.25;  // /diagnostics WARN while more of the last second's reads were stale
  bool start_on_reference = true;
  hardware::MoveToStartParams move;
  std::string clock_topic = runtime::kDefaultClockTopic;
};

BridgeConfig load_bridge(const params::ParameterSet& p, const sim::RunParams& run,
                         const scenario::TimingParams& timing) {
  if (timing.mode != scenario::TimeMode::Realtime)
    throw params::ConfigError(p.origin("time_mode"), "time_mode",
                              "the hardware bridge runs on the wall clock: set time_mode: realtime");
  BridgeConfig c;
  c.type = p.get_string("type", {"robotino_rest", "mock"}, "robotino_rest");
  auto& r = c.rest;
  r.address = p.get_string("robotino.address", {}, r.address);
  r.port = p.get_int("robotino.port", Range::closed(1, 65535), r.port);
  r.resend_rate = p.get_double("robotino.resend_rate", Range::closed(5.1, 1000.0), r.resend_rate);
  r.poll_rate = p.get_double("robotino.poll_rate", Range::closed(0.1, 1000.0), r.poll_rate);
  r.connect_timeout_ms = p.get_double("robotino.connect_timeout_ms", Range::closed(1.0, 10000.0), r.connect_timeout_ms);
  r.request_timeout_ms = p.get_double("robotino.request_timeout_ms", Range::closed(1.0, 10000.0), r.request_timeout_ms);
  r.request_timeout_max_ms = p.get_double("robotino.request_timeout_max_ms", Range::closed(r.request_timeout_ms, 60000.0),
                                          std::max(r.request_timeout_ms, r.request_timeout_max_ms));
  r.min_pose_age = p.get_double("robotino.min_pose_age", Range::closed(0.0, 10.0), r.min_pose_age);
  r.max_pose_age = p.get_double("robotino.max_pose_age", Range::closed(r.min_pose_age, 10.0),
                                std::max(r.min_pose_age, r.max_pose_age));
  r.backoff_min_ms = p.get_double("robotino.backoff_min_ms", Range::closed(1.0, 10000.0), r.backoff_min_ms);
  r.backoff_max_ms = p.get_double("robotino.backoff_max_ms", Range::closed(r.backoff_min_ms, 60000.0),
                                  std::max(r.backoff_min_ms, r.backoff_max_ms));
  r.max_consecutive_failures = p.get_int("robotino.max_consecutive_failures", Range::closed(1, 1000), r.max_consecutive_failures);
  r.link_loss_ms = p.get_double("robotino.link_loss_ms", Range::closed(0.0, 60000.0), r.link_loss_ms);
  r.endpoint_loss_ms = p.get_double("robotino.endpoint_loss_ms", Range::closed(r.link_loss_ms, 600000.0),
                                    std::max(r.link_loss_ms, r.endpoint_loss_ms));
  r.use_bumper = p.get_bool("robotino.use_bumper", r.use_bumper);
  r.use_distance_sensors = p.get_bool("robotino.use_distance_sensors", r.use_distance_sensors);
  r.min_distance = p.get_double("robotino.min_distance", Range::closed(0.0, 2.0), r.min_distance);
  r.kinematics.robot = scenario::load_robot(p);
  r.kinematics.gear_ratio = p.get_double("robotino.gear_ratio", Range::open_closed(0.0, 1000.0), r.kinematics.gear_ratio);
  r.kinematics.max_motor_rpm = p.get_double("robotino.max_motor_rpm", Range::open_closed(0.0, 100000.0), r.kinematics.max_motor_rpm);
  r.limits.max_linear_speed = p.get_double("limits.max_linear_speed", Range::open_closed(0.0, 5.0), r.limits.max_linear_speed);
  r.limits.max_angular_speed = p.get_double("limits.max_angular_speed", Range::open_closed(0.0, 20.0), r.limits.max_angular_speed);
  r.limits.max_linear_accel = p.get_double("limits.max_linear_accel", Range::open_closed(0.0, 50.0), r.limits.max_linear_accel);
  r.limits.max_angular_accel = p.get_double("limits.max_angular_accel", Range::open_closed(0.0, 200.0), r.limits.max_angular_accel);
  c.command_timeout_periods = p.get_double("command_timeout_periods", Range::closed(0.5, 100.0), 1.5);
  c.stale_warn_fraction = p.get_double("stale_warn_fraction", Range::closed(0.0, 1.0), c.stale_warn_fraction);
  auto& m = c.move;
  m.enabled = p.get_bool("move_to_start.enabled", false);
  m.max_speed = p.get_double("move_to_start.max_speed", Range::open_closed(0.0, r.limits.max_linear_speed), m.max_speed);
  m.max_rate = p.get_double("move_to_start.max_rate", Range::open_closed(0.0, r.limits.max_angular_speed), m.max_rate);
  m.max_accel = p.get_double("move_to_start.max_accel", Range::open_closed(0.0, r.limits.max_linear_accel), m.max_accel);
  m.max_angular_accel = p.get_double("move_to_start.max_angular_accel",
                                     Range::open_closed(0.0, r.limits.max_angular_accel), m.max_angular_accel);
  m.gain = p.get_double("move_to_start.gain", Range::open_closed(0.0, 20.0), m.gain);
  m.tolerance = p.get_double("move_to_start.tolerance", Range::open_closed(0.0, 1.0), m.tolerance);
  m.angle_tolerance = p.get_double("move_to_start.angle_tolerance", Range::open_closed(0.0, 1.0), m.angle_tolerance);
  m.timeout = p.get_double("move_to_start.timeout", Range::open_closed(0.0, 3600.0), m.timeout);
  // Moving onto the reference means the reference is in the odometry frame.
  const std::string initial = p.get_string("initial_pose", {"on_reference", "odometry"}, m.enabled ? "odometry" : "on_reference");
  if (m.enabled && initial == "on_reference")
    throw params::ConfigError(p.origin("initial_pose"), "initial_pose",
                              "move_to_start drives the robot onto the reference in the odometry frame: "
                              "initial_pose must be odometry (or unset) when move_to_start.enabled is true");
  c.start_on_reference = initial == "on_reference";
  c.clock_topic = p.get_string("clock_topic", {}, runtime::kDefaultClockTopic);
  r.time_scale = timing.time_scale;
  r.command_timeout = c.command_timeout_periods * run.period();
  return c;
}

class HardwareBridge final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    run_ = scenario::load_run(node.params());
    timing_ = scenario::load_timing(node.params());
    config_ = load_bridge(node.params(), run_, timing_);
    limits_ = scenario::load_limits(node.params());
    guard_ = runtime::InputGuard(node.resolve("wheel_command"));
    commanders_ = runtime::load_commanders(node.params(), run_, timing_);
    node.params().check_all_used();
    if (config_.start_on_reference || config_.move.enabled) {
      const auto traj = scenario::load_trajectory(node.options().sibling_params("trajectory"));
      reference_start_ = trajectory::evaluate(traj, 0.0).q;
    }
    if (config_.type == "mock") {
      const auto kin = config_.rest.kinematics;
      hardware_ = std::make_unique<hardware::MockHardware>(
          [kin](const hardware::Vec3& rpm) { return hardware::rpm_to_robot_velocity(kin, rpm, 0.0); });
    } else {
      hardware_ = std::make_unique<hardware::RobotinoRest>(config_.rest);
    }
    deadlines_.emplace(node.fully_qualified_name() + " wheel_command", timing_.wall(run_.period()).count() * 1e-9);
    pose_pub_ = node.create_publisher<omni_msgs::msg::MeasuredPose>("measured_pose");
    status_pub_ = node.create_publisher<omni_msgs::msg::HardwareStatus>("hardware_status");
    clock_pub_ = node.create_publisher<rosgraph_msgs::msg::Clock>(config_.clock_topic);
    // DDS DEADLINE and LIVELINESS on wheel_command, as the simulator in realtime mode: the
    // reader requests the controller's 0.1 s lease, so a killed or hung controller is noticed
    // 0.1 s after its last assertion and the robot is stopped at once; the command watchdog
    // stays as the second line.
    core::SubscriptionEvents command_events;
    command_events.liveliness_changed = [this](const core::LivelinessChangedStatus& st) { on_command_liveliness(st); };
    command_sub_ = node.create_subscription<omni_msgs::msg::WheelCommand>(
        "wheel_command",
        [this](const omni_msgs::msg::WheelCommand& c, const core::MessageInfo& info) { on_command(c, info); },
        core::realtime_qos(runtime::input_deadline(timing_, run_.period()), core::kCommandLivelinessLease), command_events);
    guard_.count_malformed_of(command_sub_->malformed_counter());
    time_.configure(node, [this] { return graph_present(); });
    watchdog_.configure(node, timing_.wall(0.25 * run_.period()),
                        timing_.wall(config_.command_timeout_periods * run_.period()),
                        [this] { return have_command_ && !watchdog_tripped_ && hardware_active_; },
                        [this] { on_commands_stale(); });
    estop_sub_ = node.create_subscription<omni_msgs::msg::Trigger>("estop", [this](const omni_msgs::msg::Trigger&) {
      std::fprintf(stderr, "%s: emergency stop\n", node_->fully_qualified_name().c_str());
      ++estops_;
      hardware_->raise_fault(hardware::Fault::EmergencyStop);
      publish_status();
    });
    reset_sub_ = node.create_subscription<omni_msgs::msg::Trigger>("reset_fault", [this](const omni_msgs::msg::Trigger&) {
      std::fprintf(stderr, "%s: reset_fault\n", node_->fully_qualified_name().c_str());
      hardware_->reset_fault();
      publish_status();
    });
    diagnostics_.configure(node, [this](runtime::DiagnosticStatus& s) { fill_diagnostics(s); });
  }

  void on_activate() override {
    diagnostics_.start();  // also while the robot is not reachable yet
    std::string error;
    if (!hardware_->activate(&error)) {
      // Not reachable (yet): say so and try again; nothing is published meanwhile.
      if (activation_failures_++ % 10 == 0)
        std::fprintf(stderr, "%s: %s (retrying)\n", node_->fully_qualified_name().c_str(), error.c_str());
      node_->post_after(std::chrono::milliseconds(500), [this] {
        if (node_->active() && !node_->is_finished()) on_activate();
      });
      return;
    }
    hardware_active_ = true;
    if (!clock_started_) {
      clock_started_ = true;
      clock_origin_ = std::chrono::steady_clock::now();
    }
    watchdog_tripped_ = false;
    if (!started_) {
      if (phase_ == Phase::MovingToStart) {
        begin_move_to_start();  // interrupted by a deactivation: plan again from here
      } else {
        time_.wait_for_graph(runtime::kRealtimeStartSettle, [this] {
          if (config_.move.enabled && phase_ == Phase::WaitingForGraph) begin_move_to_start();
          else start_run();
        });
      }
    } else {
      period_start_ = std::chrono::steady_clock::now();
      run_periods();
    }
    watchdog_.start();
    status_tick(++status_generation_);
  }

  void on_deactivate() override {
    ++generation_;
    time_.cancel();
    ++status_generation_;
    if (hardware_active_) hardware_->deactivate();  // zero velocity before returning
    hardware_active_ = false;
  }

  void on_shutdown() override {
    diagnostics_.shutdown();
    if (hardware_active_) hardware_->deactivate();
    hardware_active_ = false;
    const std::string fqn = node_ ? node_->fully_qualified_name() : "hardware";
    if (deadlines_) std::fprintf(stderr, "%s\n", deadlines_->summary().c_str());
    if (move_.moves > 0) std::fprintf(stderr, "%s move_to_start: %s\n", fqn.c_str(), move_.summary.c_str());
    if (hardware_)
      std::fprintf(stderr,
                   "%s hardware: %s; %llu periods without a pose, %llu with the newest one once more, %llu estops, "
                   "%llu watchdog stops, %llu unusable commands\n",
                   fqn.c_str(), hardware_->status().summary().c_str(), (unsigned long long)skipped_,
                   (unsigned long long)repeated_,
                   (unsigned long long)estops_, (unsigned long long)watchdog_stops_, (unsigned long long)bad_commands_);
    if (guard_.dropped() > 0) std::fprintf(stderr, "%s input %s\n", fqn.c_str(), guard_.summary().c_str());
    if (commanders_.commanders() > 1) std::fprintf(stderr, "%s %s\n", fqn.c_str(), commanders_.summary().c_str());
  }

 private:
  bool graph_present() const {
    return command_sub_->matched_publishers() > 0 && clock_pub_->raw().matched_subscriptions() > 0 &&
           pose_pub_->raw().matched_subscriptions() > 0;
  }

  // Step 0: the trajectory's clock starts here.
  void start_run() {
    started_ = true;
    phase_ = Phase::Running;
    run_offset_ = hardware_time();
    period_start_ = std::chrono::steady_clock::now();
    publish_step();
    publish_status();
    run_periods();
  }

  // Robot seconds since the first activation (monotonic across the move and the run).
  double hardware_time() const {
    if (!clock_started_) return 0.0;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_origin_).count() * timing_.time_scale;
  }

  // ---------------------------------------------------------------- move-to-start
  void begin_move_to_start() {
    phase_ = Phase::MovingToStart;
    move_.planned = false;
    move_.paused = false;
    publish_status();
    const uint64_t generation = ++generation_;
    move_tick(generation);
  }

  void write_robot_velocity(const hardware::Vec3& robot_velocity, double phi) {
    hardware::HardwareCommand c;
    c.wheel_speed_rpm = hardware::robot_velocity_to_rpm(config_.rest.kinematics, robot_velocity, phi);
    hardware_->write(c);
  }

  // One step of the move, every 50 ms of robot time, on the executor.
  void move_tick(uint64_t generation) {
    if (generation != generation_ || !node_->active() || node_->is_finished() || !hardware_active_) return;
    const auto fqn = node_->fully_qualified_name();
    const double now = hardware_time();
    const hardware::PoseSample sample = hardware_->read(now);
    note_read(sample.valid);
    if (sample.valid) {
      last_pose_ = to_graph_frame(sample.q);
      last_age_ = sample.age;
      move_.have_pose = true;
    }
    const auto fault = hardware_->status().fault;
    const auto again = [this, generation] {
      node_->post_after(timing_.wall(kMoveTick), [this, generation] { move_tick(generation); });
    };
    if (fault != hardware::Fault::None) {
      // Stopped by the latch (the hardware sends zero); plan again once it is reset.
      if (!move_.paused)
        std::fprintf(stderr, "%s: move_to_start: paused by fault %s (reset_fault resumes)\n", fqn.c_str(),
                     hardware::fault_name(fault));
      move_.paused = true;
      move_.planned = false;
      again();
      return;
    }
    if (!move_.have_pose) {
      again();
      return;
    }
    if (!move_.planned) {
      move_.plan = hardware::MoveToStart(config_.move, last_pose_, reference_start_);
      move_.t0 = now;
      move_.planned = true;
      move_.paused = false;
      if (move_.moves++ == 0) {
        move_.start_pose = last_pose_;
        move_.first_t0 = now;
      }
      const hardware::Vec3 d = reference_start_ - last_pose_;
      std::fprintf(stderr,
                   "%s: move_to_start: from (%.3f, %.3f, %.3f) to the reference start (%.3f, %.3f, %.3f): %.3f m, "
                   "%.3f rad, planned %.2f s (limits %.3g m/s, %.3g rad/s)\n",
                   fqn.c_str(), last_pose_(0), last_pose_(1), last_pose_(2), reference_start_(0), reference_start_(1),
                   reference_start_(2), std::hypot(d(0), d(1)), std::abs(d(2)), move_.plan.duration(),
                   config_.move.max_speed, config_.move.max_rate);
    }
    const double t = now - move_.t0;
    move_.error = last_pose_ - reference_start_;
    if (sample.valid && t >= move_.plan.duration() && move_.plan.arrived(last_pose_)) {
      write_robot_velocity(hardware::Vec3::Zero(), last_pose_(2));  // hold still for step 0
      char buf[512];
      const hardware::Vec3 d = reference_start_ - move_.start_pose;
      std::snprintf(buf, sizeof buf,
                    "arrived in %.2f s robot time (%.3f m, %.3f rad from (%.3f, %.3f, %.3f)); max commanded %.4f m/s, "
                    "%.4f rad/s (limits %.3g, %.3g); final error %.1f mm, %.4f rad; steady clock %.6f",
                    now - move_.first_t0, std::hypot(d(0), d(1)), std::abs(d(2)), move_.start_pose(0),
                    move_.start_pose(1), move_.start_pose(2), move_.max_speed, move_.max_rate, config_.move.max_speed,
                    config_.move.max_rate, 1e3 * std::hypot(move_.error(0), move_.error(1)), std::abs(move_.error(2)),
                    std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
      move_.summary = buf;
      std::fprintf(stderr, "%s: move_to_start: %s\n", fqn.c_str(), buf);
      pose_from_move_ = true;
      start_run();
      return;
    }
    if (t > config_.move.timeout) {
      std::fprintf(stderr, "%s: move_to_start: not within tolerance after %.3g s (error %.1f mm, %.4f rad): stopping\n",
                   fqn.c_str(), config_.move.timeout, 1e3 * std::hypot(move_.error(0), move_.error(1)),
                   std::abs(move_.error(2)));
      hardware_->raise_fault(hardware::Fault::MoveToStart);
      publish_status();
      again();
      return;
    }
    if (sample.valid) {
      const hardware::Vec3 v = model::rotate(-last_pose_(2), move_.plan.command(t, last_pose_));  // robot frame
      move_.max_speed = std::max(move_.max_speed, std::hypot(v(0), v(1)));
      move_.max_rate = std::max(move_.max_rate, std::abs(v(2)));
      write_robot_velocity(v, last_pose_(2));
    }
    again();
  }

  // ---------------------------------------------------------------- /diagnostics
  // The reads of the last second of wall clock (the control periods and the move's ticks).
  void note_read(bool valid) {
    const auto now = std::chrono::steady_clock::now();
    reads_.push_back({now, !valid});
    while (!reads_.empty() && now - reads_.front().first > std::chrono::seconds(1)) reads_.pop_front();
  }

  // ERROR while the link is down or a fault is latched; WARN while more than
  // stale_warn_fraction of the last second's reads found no usable pose.
  void fill_diagnostics(runtime::DiagnosticStatus& s) {
    // Its command input as the plant's: the guard's counts per reason, the command writers
    // (ERROR when a foreign writer spoke, WARN for more than one), and the events.
    runtime::add_guard(s, guard_);
    runtime::add_command_writers(s, commanders_, command_sub_->matched_publishers());
    runtime::add_malformed(s, node_->resolve("estop"), *estop_sub_);
    runtime::add_malformed(s, node_->resolve("reset_fault"), *reset_sub_);
    if (!hardware_) return;
    const hardware::HardwareStatus h = hardware_->status();
    const auto now = std::chrono::steady_clock::now();
    uint64_t recent = 0, stale = 0;
    for (const auto& r : reads_)
      if (now - r.first <= std::chrono::seconds(1)) {
        ++recent;
        stale += r.second;
      }
    const double fraction = recent ? static_cast<double>(stale) / recent : 0.0;
    char buf[32];
    const auto num = [&buf](double v, const char* fmt) {
      std::snprintf(buf, sizeof buf, fmt, v);
      return std::string(buf);
    };
    runtime::add_value(s, "fault", hardware::fault_name(h.fault));
    runtime::add_value(s, "phase", static_cast<uint64_t>(phase_));
    runtime::add_value(s, "link_down", h.link_down ? "true" : "false");
    runtime::add_value(s, "round_trip_ms", num(h.round_trip_ms, "%.2f"));
    runtime::add_value(s, "round_trip_dev_ms", num(h.round_trip_dev_ms, "%.2f"));
    runtime::add_value(s, "request_timeout_ms", num(h.request_timeout_ms, "%.1f"));
    runtime::add_value(s, "pose_age_limit_ms", num(1e3 * h.pose_age_limit, "%.1f"));
    runtime::add_value(s, "stale_fraction_1s", num(fraction, "%.3f"));
    runtime::add_value(s, "reads_ok", h.reads_ok);
    runtime::add_value(s, "stale_reads", h.stale_reads);
    runtime::add_value(s, "too_old", h.too_old);
    runtime::add_value(s, "timeouts", h.timeouts);
    runtime::add_value(s, "connection_errors", h.connection_errors);
    runtime::add_value(s, "http_errors", h.http_errors);
    runtime::add_value(s, "malformed", h.malformed + h.non_finite);
    runtime::add_value(s, "periods_without_pose", skipped_);
    runtime::add_value(s, "periods_with_pose_repeated", repeated_);
    if (recent > 0 && fraction > config_.stale_warn_fraction)
      runtime::raise_level(s, runtime::diagnostic_level::WARN,
                           num(100.0 * fraction, "%.0f") + " % of the last second's reads were stale");
    if (h.link_down) runtime::raise_level(s, runtime::diagnostic_level::ERROR, "link down: the robot does not answer");
    if (h.fault != hardware::Fault::None)
      runtime::raise_level(s, runtime::diagnostic_level::ERROR, std::string("fault ") + hardware::fault_name(h.fault) +
                                                                   " latched: robot stopped until reset_fault");
  }

  // ---------------------------------------------------------------- /<ns>/hardware_status
  void status_tick(uint64_t generation) {
    if (generation != status_generation_ || !node_->active() || node_->is_finished()) return;
    publish_status();
    node_->post_after(timing_.wall(run_.period()), [this, generation] { status_tick(generation); });
  }

  void publish_status() {
    if (!hardware_ || !node_->active()) return;
    const hardware::HardwareStatus h = hardware_->status();
    const auto u32 = [](uint64_t v) { return static_cast<uint32_t>(std::min<uint64_t>(v, 0xFFFFFFFFu)); };
    omni_msgs::msg::HardwareStatus m;
    m.stamp(wire::to_time(started_ ? run_.time_of(k_) : 0.0));
    m.seq(status_seq_++);
    m.fault(static_cast<uint8_t>(h.fault));
    m.phase(static_cast<uint8_t>(phase_));
    m.watchdog_stop(watchdog_tripped_);
    m.timeouts(u32(h.timeouts));
    m.http_errors(u32(h.http_errors));
    m.connection_errors(u32(h.connection_errors));
    m.malformed(u32(h.malformed));
    m.non_finite(u32(h.non_finite));
    m.seq_gaps(u32(h.seq_gaps));
    m.stale_reads(u32(h.stale_reads));
    m.limited(u32(h.limited));
    m.estops(u32(estops_));
    m.bumper_stops(u32(h.bumper_stops));
    m.obstacle_stops(u32(h.obstacle_stops));
    m.communication_stops(u32(h.communication_stops));
    m.watchdog_stops(u32(watchdog_stops_));
    m.move_to_start_error(wire::to_array(move_.error));
    status_pub_->publish(m);
  }

  void run_periods() {
    time_.run_periods(period_start_, timing_.wall(run_.period()), [this](std::chrono::steady_clock::time_point end) {
      if (!command_for_period_) deadlines_->missed();
      command_for_period_ = false;
      ++k_;
      period_start_ = end;
      publish_step();
      return true;
    });
  }

  // Odometry frame -> the graph's frame: with initial_pose: on_reference the robot's pose
  // at the first sample is taken as the reference's start (as the simulator starts there).
  hardware::Vec3 to_graph_frame(const hardware::Vec3& odometry_q) {
    hardware::Vec3 q = odometry_q;
    q(2) = unwrap_(odometry_q(2));
    if (!have_origin_) {
      have_origin_ = true;
      origin_ = q;
    }
    if (!config_.start_on_reference) return q;
    const double turn = reference_start_(2) - origin_(2);
    const hardware::Vec3 d = model::rotate(turn, hardware::Vec3(q(0) - origin_(0), q(1) - origin_(1), 0.0));
    return hardware::Vec3(reference_start_(0) + d(0), reference_start_(1) + d(1), q(2) + turn);
  }

  void publish_step() {
    const double t = run_.time_of(k_);
    const auto stamp = wire::to_time(t);
    const bool last = k_ >= run_.steps();
    bool fresh = false;
    if (pose_from_move_) {
      // Step 0 right after the move: its last odometry sample, read a moment ago (a read
      // now would find nothing newer).
      pose_from_move_ = false;
      fresh = true;
      last_acquired_ = -last_age_;
      have_pose_ = true;
    } else {
      const hardware::PoseSample sample = hardware_->read(run_offset_ + t);
      note_read(sample.valid);
      if (sample.valid) {
        last_pose_ = to_graph_frame(sample.q);
        last_age_ = sample.age;
        last_acquired_ = t - sample.age;
        have_pose_ = true;
      }
      fresh = sample.valid;
      // No new sample this period (the link's round trip is longer than a period, or one
      // was lost): the newest one once more, stamped with its own acquisition time, while
      // it is within the tolerated age; the controller sees how old it is (a late input
      // once older than a period) and may predict it forward. Never a guessed pose.
      if (!fresh && !last && have_pose_ && t - last_acquired_ <= hardware_->status().pose_age_limit) {
        fresh = true;
        ++repeated_;
      }
    }
    if (fresh || (last && have_origin_)) {
      omni_msgs::msg::MeasuredPose pose;
      // The pose's acquisition time on the graph's clock (its age before this step's time;
      // never before step 0), from which the controller's step knows how old it is.
      pose.stamp(fresh && !last ? wire::to_time(std::max(0.0, last_acquired_)) : stamp);
      pose.seq(static_cast<uint64_t>(k_));
      pose.q(wire::to_array(last_pose_));  // the final step only marks the end of the run
      if (last) pose_pub_->publish_end_of_run(pose);
      else pose_pub_->publish(pose);
    } else {
      ++skipped_;
    }
    rosgraph_msgs::msg::Clock clock;
    clock.clock(stamp);
    if (last) clock_pub_->publish_end_of_run(clock);
    else clock_pub_->publish(clock);
    if (last) {
      hardware_->write(hardware::HardwareCommand{hardware::Vec3::Zero(), hardware::Vec3::Zero(), true});
      phase_ = Phase::Finished;
      publish_status();
      node_->finished();
    }
  }

  void on_command(const omni_msgs::msg::WheelCommand& cmd, const core::MessageInfo& info) {
    if (!node_->active() || !hardware_active_ || node_->is_finished()) return;
    if (phase_ == Phase::WaitingForGraph || phase_ == Phase::MovingToStart) return;  // before step 0 the bridge drives
    // Per writer, against the bridge's own clock (its step k_ and the wall clock into the
    // period): a stale, future, backward or out-of-window command is dropped and counted,
    // never applied (input_guard.hpp). Values are judged below: an unreadable one stops.
    // Not a commander of the launch (counted, named), or preempted by a higher-priority one.
    const int commander = commanders_.admit(info, cmd.seq(), guard_, node_->fully_qualified_name());
    if (commander < 0) return;
    runtime::Expectation e;
    e.expected = k_;
    e.now = run_.time_of(k_) +
            std::chrono::duration<double>(std::chrono::steady_clock::now() - period_start_).count() * timing_.time_scale;
    e.window = runtime::seq_window(limits_.max_future, run_.control_rate);
    e.max_future = limits_.max_future;
    e.steps = run_.steps();
    e.end_writer = ~0ULL;  // a command never ends the run
    if (guard_.check(runtime::origin_of(info), cmd.seq(), wire::to_seconds(cmd.stamp()), {}, limits_.max_age, &e) ==
        runtime::Verdict::Drop)
      return;
    const long seq = static_cast<long>(cmd.seq());
    if (have_command_ && seq < last_command_seq_) return;  // older than one already applied
    commanders_.drove(commander, cmd.seq(), node_->fully_qualified_name());
    if (seq == k_) {
      deadlines_->arrived(k_, std::chrono::steady_clock::now());
      command_for_period_ = true;
    }
    have_command_ = true;
    last_command_seq_ = seq;
    watchdog_.feed(std::chrono::steady_clock::now());
    if (watchdog_tripped_) std::fprintf(stderr, "%s: wheel commands again\n", node_->fully_qualified_name().c_str());
    watchdog_tripped_ = false;
    hardware::HardwareCommand c;
    c.wheel_speed_rpm = wire::to_vec(cmd.wheel_speed_rpm());
    c.torque = wire::to_vec(cmd.torque());
    c.stop = cmd.mode() == 1;
    if (!c.wheel_speed_rpm.allFinite() || !c.torque.allFinite() || cmd.mode() > 1) {
      // Never drive on a command we cannot read: stop, count, say so once.
      if (bad_commands_++ == 0)
        std::fprintf(stderr, "%s: unusable wheel command (NaN/inf or unknown mode): commanding zero\n",
                     node_->fully_qualified_name().c_str());
      c = hardware::HardwareCommand{hardware::Vec3::Zero(), hardware::Vec3::Zero(), true};
    }
    hardware_->write(c);
  }

  // A wheel_command writer lost its liveliness (its process died or hung), or the last one
  // left: zero at once; the next fresh command (this controller's or a respawned one's)
  // resumes, as after the watchdog.
  void on_command_liveliness(const core::LivelinessChangedStatus& st) {
    if (!node_->active() || node_->is_finished() || !hardware_active_) return;
    if (runtime::TimeOwner::command_writer_lost(st, node_->fully_qualified_name(), false)) {
      ++liveliness_stops_;
      watchdog_tripped_ = true;
      hardware_->write(hardware::HardwareCommand{hardware::Vec3::Zero(), hardware::Vec3::Zero(), true});
      publish_status();
    }
  }

  // No fresh wheel command for command_timeout_periods: zero (and say so once).
  void on_commands_stale() {
    watchdog_tripped_ = true;
    ++watchdog_stops_;
    std::fprintf(stderr, "%s: no fresh wheel command for %.3g periods: commanding zero\n",
                 node_->fully_qualified_name().c_str(), config_.command_timeout_periods);
    hardware_->write(hardware::HardwareCommand{hardware::Vec3::Zero(), hardware::Vec3::Zero(), true});
    publish_status();
  }

  enum class Phase : uint8_t { WaitingForGraph = 0, MovingToStart = 1, Running = 2, Finished = 3 };
  static constexpr double kMoveTick = 0.05;  // robot s between move-to-start commands
  struct Move {
    hardware::MoveToStart plan;
    bool planned = false, paused = false, have_pose = false;
    double t0 = 0.0, first_t0 = 0.0;
    uint64_t moves = 0;  // plans made (1 + replans after faults)
    hardware::Vec3 start_pose = hardware::Vec3::Zero(), error = hardware::Vec3::Zero();
    double max_speed = 0.0, max_rate = 0.0;  // commanded, robot frame
    std::string summary = "not arrived";
  };

  core::Node* node_ = nullptr;
  Phase phase_ = Phase::WaitingForGraph;
  Move move_;
  bool clock_started_ = false;
  std::chrono::steady_clock::time_point clock_origin_;
  double run_offset_ = 0.0;
  bool pose_from_move_ = false;
  uint64_t status_generation_ = 0, status_seq_ = 0;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::HardwareStatus>> status_pub_;
  sim::RunParams run_;
  scenario::TimingParams timing_;
  BridgeConfig config_;
  std::unique_ptr<hardware::HardwareInterface> hardware_;
  bool hardware_active_ = false;
  uint64_t activation_failures_ = 0;
  std::optional<runtime::DeadlineMonitor> deadlines_;
  hardware::Vec3 reference_start_ = hardware::Vec3::Zero(), origin_ = hardware::Vec3::Zero(),
                 last_pose_ = hardware::Vec3::Zero();
  bool have_origin_ = false;
  hardware::AngleUnwrapper unwrap_;
  double last_age_ = 0.0;       // robot s: the age of last_pose_ when it was read
  double last_acquired_ = 0.0;  // graph s: when last_pose_ was measured (estimated)
  bool have_pose_ = false;      // a pose read since step 0
  uint64_t repeated_ = 0;       // periods that published the newest pose once more
  std::deque<std::pair<std::chrono::steady_clock::time_point, bool>> reads_;  // (when, stale)
  runtime::DiagnosticsPublisher diagnostics_;
  long k_ = 0;
  bool started_ = false;
  uint64_t generation_ = 0;
  std::chrono::steady_clock::time_point period_start_;
  bool command_for_period_ = false;
  bool have_command_ = false;
  long last_command_seq_ = -1;
  bool watchdog_tripped_ = false;
  runtime::TimeOwner time_;
  runtime::InputWatchdog watchdog_;
  scenario::InputLimits limits_;
  runtime::InputGuard guard_{"wheel_command"};
  runtime::CommandWriters commanders_{std::vector<runtime::Commander>{}};  // load_commanders
  uint64_t skipped_ = 0, estops_ = 0, watchdog_stops_ = 0, bad_commands_ = 0, liveliness_stops_ = 0;
  std::shared_ptr<core::LifecyclePublisher<omni_msgs::msg::MeasuredPose>> pose_pub_;
  std::shared_ptr<core::LifecyclePublisher<rosgraph_msgs::msg::Clock>> clock_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::WheelCommand>> command_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::Trigger>> estop_sub_, reset_sub_;
};

void validate(const params::ParameterSet& p) {
  const auto run = scenario::load_run(p);
  const auto timing = scenario::load_timing(p);
  load_bridge(p, run, timing);
  scenario::load_limits(p);
  p.check_all_used();
}

core::ComponentTopics topics(const params::ParameterSet& p) {
  const BridgeConfig c = load_bridge(p, scenario::load_run(p), scenario::load_timing(p));
  return {{"wheel_command"}, {"measured_pose", "hardware_status", c.clock_topic}};
}

}  // namespace

OMNI_REGISTER_COMPONENT(HardwareBridge, "robot_bridge", "hardware",
                        "hardware bridge (realtime; Robotino REST or mock): wheel_command -> robot -> measured_pose, "
                        "/clock; estop, reset_fault",
                        validate);
OMNI_REGISTER_COMPONENT_TOPICS("robot_bridge", topics);

}  // namespace omni::components
