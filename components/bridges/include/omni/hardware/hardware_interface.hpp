// The hardware boundary, in the spirit of ros2_control's SystemInterface: a robot (or a
// mock of one) is two calls, read() and write(), plus activate/deactivate. The bridge
// component (components/bridges/src/hardware_component.cpp) calls read() once per control
// period and write() for every wheel command, and publishes exactly what the simulator
// publishes, so neither the observer nor the controller can tell which one is behind it.
//
// No DDS, no HTTP here: an implementation may talk to the robot on threads of its own,
// but read() and write() must return quickly (they run on the component's executor).
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace omni::hardware {

using Vec3 = Eigen::Vector3d;

// One pose sample of the robot's odometry.
struct PoseSample {
  Vec3 q = Vec3::Zero();  // x (m), y (m), phi (rad) in the odometry frame; phi may be wrapped
  uint64_t seq = 0;       // the hardware's own sample counter
  bool valid = false;     // false: no fresh, well-formed sample (the step is skipped, never guessed)
  double age = 0.0;       // robot s from the pose's (estimated) acquisition to this read(); >= 0
};

// What the controller asks for, as on /<ns>/wheel_command.
struct HardwareCommand {
  Vec3 wheel_speed_rpm = Vec3::Zero();  // motor set points (rpm), wheel order of the robot model
  Vec3 torque = Vec3::Zero();           // wheel torques (N m): for torque-driven hardware
  bool stop = false;                    // true: bring the robot to rest now
};

// Why the hardware is stopped, latched until reset_fault() (or deactivate/activate).
// The codes are those of omni_msgs/msg/HardwareStatus.fault and ControllerStatus.hardware_fault.
enum class Fault : uint8_t { None = 0, Bumper = 1, Obstacle = 2, EmergencyStop = 3, Communication = 4, MoveToStart = 5 };
inline const char* fault_name(Fault f) {
  switch (f) {
    case Fault::MoveToStart: return "move_to_start";
    case Fault::None: return "none";
    case Fault::Bumper: return "bumper";
    case Fault::Obstacle: return "obstacle";
    case Fault::EmergencyStop: return "estop";
    case Fault::Communication: return "communication";
  }
  return "?";
}

// Counters of what went wrong, for the status line and the end-of-run summary.
struct HardwareStatus {
  Fault fault = Fault::None;
  uint64_t reads_ok = 0, writes_ok = 0;
  uint64_t timeouts = 0;          // HTTP (or bus) calls that got no answer in time
  uint64_t http_errors = 0;       // answers with a status other than 200
  uint64_t connection_errors = 0; // refused or reset connections
  uint64_t malformed = 0;         // unparseable body, wrong array length, wrong type
  uint64_t non_finite = 0;        // NaN/inf in a reading
  uint64_t seq_gaps = 0;          // odometry samples the robot counted but we never got
  uint64_t stale_reads = 0;       // read() found no usable sample: none newer than the last one, or too old
  uint64_t too_old = 0;           //   of which: the newest sample was older than the tolerated pose age
  uint64_t limited = 0;           // commands cut: beyond the speed limits, or not reached under the
                                  // acceleration limits before the next command
  uint64_t zero_commands = 0;     // times the hardware was brought to rest (watchdog, stop, fault)
  uint64_t faults_latched = 0;    // faults latched (any kind), cumulative
  uint64_t bumper_stops = 0;      // of which: bumper pressed
  uint64_t obstacle_stops = 0;    //           distance sensor below min_distance
  uint64_t communication_stops = 0;  //        repeated failed calls
  // The link as the implementation sees it (0 when it has no link to measure).
  bool link_down = false;         // an endpoint keeps failing (max_consecutive_failures in a row)
  double round_trip_ms = 0.0;     // smoothed request round trip (wall ms), and its mean deviation
  double round_trip_dev_ms = 0.0;
  double request_timeout_ms = 0.0;  // the timeout every request gets now (adapted to the round trip)
  double pose_age_limit = 0.0;    // robot s: a newer sample older than this is not used (stale)
  std::string summary() const;
};

class HardwareInterface {
 public:
  virtual ~HardwareInterface() = default;
  // Connect and start (false + message on failure); deactivate stops the robot.
  virtual bool activate(std::string* error) = 0;
  virtual void deactivate() = 0;
  // The latest pose at robot time `time` (s since activation).
  virtual PoseSample read(double time) = 0;
  virtual void write(const HardwareCommand& command) = 0;
  // Latch a fault and stop (emergency stop, or one the bridge detects); clear it.
  virtual void raise_fault(Fault fault) = 0;
  virtual void reset_fault() = 0;
  virtual HardwareStatus status() const = 0;
};

// Unwraps an angle stream: a jump of more than pi between consecutive samples is a wrap
// of 2 pi (the measured phi of /measured_pose is continuous, as the controller needs).
class AngleUnwrapper {
 public:
  double operator()(double wrapped) {
    if (!started_) {
      started_ = true;
      last_ = wrapped;
      unwrapped_ = wrapped;
      return unwrapped_;
    }
    double d = wrapped - last_;
    while (d > M_PI) d -= 2.0 * M_PI;
    while (d < -M_PI) d += 2.0 * M_PI;
    last_ = wrapped;
    unwrapped_ += d;
    return unwrapped_;
  }
  void reset() { started_ = false; }

 private:
  bool started_ = false;
  double last_ = 0.0, unwrapped_ = 0.0;
};

// A robot for tests: a kinematic integrator of the commanded wheel speeds (mapped to a
// robot-frame velocity by the function given, e.g. rpm_to_robot_velocity) with
// scriptable failures. Thread-safe (tests may poke it while a component runs).
class MockHardware final : public HardwareInterface {
 public:
  explicit MockHardware(std::function<Vec3(const Vec3& rpm)> rpm_to_body_velocity = nullptr)
      : to_velocity_(std::move(rpm_to_body_velocity)) {}
  bool activate(std::string* error) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fail_activate_) {
      if (error) *error = "mock: activation refused";
      return false;
    }
    active_ = true;
    return true;
  }
  void deactivate() override {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = false;
    velocity_.setZero();
    fault_ = Fault::None;
    ++status_.zero_commands;
  }
  PoseSample read(double time) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_time_ >= 0.0) {  // velocity_ is in the robot frame
      const double c = std::cos(q_(2)), s = std::sin(q_(2)), dt = time - last_time_;
      q_ += Vec3(c * velocity_(0) - s * velocity_(1), s * velocity_(0) + c * velocity_(1), velocity_(2)) * dt;
    }
    last_time_ = time;
    PoseSample s;
    s.q = q_;
    s.q(2) = std::remainder(q_(2), 2.0 * M_PI);  // like odometry: wrapped heading
    s.seq = ++seq_;
    s.valid = active_ && invalid_reads_ == 0;
    if (invalid_reads_ > 0) --invalid_reads_;
    if (s.valid) ++status_.reads_ok; else ++status_.stale_reads;
    return s;
  }
  void write(const HardwareCommand& c) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writes_.push_back(c);
    if (!active_ || c.stop || fault_ != Fault::None) {
      velocity_.setZero();
      ++status_.zero_commands;
      return;
    }
    velocity_ = to_velocity_ ? to_velocity_(c.wheel_speed_rpm) : Vec3::Zero();
    ++status_.writes_ok;
  }
  void raise_fault(Fault f) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (fault_ == Fault::None) ++status_.faults_latched;
    fault_ = f;
    velocity_.setZero();
    ++status_.zero_commands;
  }
  void reset_fault() override {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = Fault::None;
  }
  HardwareStatus status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    HardwareStatus s = status_;
    s.fault = fault_;
    return s;
  }
  // Test hooks.
  void set_pose(const Vec3& q) { std::lock_guard<std::mutex> lock(mutex_); q_ = q; }
  void fail_next_reads(int n) { std::lock_guard<std::mutex> lock(mutex_); invalid_reads_ = n; }
  void refuse_activation(bool refuse) { std::lock_guard<std::mutex> lock(mutex_); fail_activate_ = refuse; }
  std::vector<HardwareCommand> writes() const { std::lock_guard<std::mutex> lock(mutex_); return writes_; }
  Vec3 velocity() const { std::lock_guard<std::mutex> lock(mutex_); return velocity_; }
  bool active() const { std::lock_guard<std::mutex> lock(mutex_); return active_; }

 private:
  mutable std::mutex mutex_;
  std::function<Vec3(const Vec3&)> to_velocity_;
  bool active_ = false, fail_activate_ = false;
  int invalid_reads_ = 0;
  Vec3 q_ = Vec3::Zero(), velocity_ = Vec3::Zero();
  double last_time_ = -1.0;
  uint64_t seq_ = 0;
  Fault fault_ = Fault::None;
  HardwareStatus status_;
  std::vector<HardwareCommand> writes_;
};

}  // namespace omni::hardware
