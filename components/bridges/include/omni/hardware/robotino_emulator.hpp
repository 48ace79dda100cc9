// A Robotino on 127.0.0.1: an HTTP server with the robot's REST endpoints and JSON shapes,
// backed by the project's wheel-speed plant (motor lag, friction load, RK4 at `rate`),
// with odometry noise, the real robot's command timeout (no POST /data/omnidrive for
// 200 ms robot time -> it stops), the time scale of the graph, and fault injection:
//
//   GET  /data/odometry            [x, y, rot, vx, vy, omega, seq]  (rot wrapped to (-pi, pi],
//                                   vx, vy, omega in the robot frame, seq counts samples served)
//   POST /data/omnidrive           [vx, vy, omega] robot frame
//   GET  /data/bumper              {"value": bool}
//   GET  /data/distancesensorarray [9 distances, m]
//   POST /emulator/fault           {"kind": ..., "endpoint": ..., "count": n, "at": t, ...} (see FaultSpec)
//   GET  /emulator/state           counters, pose, velocity, robot time (JSON)
//
// An emulated network link (LinkParams) delays every /data/* request and reply.
//
// Every command received is logged with its times (a monotonic wall clock comparable
// across processes on this machine, and robot time), as are stops by timeout and
// injected faults, so tests can check when zero velocity arrived.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omni/sim/plant.hpp"

namespace omni::hardware {

struct EmulatorFault {
  // latency | drop | status500 | malformed | wrong_length | nan  (replies of `endpoint`)
  // bumper | obstacle                                          (sensor state from `at`)
  std::string kind;
  std::string endpoint = "odometry";  // odometry | omnidrive | bumper | distancesensorarray
  int count = 1;              // replies affected
  double at = 0.0;            // robot time (s since start) from which it applies
  double latency_ms = 300.0;  // latency: added wall delay; drop: how long the reply is withheld
  double duration = 1e9;      // bumper/obstacle: robot seconds the condition lasts
  double value = 0.02;        // obstacle: distance reported (m)
};
// "kind[:endpoint[:count]][@at]", e.g. "status500:odometry:3@10", "bumper@12.5".
EmulatorFault parse_emulator_fault(const std::string& spec);

// The network between the bridge and the robot, the same in each direction (request and
// reply), in robot time (ms of wall clock x time_scale, so a faster-than-real run sees the
// same link relative to its control period). Each message of /data/* is delayed by
// max(0, N(latency_ms, jitter_ms)); with probability drop_rate it is lost on the wire and,
// as TCP does, arrives one retransmission timeout later, max(200 ms, RTT + 4 jitter) (Linux's
// floor of 200 ms). A delayed request is served when it arrives (the odometry is sampled,
// the command applied then); one connection serves its requests one at a time, as HTTP/1.1
// does. /emulator/* is not delayed.
struct LinkParams {
  double latency_ms = 0.0;  // mean one-way delay
  double jitter_ms = 0.0;   // its standard deviation
  double drop_rate = 0.0;   // probability that a message is lost (and retransmitted)
  bool active() const { return latency_ms > 0.0 || jitter_ms > 0.0 || drop_rate > 0.0; }
};

struct EmulatorConfig {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: any free port (see RobotinoEmulator::port())
  double time_scale = 1.0;
  double rate = 400.0;                // Hz (robot time), plant RK4
  double command_timeout = 0.2;       // s robot time, as the real robot
  sim::WheelSpeedPlantParams plant;   // motor lag, load friction, gear, rpm clamp
  model::Vec3 initial_pose = model::Vec3::Zero();
  model::Vec3 odometry_noise = model::Vec3::Zero();  // std of x, y, rot (m, m, rad)
  unsigned seed = 1;                  // odometry noise and the link's delays and drops
  LinkParams link;
  double free_distance = 0.41;        // m: what the distance sensors see with nothing near
  std::string command_log;            // file ("" = none)
  std::string truth_log;              // file ("" = none): 'pose MONO ROBOT_T X Y PHI' every 10 ms robot time,
                                      // the plant's true pose (phi unwrapped), to score a run against

  std::vector<EmulatorFault> faults;
};

class RobotinoEmulator {
 public:
  explicit RobotinoEmulator(EmulatorConfig config);
  ~RobotinoEmulator();
  // Binds and starts serving and simulating; false (and *error) when the port is taken.
  bool start(std::string* error);
  void stop();
  int port() const;
  void inject(const EmulatorFault& fault);
  std::string state_json() const;
  double robot_time() const;  // s since start()
  std::string summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omni::hardware
