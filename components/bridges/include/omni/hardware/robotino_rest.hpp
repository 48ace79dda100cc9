// The Festo Robotino behind its REST API (HTTP on port 80 of the robot):
//   GET  /data/odometry            -> [x, y, rot, vx, vy, omega, seq]  (m, m, rad, m/s, m/s, rad/s, counter)
//   POST /data/omnidrive  [vx, vy, omega]  (robot frame, m/s, rad/s)
//   GET  /data/bumper              -> {"value": bool}
//   GET  /data/distancesensorarray -> [d1 .. d9]  (m)
//
// Threads of its own, each with a keep-alive client (TCP_NODELAY) and a timeout on every
// request: the drive thread decides the (limited) velocity at a fixed rate, because the
// robot stops by itself when no command came for 200 ms, and at once on a new command or a
// stop, and hands it to whichever of three drive connections is free; two odometry threads
// poll the pose, staggered; a safety thread polls bumper and distances. A slow answer on
// one never delays another (a GET never waits for a POST, nor the reverse, and a message
// lost on the link holds up only its own connection). read() and write() only touch shared
// state under a mutex and return at once.
//
// The link (docs/robot.md): every answered request's round trip feeds a smoothed estimate
// (RFC 6298: srtt, rttvar); the request timeout is srtt + 4 rttvar + the server's margin,
// clamped to [request_timeout_ms, request_timeout_max_ms]. The odometry poll runs back to
// back when the round trip is longer than 1/poll_rate (one request in flight). Each pose is
// stamped with its estimated acquisition time, the middle of its request's round trip (the
// robot's seq tells a repeated sample from a new one); read() gives its age. A sample older
// than the tolerated age, one-way delay + 4 rttvar + 2 poll intervals (the measured ones),
// clamped to [min_pose_age, max_pose_age], is stale: counted, not used.
//
// An unreachable robot: once an endpoint failed max_consecutive_failures times in a row (and,
// when every one of them was a timeout, nothing was answered for link_loss_ms on any
// endpoint, or for endpoint_loss_ms on that one: on a lossy link a lost segment waits a TCP
// retransmission, longer than a request timeout) the fault latches (below) and its thread
// retries with a back-off doubling from backoff_min_ms to backoff_max_ms (the robot's own
// 200 ms timeout has stopped it); one summary line a second instead of one per failure; when the robot answers again the bridge says so and
// stays latched until reset_fault().
//
// Safety (all of it latches until reset_fault() or deactivate/activate, except the
// watchdog, which clears with the next fresh command):
//   - watchdog: no write() for command_timeout robot seconds -> zero velocity;
//   - a pressed bumper, or a distance sensor below min_distance -> zero, fault;
//   - raise_fault (the bridge's /estop) -> zero at once, fault;
//   - max_consecutive_failures failed calls in a row on one endpoint (timeouts only: and
//     link_loss_ms without an answer anywhere, or endpoint_loss_ms on it) -> zero, fault;
//   - deactivate (and so SIGINT/SIGTERM through the container) -> zero, POSTed before return.
// Every bad answer (timeout, status != 200, malformed JSON, wrong length, NaN) is counted
// and never used.
#pragma once

#include <memory>
#include <string>

#include "omni/hardware/hardware_interface.hpp"
#include "omni/hardware/robotino_kinematics.hpp"

namespace omni::hardware {

struct RobotinoRestConfig {
  std::string address = "127.0.0.1";
  int port = 80;
  double time_scale = 1.0;        // robot seconds per wall second (an emulator may run faster)
  double resend_rate = 20.0;      // Hz (robot time): drive commands between control updates
  double poll_rate = 50.0;        // Hz (robot time): odometry, bumper, distance sensors (pose age <= 20 ms)
  double connect_timeout_ms = 100.0;  // wall clock, every request
  double request_timeout_ms = 100.0;  // wall clock, read and write of every request: the floor ...
  double request_timeout_max_ms = 1000.0;  // ... and the ceiling of the adaptive timeout
  double min_pose_age = 0.3;      // robot s: the floor ...
  double max_pose_age = 0.5;      // ... and the ceiling of the tolerated pose age
  double backoff_min_ms = 50.0;   // wall clock: retry spacing while an endpoint keeps failing ...
  double backoff_max_ms = 1000.0; // ... doubling up to this
  int max_consecutive_failures = 3;   // on one endpoint -> communication fault ...
  double link_loss_ms = 500.0;    // ... robot time: when all were timeouts, only after this without an answer
                                  // on any endpoint (the link is down) ...
  double endpoint_loss_ms = 2000.0;  // ... or this without one on that endpoint (it alone is down)
  double command_timeout = 0.3;   // robot s without write() -> zero velocity (watchdog)
  bool use_bumper = true;
  bool use_distance_sensors = true;
  double min_distance = 0.05;     // m: a distance sensor below this stops the robot (0: off)
  DriveKinematics kinematics;
  MotionLimits limits;
};

class RobotinoRest final : public HardwareInterface {
 public:
  explicit RobotinoRest(RobotinoRestConfig config);
  ~RobotinoRest() override;
  bool activate(std::string* error) override;
  void deactivate() override;
  PoseSample read(double time) override;
  void write(const HardwareCommand& command) override;
  void raise_fault(Fault fault) override;
  void reset_fault() override;
  HardwareStatus status() const override;
  // The velocity last sent to the robot (robot frame), for tests and status.
  Vec3 sent_velocity() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Parsing of the robot's answers (exposed for tests). Each returns false on anything
// that is not exactly the documented shape with finite numbers; *non_finite is set when
// the shape was right but a value was NaN/inf/null.
struct OdometryReading {
  double x = 0, y = 0, rot = 0, vx = 0, vy = 0, omega = 0;
  uint64_t seq = 0;
};
bool parse_odometry(const std::string& body, OdometryReading* out, bool* non_finite);
bool parse_bumper(const std::string& body, bool* pressed);
bool parse_distances(const std::string& body, std::vector<double>* out, bool* non_finite);

}  // namespace omni::hardware
