// omni robotino-emulator: a Robotino's REST API on 127.0.0.1, backed by the wheel-speed
// plant, for running the hardware bridge (and the whole graph) without a robot.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "omni/bringup/cli.hpp"
#include "omni/hardware/robotino_emulator.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni robotino-emulator [--port P] [--host 127.0.0.1] [--time-scale S] [--rate HZ]\n"
    "         [--motor-time-constant S] [--friction A,B,C] [--odometry-noise SX,SY,SPHI] [--seed N]\n"
    "         [--initial-pose X,Y,PHI] [--command-timeout S] [--command-log FILE]\n"
    "         [--fault KIND[:ENDPOINT[:COUNT]][@TIME] ...] [--latency-ms MS] [--duration S]\n"
    "         [--link-latency-ms MEAN] [--link-jitter-ms SD] [--link-drop-rate P] [--truth-log FILE]\n\n"
    "An HTTP server with the Robotino REST endpoints (GET /data/odometry, POST /data/omnidrive,\n"
    "GET /data/bumper, GET /data/distancesensorarray) backed by the wheel-speed plant, with the\n"
    "real robot's 200 ms command timeout (robot time). Faults (reply faults hit the next COUNT\n"
    "replies of ENDPOINT from robot time TIME): latency, drop, status500, malformed,\n"
    "wrong_length, nan; sensor conditions from TIME: bumper, obstacle. At run time:\n"
    "POST /emulator/fault {\"kind\":..., \"endpoint\":..., \"count\":n, \"at\":t, \"latency_ms\":ms,\n"
    "\"duration\":s, \"value\":m}; GET /emulator/state. --command-log writes one line per\n"
    "command ('cmd MONO ROBOT_T VX VY OMEGA'), timeout stop and fault. Prints\n"
    "'robotino-emulator listening on HOST:PORT' when ready; runs until SIGINT/SIGTERM\n"
    "(or --duration wall seconds). --port 0 picks a free port.\n\n"
    "The network link (each direction, request and reply, robot-time ms; docs/robot.md):\n"
    "--link-latency-ms MEAN and --link-jitter-ms SD delay every /data/* message by\n"
    "max(0, N(MEAN, SD)); with probability --link-drop-rate P a message is lost and, as TCP\n"
    "does, arrives one retransmission timeout (max(200 ms, 2 MEAN + 4 SD)) later. --seed N\n"
    "seeds the odometry noise and the link. --latency-ms stays the delay of an injected\n"
    "'latency' or 'drop' fault. --truth-log writes the plant's true pose every 10 ms robot\n"
    "time ('pose MONO ROBOT_T X Y PHI'), to score a run against what the robot really did.\n";

double number(Args& args, const std::string& name, double fallback, double lo, double hi) {
  const std::string v = args.value(name);
  if (v.empty()) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !(d >= lo && d <= hi))
    args.usage_error("--" + name + " must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got '" + v + "'");
  return d;
}

model::Vec3 triple(Args& args, const std::string& name, const model::Vec3& fallback, bool non_negative) {
  const std::string v = args.value(name);
  if (v.empty()) return fallback;
  std::stringstream ss(v);
  model::Vec3 out;
  std::string item;
  int i = 0;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (i >= 3 || end == item.c_str() || *end != '\0' || !std::isfinite(d) || (non_negative && d < 0))
      args.usage_error("--" + name + " expects three " + (non_negative ? "non-negative " : "") +
                       "numbers A,B,C, got '" + v + "'");
    out(i++) = d;
  }
  if (i != 3) args.usage_error("--" + name + " expects three numbers A,B,C, got '" + v + "'");
  return out;
}

int robotino_emulator(const std::vector<std::string>& argv) {
  Args args("robotino-emulator", argv);
  if (args.flag("help")) {
    std::printf("%s", kHelp);
    return kExitOk;
  }
  hardware::EmulatorConfig c;
  c.host = args.value("host").empty() ? "127.0.0.1" : args.value("host");
  c.port = static_cast<int>(number(args, "port", 8080, 0, 65535));
  c.time_scale = number(args, "time-scale", 1.0, 1e-3, 1000.0);
  c.rate = number(args, "rate", 400.0, 1.0, 100000.0);
  c.plant.motor_time_constant = number(args, "motor-time-constant", c.plant.motor_time_constant, 1e-4, 10.0);
  c.plant.load_friction = triple(args, "friction", c.plant.load_friction, true);
  c.odometry_noise = triple(args, "odometry-noise", c.odometry_noise, true);
  c.seed = static_cast<unsigned>(number(args, "seed", 1, 0, 4294967295.0));
  c.initial_pose = triple(args, "initial-pose", c.initial_pose, false);
  c.command_timeout = number(args, "command-timeout", 0.2, 1e-3, 100.0);
  c.command_log = args.value("command-log");
  c.truth_log = args.value("truth-log");
  c.link.latency_ms = number(args, "link-latency-ms", 0.0, 0.0, 10000.0);
  c.link.jitter_ms = number(args, "link-jitter-ms", 0.0, 0.0, 10000.0);
  c.link.drop_rate = number(args, "link-drop-rate", 0.0, 0.0, 0.5);
  const double latency = number(args, "latency-ms", 300.0, 0.0, 60000.0);
  const double duration = number(args, "duration", 0.0, 0.0, 1e7);
  for (const auto& spec : args.values("fault")) {
    try {
      auto f = hardware::parse_emulator_fault(spec);
      f.latency_ms = latency;
      c.faults.push_back(f);
    } catch (const std::invalid_argument& e) {
      args.usage_error(e.what());
    }
  }
  args.finish();
  if (!args.positionals().empty()) args.usage_error("unexpected argument '" + args.positionals()[0] + "'");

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
                   robotino_emulator);

}  // namespace
}  // namespace omni::cli
