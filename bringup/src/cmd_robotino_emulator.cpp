// omni robotino-emulator: a Robotino's REST API on 127.0.0.1, backed by the wheel-speed
// plant, for running the hardware bridge (and the whole graph) without a robot.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "omni/bringup/cli.hpp"
#include "omni/hardware/robotino_emulator.hpp"

namespace omni::cli {
namespace {

// The emulator's options, as text: each is checked against its range by number() / triple().
struct EmulatorArgs {
  std::string host = "127.0.0.1", port, time_scale, rate, motor_time_constant, friction, odometry_noise, seed,
              initial_pose, command_timeout, command_log, latency_ms, duration, link_latency_ms, link_jitter_ms,
              link_drop_rate, truth_log;
  std::vector<std::string> faults;
};

double number(const Options& o, const std::string& name, const std::string& v, double fallback, double lo, double hi) {
  if (v.empty()) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(d >= lo && d <= hi))
    o.fail("--" + name + " must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v +
           "'");
  return d;
}

model::Vec3 triple(const Options& o, const std::string& name, const std::string& v, const model::Vec3& fallback,
                   bool non_negative) {
  if (v.empty()) return fallback;
  std::stringstream ss(v);
  model::Vec3 out;
  std::string item;
  int i = 0;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (i >= 3 || end == item.c_str() || *end != '\0' || !std::isfinite(d) || (non_negative && d < 0))
      o.fail("--" + name + " expects three " + (non_negative ? "non-negative " : "") + "numbers A,B,C, got '" + v +
             "'");
    out(i++) = d;
  }
  if (i != 3) o.fail("--" + name + " expects three numbers A,B,C, got '" + v + "'");
  return out;
}

int robotino_emulator(const Options& o, const EmulatorArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<EmulatorArgs>();
  o.description(
      "An HTTP server with the Robotino REST endpoints (GET /data/odometry, POST /data/omnidrive, GET "
      "/data/bumper, GET /data/distancesensorarray) backed by the wheel-speed plant, with the real robot's "
      "200 ms command timeout (robot time). Prints 'robotino-emulator listening on HOST:PORT' when ready; runs "
      "until SIGINT/SIGTERM or --duration.");
  o.option("--port", a->port, "P", "TCP port (default 8080; 0 picks a free one)");
  o.option("--host", a->host, "ADDRESS", "address to listen on (default 127.0.0.1)");
  o.option("--time-scale", a->time_scale, "S", "robot time runs S times faster than the wall clock (default 1)");
  o.option("--rate", a->rate, "HZ", "plant rate (default 400)");
  o.option("--motor-time-constant", a->motor_time_constant, "S", "first-order motor lag");
  o.option("--friction", a->friction, "A,B,C", "load friction per wheel");
  o.option("--odometry-noise", a->odometry_noise, "SX,SY,SPHI", "odometry noise standard deviations (m, m, rad)");
  o.option("--seed", a->seed, "N", "seed of the odometry noise and of the link (default 1)");
  o.option("--initial-pose", a->initial_pose, "X,Y,PHI", "the robot's pose at start (m, m, rad)");
  o.option("--command-timeout", a->command_timeout, "S", "stop after this long without a command (default 0.2, robot time)");
  o.option("--command-log", a->command_log, "FILE",
           "one line per command ('cmd MONO ROBOT_T VX VY OMEGA'), timeout stop and fault");
  o.list("--fault", a->faults, "KIND[:ENDPOINT[:COUNT]][@TIME]",
         "inject a fault: latency, drop, status500, malformed, wrong_length, nan (the next COUNT replies of "
         "ENDPOINT from robot time TIME); bumper, obstacle (from TIME)");
  o.option("--latency-ms", a->latency_ms, "MS", "the delay of an injected latency or drop fault (default 300)");
  o.option("--duration", a->duration, "S", "stop after S wall seconds (default: run until a signal)");
  o.option("--link-latency-ms", a->link_latency_ms, "MEAN",
           "the network link, each direction: every /data/* message delayed by max(0, N(MEAN, SD)) ms robot time");
  o.option("--link-jitter-ms", a->link_jitter_ms, "SD", "the link's delay standard deviation (ms)");
  o.option("--link-drop-rate", a->link_drop_rate, "P",
           "a message is lost with probability P and, as TCP does, arrives one retransmission timeout "
           "(max(200 ms, 2 MEAN + 4 SD)) later");
  o.option("--truth-log", a->truth_log, "FILE", "the plant's true pose every 10 ms robot time ('pose MONO ROBOT_T X Y PHI')");
  o.footer("At run time: POST /emulator/fault {\"kind\":..., \"endpoint\":..., \"count\":n, \"at\":t, "
           "\"latency_ms\":ms, \"duration\":s, \"value\":m}; GET /emulator/state.");
  return [o, a] { return robotino_emulator(o, *a); };
}

int robotino_emulator(const Options& o, const EmulatorArgs& a) {
  hardware::EmulatorConfig c;
  c.host = a.host.empty() ? "127.0.0.1" : a.host;
  c.port = static_cast<int>(number(o, "port", a.port, 8080, 0, 65535));
  c.time_scale = number(o, "time-scale", a.time_scale, 1.0, 1e-3, 1000.0);
  c.rate = number(o, "rate", a.rate, 400.0, 1.0, 100000.0);
  c.plant.motor_time_constant =
      number(o, "motor-time-constant", a.motor_time_constant, c.plant.motor_time_constant, 1e-4, 10.0);
  c.plant.load_friction = triple(o, "friction", a.friction, c.plant.load_friction, true);
  c.odometry_noise = triple(o, "odometry-noise", a.odometry_noise, c.odometry_noise, true);
  c.seed = static_cast<unsigned>(number(o, "seed", a.seed, 1, 0, 4294967295.0));
  c.initial_pose = triple(o, "initial-pose", a.initial_pose, c.initial_pose, false);
  c.command_timeout = number(o, "command-timeout", a.command_timeout, 0.2, 1e-3, 100.0);
  c.command_log = a.command_log;
  c.truth_log = a.truth_log;
  c.link.latency_ms = number(o, "link-latency-ms", a.link_latency_ms, 0.0, 0.0, 10000.0);
  c.link.jitter_ms = number(o, "link-jitter-ms", a.link_jitter_ms, 0.0, 0.0, 10000.0);
  c.link.drop_rate = number(o, "link-drop-rate", a.link_drop_rate, 0.0, 0.0, 0.5);
  const double latency = number(o, "latency-ms", a.latency_ms, 300.0, 0.0, 60000.0);
  const double duration = number(o, "duration", a.duration, 0.0, 0.0, 1e7);
  for (const auto& spec : a.faults) {
    try {
      auto f = hardware::parse_emulator_fault(spec);
      f.latency_ms = latency;
      c.faults.push_back(f);
    } catch (const std::invalid_argument& e) {
      o.fail(e.what());
    }
  }

  // SIGINT/SIGTERM are taken by sigtimedwait below (blocked before any thread starts).
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  hardware::RobotinoEmulator emulator(c);
  std::string error;
  if (!emulator.start(&error)) {
    std::fprintf(stderr, "robotino-emulator: %s\n", error.c_str());
    return kExitFailure;
  }
  std::printf("robotino-emulator listening on %s:%d (time scale %g)\n", c.host.c_str(), emulator.port(), c.time_scale);
  std::fflush(stdout);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(duration * 1e3));
  int sig = 0;
  while (true) {
    const timespec timeout{0, 100 * 1000 * 1000};
    const int s = sigtimedwait(&set, nullptr, &timeout);
    if (s == SIGINT || s == SIGTERM) {
      sig = s;
      break;
    }
    if (duration > 0 && std::chrono::steady_clock::now() >= until) break;
  }
  emulator.stop();
  std::fprintf(stderr, "%s\n", emulator.summary().c_str());
  (void)sig;  // a signal is the normal way to stop it
  return kExitOk;
}

const Register reg("robotino-emulator",
                   "a Robotino REST API on 127.0.0.1 backed by the wheel-speed plant, with fault injection",
                   define);

}  // namespace
}  // namespace omni::cli
