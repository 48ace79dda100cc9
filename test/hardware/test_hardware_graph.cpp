// The whole graph against the Robotino emulator, every part its own process, DDS on
// loopback in a domain of its own, HTTP on 127.0.0.1, time_scale 4: the controller dies
// (the bridge's watchdog zeroes), the bridge dies (the robot's own 200 ms timeout stops
// it), an estop message latches until reset_fault, SIGTERM zeroes, and the paper's circle
// at 0.2 s through the graph (intelligent vs computed torque, Table 1 of the run), each run
// after a move-to-start from wherever the emulated robot stands; bumper, estop and HTTP 500
// faults reach /omni/controller_status (latched until reset_fault); a lifecycle
// deactivate/activate sent over DDS clears a latched estop.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include "../support/child.hpp"
#include "../support/domain.hpp"
#include "../support/run_command.hpp"
#include "omni/bringup/report.hpp"
#include "omni/core/messages.hpp"
#include "omni/core/transport.hpp"

// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

using namespace omni;
using omni::test::Child;
using omni::test::run_command;
using namespace std::chrono_literals;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;

// A lock-claimed domain of this test process's own (test/support/domain.hpp); each call a
// fresh one, for graphs that run one after the other.
int next_domain() {
  static int slot = 0;
  return omni::test::claim_domain(slot++);
}
std::string env_for(int domain) {
  return "OMNI_FASTDDS_PROFILE='" + std::string(OMNI_LOOPBACK_PROFILE) + "' ROS_DOMAIN_ID=" + std::to_string(domain) + " ";
}
double mono_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Line {
  std::string kind;
  double mono = 0, t = 0;
  double v[3] = {0, 0, 0};
  bool zero() const { return v[0] == 0 && v[1] == 0 && v[2] == 0; }
};
std::vector<Line> read_log(const std::string& path) {
  std::vector<Line> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    Line l;
    ls >> l.kind >> l.mono >> l.t;
    if (l.kind == "cmd") ls >> l.v[0] >> l.v[1] >> l.v[2];
    if (l.kind == "cmd" || l.kind == "timeout") out.push_back(l);
  }
  return out;
}

struct Emulator {
  Emulator(const std::string& dir, const std::string& name, const std::string& extra = "")
      : log(dir + "/" + name + "_cmd.log"),
        child(kOmni + " robotino-emulator --port 0 --time-scale 4 --command-log " + log + " " + extra,
              dir + "/" + name + "_emu.txt") {
    if (!child.wait_for_output("listening on 127.0.0.1:", 10s)) {
      ADD_FAILURE() << "emulator did not start: " << child.output();
      return;
    }
    const std::string out = child.output();
    port = std::stoi(out.substr(out.find("127.0.0.1:") + 10));
  }
  std::string log;
  Child child;
  int port = 0;
};

// The four components as separate `omni run` processes against an emulator (`env_extra`:
// variables for all four, e.g. the commander token that omni launch hands out).
struct Graph {
  Graph(const std::string& dir, int port, int domain, const std::string& bridge_extra = "",
        const std::string& every_extra = "", const std::string& env_extra = "") {
    const std::string common = " --params " + kSrc + "/config/robotino.yaml --set '*.time_scale=4' " + every_extra;
    const std::string env = env_extra + env_for(domain);
    bridge = std::make_unique<Child>(env + kOmni + " run robot_bridge" + common + " --set hardware.robotino.port=" +
                                         std::to_string(port) + " " + bridge_extra, dir + "/bridge.txt");
    traj = std::make_unique<Child>(env + kOmni + " run trajectory" + common, dir + "/traj.txt");
    obs = std::make_unique<Child>(env + kOmni + " run observer" + common, dir + "/obs.txt");
    ctrl = std::make_unique<Child>(env + kOmni + " run controller" + common, dir + "/ctrl.txt");
  }
  void stop_all() {
    for (auto* c : {bridge.get(), traj.get(), obs.get(), ctrl.get()})
      if (c->wait(1ms) == -1) c->signal(SIGTERM);
    for (auto* c : {bridge.get(), traj.get(), obs.get(), ctrl.get()}) c->wait(10s);
  }
  std::unique_ptr<Child> bridge, traj, obs, ctrl;
};

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "omni_hwgraph_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

// Waits until the robot is being driven (non-zero commands arrive).
bool wait_until_moving(const std::string& log, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int moving = 0;
    for (const auto& l : read_log(log)) moving += l.kind == "cmd" && !l.zero();
    if (moving > 20) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The first command at or after `since` (mono), waiting for it; nullptr-like on timeout.
bool first_zero_after(const std::string& log, double since, Line* out, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    for (const auto& l : read_log(log))
      if (l.kind == "cmd" && l.mono >= since && l.zero()) {
        *out = l;
        return true;
      }
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

// The zero that starts a latch (estop, bumper, move timeout): the first zero command at or
// after `since` that no non-zero command follows, once it has stood for 100 ms. Under load
// the bridge's own watchdog may send a zero first (a move or control period came late: "no
// fresh wheel command for 0.3 s"), and the next command moves the robot again before the
// latch: that zero is not the latch's (seen once in a full suite, 21:40: the bridge process
// got no CPU for ~0.4 s, and the estop came in with the late move step). The callers then
// check that every later command is zero.
bool latched_zero_after(const std::string& log, double since, Line* out, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    bool have = false;
    Line candidate;
    for (const auto& l : read_log(log)) {
      if (l.kind != "cmd" || l.mono < since) continue;
      if (!l.zero()) have = false;
      else if (!have) {
        candidate = l;
        have = true;
      }
    }
    if (have && mono_now() - candidate.mono >= 0.1) {
      *out = candidate;
      return true;
    }
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

// The test's own view of the graph over DDS: the controller's and the bridge's status, and
// the estop / reset_fault / lifecycle topics.
struct Observer {
  explicit Observer(int domain) {
    core::ContextOptions co;
    co.domain_id = domain;
    co.profile_file = OMNI_LOOPBACK_PROFILE;
    co.participant_name = "hw_test_observer";
    ctx = std::make_unique<core::Context>(co);
    status_sub = ctx->create_subscription<omni_msgs::msg::ControllerStatus>(
        core::dds_topic_name("/omni", "controller_status"),
        [this](const omni_msgs::msg::ControllerStatus& s, const core::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          statuses.push_back(s);
        });
    hw_sub = ctx->create_subscription<omni_msgs::msg::HardwareStatus>(
        core::dds_topic_name("/omni", "hardware_status"),
        [this](const omni_msgs::msg::HardwareStatus& s, const core::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          hardware.push_back(s);
        });
    core::QosProfile diag_qos = core::control_path_qos();
    diag_qos.depth = 4;
    diag_sub = ctx->create_subscription<diagnostic_msgs::msg::DiagnosticArray>(
        "rt/diagnostics",
        [this](const diagnostic_msgs::msg::DiagnosticArray& a, const core::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const auto& st : a.status()) {
            std::map<std::string, std::string> values;
            for (const auto& kv : st.values()) values[kv.key()] = kv.value();
            diagnostics.push_back({st.name(), st.level(), st.message(), values});
          }
        },
        diag_qos);
    estop = ctx->create_publisher<omni_msgs::msg::Trigger>(core::dds_topic_name("/omni", "estop"));
    reset = ctx->create_publisher<omni_msgs::msg::Trigger>(core::dds_topic_name("/omni", "reset_fault"));
    lifecycle = ctx->create_publisher<lifecycle_msgs::msg::Transition>(core::dds_topic_name("/omni", "hardware/lifecycle"));
    spinner = std::thread([this] { ctx->spin(); });
  }
  ~Observer() {
    ctx->shutdown();
    spinner.join();
  }
  // Publishes once matched; returns the time (mono) of the publish.
  double trigger(core::Publisher<omni_msgs::msg::Trigger>& pub) {
    if (!pub.wait_for_subscriptions(1, 10s)) ADD_FAILURE() << "no subscriber";
    omni_msgs::msg::Trigger t;
    t.seq(++trigger_seq);
    const double sent = mono_now();
    pub.publish(t);
    pub.wait_for_acknowledgments(2000ms);
    return sent;
  }
  void transition(uint8_t id) {
    ASSERT_TRUE(lifecycle->wait_for_subscriptions(1, 10s)) << "no lifecycle subscriber";
    lifecycle_msgs::msg::Transition t;
    t.id(id);
    t.label(id == 3 ? "activate" : "deactivate");
    lifecycle->publish(t);
    lifecycle->wait_for_acknowledgments(2000ms);
  }
  // Waits for a controller status received after index `from` that satisfies `pred`.
  bool wait_status(size_t from, const std::function<bool(const omni_msgs::msg::ControllerStatus&)>& pred,
                   std::chrono::milliseconds timeout, omni_msgs::msg::ControllerStatus* out = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (size_t i = from; i < statuses.size(); ++i)
          if (pred(statuses[i])) {
            if (out) *out = statuses[i];
            return true;
          }
      }
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  size_t status_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return statuses.size();
  }
  omni_msgs::msg::HardwareStatus last_hardware() {
    std::lock_guard<std::mutex> lock(mutex);
    return hardware.empty() ? omni_msgs::msg::HardwareStatus{} : hardware.back();
  }
  struct Diagnostic {
    std::string name;
    uint8_t level;
    std::string message;
    std::map<std::string, std::string> values;
  };
  // Waits for a /diagnostics status of node `name`, received after index `from`, that
  // satisfies `pred`.
  bool wait_diagnostic(size_t from, const std::string& name, const std::function<bool(const Diagnostic&)>& pred,
                       std::chrono::milliseconds timeout, Diagnostic* out = nullptr) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (size_t i = from; i < diagnostics.size(); ++i)
          if (diagnostics[i].name == name && pred(diagnostics[i])) {
            if (out) *out = diagnostics[i];
            return true;
          }
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  size_t diagnostic_count() {
    std::lock_guard<std::mutex> lock(mutex);
    return diagnostics.size();
  }
  std::unique_ptr<core::Context> ctx;
  std::shared_ptr<core::Subscription<diagnostic_msgs::msg::DiagnosticArray>> diag_sub;
  std::vector<Diagnostic> diagnostics;
  std::shared_ptr<core::Subscription<omni_msgs::msg::ControllerStatus>> status_sub;
  std::shared_ptr<core::Subscription<omni_msgs::msg::HardwareStatus>> hw_sub;
  std::shared_ptr<core::Publisher<omni_msgs::msg::Trigger>> estop, reset;
  std::shared_ptr<core::Publisher<lifecycle_msgs::msg::Transition>> lifecycle;
  std::thread spinner;
  std::mutex mutex;
  std::vector<omni_msgs::msg::ControllerStatus> statuses;
  std::vector<omni_msgs::msg::HardwareStatus> hardware;
  uint64_t trigger_seq = 0;
};

// POST /emulator/fault (the emulator's run-time fault injection).
void inject(int port, const std::string& json) {
  httplib::Client c("127.0.0.1", port);
  auto r = c.Post("/emulator/fault", json, "application/json");
  ASSERT_TRUE(r && r->status == 200) << "inject " << json << ": " << (r ? r->body : httplib::to_string(r.error()));
}

// Whether non-zero commands arrived after `since` (mono), waiting up to `timeout`.
bool moving_after(const std::string& log, double since, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int moving = 0;
    for (const auto& l : read_log(log)) moving += l.kind == "cmd" && l.mono > since && !l.zero();
    if (moving > 5) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The bridge's move-to-start summary line (hardware_component.cpp), parsed.
struct MoveSummary {
  bool found = false;
  double seconds = 0, distance = 0, angle = 0, max_speed = 0, max_rate = 0, error_mm = 0, error_rad = 0, mono = 0;
};
MoveSummary move_summary(const std::string& output) {
  static const std::regex re(
      "move_to_start: arrived in ([0-9.]+) s robot time \\(([0-9.]+) m, ([0-9.]+) rad from [^)]*\\)\\); max commanded "
      "([0-9.]+) m/s, ([0-9.]+) rad/s \\([^)]*\\); final error ([0-9.]+) mm, ([0-9.]+) rad; steady clock ([0-9.]+)");
  std::smatch m;
  MoveSummary s;
  if (!std::regex_search(output, m, re)) return s;
  s.found = true;
  s.seconds = std::stod(m[1]);
  s.distance = std::stod(m[2]);
  s.angle = std::stod(m[3]);
  s.max_speed = std::stod(m[4]);
  s.max_rate = std::stod(m[5]);
  s.error_mm = std::stod(m[6]);
  s.error_rad = std::stod(m[7]);
  s.mono = std::stod(m[8]);
  return s;
}

// What the emulator received before `until` (mono): the fastest command, robot frame.
void max_received(const std::string& log, double until, double* speed, double* rate, int* count) {
  *speed = *rate = 0;
  *count = 0;
  for (const auto& l : read_log(log))
    if (l.kind == "cmd" && l.mono <= until) {
      *speed = std::max(*speed, std::hypot(l.v[0], l.v[1]));
      *rate = std::max(*rate, std::abs(l.v[2]));
      ++*count;
    }
}

// Checks one move-to-start against its limits (config/robotino.yaml: 0.1 m/s, 0.3 rad/s,
// 10 mm, 0.02 rad) in the bridge's summary and in what the emulator really received.
void expect_move_to_start(const std::string& output, const std::string& emulator_log, const char* what,
                          int min_commands) {
  const MoveSummary s = move_summary(output);
  ASSERT_TRUE(s.found) << what << ": no move_to_start summary:\n" << output;
  EXPECT_LE(s.max_speed, 0.1 + 1e-9) << what;
  EXPECT_LE(s.max_rate, 0.3 + 1e-9) << what;
  EXPECT_LT(s.error_mm, 10.0) << what;
  EXPECT_LT(s.error_rad, 0.02) << what;
  double speed = 0, rate = 0;
  int count = 0;
  max_received(emulator_log, s.mono, &speed, &rate, &count);
  EXPECT_GE(count, min_commands) << what;
  EXPECT_LE(speed, 0.1 + 1e-9) << what << ": the emulator received a faster command";
  EXPECT_LE(rate, 0.3 + 1e-9) << what;
  std::printf("%s: move_to_start %.3f m, %.3f rad in %.2f s robot time (%.2f s wall), max commanded %.4f m/s %.4f rad/s, "
              "received %.4f m/s %.4f rad/s (%d commands), final error %.2f mm %.4f rad\n",
              what, s.distance, s.angle, s.seconds, s.seconds / 4, s.max_speed, s.max_rate, speed, rate, count,
              s.error_mm, s.error_rad);
}

// Publishes one Trigger once the topic's subscriber is matched; returns when it was
// published (mono_now), or -1 when nobody subscribed. Creating the participant and
// discovery come before: they are the test's, not the reaction time being measured.
double publish_trigger(int domain, const std::string& topic) {
  core::ContextOptions co;
  co.domain_id = domain;
  co.profile_file = OMNI_LOOPBACK_PROFILE;
  co.participant_name = "hw_test_" + topic;
  core::Context ctx(co);
  auto pub = ctx.create_publisher<omni_msgs::msg::Trigger>(core::dds_topic_name("/omni", topic));
  const bool matched = pub->wait_for_subscriptions(1, 10s);
  EXPECT_TRUE(matched) << topic << " has no subscriber";
  if (!matched) return -1.0;
  omni_msgs::msg::Trigger t;
  t.seq(1);
  const double published = mono_now();
  pub->publish(t);
  pub->wait_for_acknowledgments(2000ms);
  return published;
}
}  // namespace

// SIGKILL the controller mid-run: the bridge commands zero within 0.3 s. By default the
// first of its two lines of defence wins (at 4x the command watchdog's 1.5 periods are
// 75 ms of wall time, the wheel_command liveliness lease 100 ms); with the watchdog pushed
// out to 100 periods (5 s) only DDS liveliness can explain a stop in time.
void controller_killed(const std::string& name, const std::string& bridge_extra, const std::string& expected) {
  const std::string dir = fresh_dir(name);
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  Graph g(dir, emu.port, next_domain(), bridge_extra);
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  ASSERT_EQ(g.ctrl->wait(1ms), -1) << "controller ended early: " << g.ctrl->output();
  const double t_kill = mono_now();
  ::kill(g.ctrl->pid(), SIGKILL);
  Line zero;
  ASSERT_TRUE(first_zero_after(emu.log, t_kill, &zero, 3s)) << g.bridge->output();
  const double latency = zero.mono - t_kill;
  std::printf("%s: controller SIGKILL -> zero velocity at the emulator after %.1f ms wall (%.1f ms robot time)\n",
              name.c_str(), latency * 1e3, latency * 4e3);
  EXPECT_LT(latency, 0.3);
  EXPECT_TRUE(g.bridge->wait_for_output(expected, 2s)) << g.bridge->output();
  std::this_thread::sleep_for(500ms);
  for (const auto& l : read_log(emu.log))  // and it stays stopped
    if (l.kind == "cmd" && l.mono > zero.mono) {
      EXPECT_TRUE(l.zero()) << "moving again at " << l.t;
    }
  g.stop_all();
}

TEST(HardwareGraph, ControllerKilledEmulatorGetsZeroWithin300ms) {
  controller_killed("ctrl_kill", "", ": commanding zero");
}

TEST(HardwareGraph, ControllerKilledIsNoticedByLivelinessAlone) {
  controller_killed("ctrl_kill_liveliness", "--set hardware.command_timeout_periods=100",
                    "wheel_command writer lost liveliness");
}

TEST(HardwareGraph, BridgeKilledRobotStopsByItsOwnTimeout) {
  const std::string dir = fresh_dir("bridge_kill");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  Graph g(dir, emu.port, next_domain());
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  ::kill(g.bridge->pid(), SIGKILL);
  ASSERT_TRUE(g.bridge->wait(5s) != -1);
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  std::vector<Line> log;
  while (!timed_out && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    log = read_log(emu.log);
    timed_out = !log.empty() && log.back().kind == "timeout";
  }
  ASSERT_TRUE(timed_out) << "the emulator never stopped the robot by its timeout";
  ASSERT_GE(log.size(), 2u);
  const Line& last_cmd = log[log.size() - 2];
  ASSERT_EQ(last_cmd.kind, "cmd");
  EXPECT_FALSE(last_cmd.zero()) << "the bridge had been driving";
  const double silent = log.back().t - last_cmd.t;  // robot time
  std::printf("bridge SIGKILL: the robot stopped itself %.1f ms (robot time) after the last command\n", silent * 1e3);
  EXPECT_GE(silent, 0.2);
  EXPECT_LT(silent, 0.3);
  g.stop_all();
}

// CPU seconds (user + system) a process has used, from /proc/<pid>/stat.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));  // after "pid (comm) "
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / ::sysconf(_SC_CLK_TCK);
}

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The robot goes away for 5 s (its emulator killed, the port refusing connections): the
// bridge backs off (under 5 % of one core, from /proc/<pid>/stat), says so once a second,
// the communication fault shows in hardware_status, controller_status and /diagnostics
// (ERROR); when the robot is back the bridge says so and stays latched until reset_fault.
TEST(HardwareGraph, UnreachableRobotKeepsTheBridgeCalmAndTheFaultVisible) {
  const std::string dir = fresh_dir("unreachable");
  auto emu = std::make_unique<Emulator>(dir, "emu");
  ASSERT_GT(emu->port, 0);
  const int port = emu->port;
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, port, domain);
  ASSERT_TRUE(wait_until_moving(emu->log, 20s)) << g.bridge->output();
  const std::string bridge_node = "/omni/hardware";
  ASSERT_TRUE(obs.wait_diagnostic(0, bridge_node, [](const Observer::Diagnostic& d) { return d.level == 0; }, 5s))
      << "no OK /diagnostics from the bridge";
  ::kill(emu->child.pid(), SIGKILL);
  ASSERT_NE(emu->child.wait(5s), -1);
  const size_t from = obs.status_count(), diag_from = obs.diagnostic_count();
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& s) { return s.hardware_fault() == 4; }, 3s))
      << g.bridge->output();
  EXPECT_EQ(obs.last_hardware().fault(), 4) << "communication fault in hardware_status";
  // 5 s without the robot, from 0.5 s after it went: the bridge's CPU over that time.
  std::this_thread::sleep_for(500ms);
  const size_t lines_before = count_of(g.bridge->output(), "robotino_rest: no answer for");
  const double cpu0 = cpu_seconds(g.bridge->pid());
  const auto w0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(4500ms);
  const double cpu = cpu_seconds(g.bridge->pid()) - cpu0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  std::printf("robot unreachable: bridge CPU %.1f %% of one core over %.1f s\n", 100.0 * cpu / wall, wall);
  EXPECT_LT(cpu / wall, 0.05) << g.bridge->output();
  const std::string out = g.bridge->output();
  EXPECT_EQ(count_of(out, "robotino_rest: the robot does not answer"), 1u) << out;
  const size_t summaries = count_of(out, "robotino_rest: no answer for") - lines_before;
  EXPECT_GE(summaries, 3u) << out;  // once a second, not once per failure
  EXPECT_LE(summaries, 6u) << out;
  Observer::Diagnostic d;
  EXPECT_TRUE(obs.wait_diagnostic(diag_from, bridge_node, [](const Observer::Diagnostic& x) { return x.level == 2; }, 2s, &d))
      << "the bridge's /diagnostics is not ERROR while the robot is gone";
  EXPECT_EQ(d.values["link_down"], "true");
  // Back on the same port.
  Child again(kOmni + " robotino-emulator --port " + std::to_string(port) + " --time-scale 4 --command-log " + dir +
                  "/again_cmd.log", dir + "/again_emu.txt");
  ASSERT_TRUE(again.wait_for_output("listening on", 10s)) << again.output();
  ASSERT_TRUE(g.bridge->wait_for_output("robotino_rest: the robot answers again", 5s)) << g.bridge->output();
  EXPECT_NE(g.bridge->output().find("stays latched until reset_fault"), std::string::npos) << g.bridge->output();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(obs.last_hardware().fault(), 4) << "the fault stays latched";
  for (const auto& l : read_log(dir + "/again_cmd.log")) EXPECT_TRUE(l.kind != "cmd" || l.zero()) << "moved while latched";
  const double t_reset = mono_now();
  obs.trigger(*obs.reset);
  EXPECT_TRUE(moving_after(dir + "/again_cmd.log", t_reset, 5s)) << g.bridge->output();
  g.stop_all();
  again.signal(SIGTERM);
  again.wait(5s);
}

// Poses 150 ms (robot time) on their way back from the robot, at a control period of
// 200 ms: many are older than a period when the controller's step uses them. Each is a
// late input, counted in controller_status.deadline_misses and /diagnostics (late_input,
// with the age distribution); the controller's end-of-run summary prints the distribution.
TEST(HardwareGraph, LatePosesAreDeadlineMissesWithTheirAges) {
  const std::string dir = fresh_dir("late");
  Emulator emu(dir, "emu", "--link-latency-ms 150 --link-jitter-ms 10");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain, "", "--set '*.duration=8'");
  ASSERT_EQ(g.ctrl->wait(40s), 0) << g.ctrl->output();
  omni_msgs::msg::ControllerStatus last;
  ASSERT_TRUE(obs.wait_status(0, [](const omni_msgs::msg::ControllerStatus& s) { return s.seq() >= 35; }, 1s, &last));
  EXPECT_GE(last.deadline_misses(), 5u) << g.ctrl->output();
  Observer::Diagnostic d;
  ASSERT_TRUE(obs.wait_diagnostic(0, "/omni/controller", [](const Observer::Diagnostic& x) {
    const auto it = x.values.find("late_input");
    return it != x.values.end() && std::stoul(it->second) >= 5;
  }, 2s, &d)) << g.ctrl->output();
  EXPECT_GT(std::stod(d.values["late_input age_p50_ms"]), 150.0);
  EXPECT_LT(std::stod(d.values["late_input age_p50_ms"]), 450.0);
  EXPECT_GE(std::stod(d.values["late_input age_max_ms"]), std::stod(d.values["late_input age_p99_ms"]));
  static const std::regex summary("/omni/controller: ([0-9]+) poses used, age p50 ([0-9.]+) ms, p99 ([0-9.]+) ms, max ([0-9.]+) ms; ([0-9]+) late");
  std::smatch m;
  const std::string out = g.ctrl->output();
  ASSERT_TRUE(std::regex_search(out, m, summary)) << out;
  EXPECT_GT(std::stod(m[2]), 150.0) << out;
  EXPECT_GE(std::stoul(m[5]), 5u) << out;
  g.stop_all();
}

// Poses 600 ms (robot time) on their way back: the link answers, but every new sample is
// older than the bridge tolerates (robotino.max_pose_age, 0.5 s), so the reads are stale.
// The bridge's /diagnostics is WARN, naming the stale fraction, and not ERROR: the link is up.
TEST(HardwareGraph, StaleReadsMakeTheBridgeWarnWhileTheLinkIsUp) {
  const std::string dir = fresh_dir("stale");
  Emulator emu(dir, "emu", "--link-latency-ms 600");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain);
  Observer::Diagnostic d;
  ASSERT_TRUE(obs.wait_diagnostic(0, "/omni/hardware", [](const Observer::Diagnostic& x) { return x.level == 1; }, 20s, &d))
      << g.bridge->output();
  EXPECT_NE(d.message.find("of the last second's reads were stale"), std::string::npos) << d.message;
  EXPECT_EQ(d.values["link_down"], "false") << d.message;
  EXPECT_GT(std::stoul(d.values["stale_reads"]), 0u) << d.message;
  g.stop_all();
}

// One commander per robot, realtime, on the hardware bridge (issue #28): the four processes
// share a commander token (OMNI_COMMAND_TOKEN, as omni launch hands it out); a raw Fast DDS
// writer outside the middleware offers plausible commands (3000 rpm, the step's seq and
// stamp, the 0.1 s liveliness lease) on every step. They are dropped as foreign_writer, the
// writer is named by GUID, the bridge's /diagnostics goes ERROR listing it, and the run goes
// on with the controller's commands to its end.
TEST(HardwareGraph, ForeignWheelCommandsAreDroppedNamedAndMakeTheBridgeError) {
  const std::string dir = fresh_dir("foreign");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  // 200 periods (10 s of wall clock at time scale 4): under load the raw writer may match
  // the bridge's reader seconds after the run started.
  Graph g(dir, emu.port, domain, "", "--set '*.duration=40'", "OMNI_COMMAND_TOKEN=hardware-graph-test ");
  // The raw writer once the graph's participants exist (see test/graph/test_wire_trust.cpp).
  std::this_thread::sleep_for(1500ms);
  Child raw(env_for(domain) + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 90 --rate 5 --steps 200 wheel_command:drive@every",
            dir + "/raw.txt");
  ASSERT_EQ(g.ctrl->wait(90s), 0) << g.ctrl->output() << g.bridge->output();
  ASSERT_EQ(raw.wait(20s), 0) << raw.output();
  std::smatch m;
  const std::string sent = raw.output();
  ASSERT_TRUE(std::regex_search(sent, m, std::regex("sent wheel_command:drive ([0-9]+)"))) << sent;
  const long forged = std::stol(m[1]);
  EXPECT_GT(forged, 20) << sent;
  EXPECT_TRUE(std::regex_search(g.bridge->output(),
                                std::regex("/omni/hardware: wheel_command from foreign writer [0-9a-f.]+\\|[0-9a-f.]+")))
      << g.bridge->output();
  Observer::Diagnostic d;
  ASSERT_TRUE(obs.wait_diagnostic(0, "/omni/hardware", [](const Observer::Diagnostic& x) {
    return x.level == 2 && x.values.count("wheel_command foreign_writers") > 0;
  }, 3s, &d)) << "the bridge's /diagnostics is not ERROR with the foreign writer\n" << g.bridge->output();
  EXPECT_GE(std::stol(d.values["/omni/wheel_command foreign_writer"]), 1) << d.message;
  EXPECT_GE(std::stol(d.values["/omni/wheel_command accepted"]), 1) << d.message;  // the controller commands
  g.stop_all();
  // Every forged command the bridge received was refused (the last few may come after its end).
  const std::string bridge_out = g.bridge->output();
  ASSERT_TRUE(std::regex_search(bridge_out, m,
                                std::regex("/omni/hardware input /omni/wheel_command: ([0-9]+) accepted.*foreign_writer ([0-9]+)")))
      << bridge_out;
  EXPECT_GE(std::stol(m[1]), 50) << m[0];
  EXPECT_GE(std::stol(m[2]), forged - 10) << m[0];
}

// Several commanders on the hardware bridge (issue #28): the controller (priority 0) and a
// teleop commander as a safety stop (priority 10), with their tokens and the table as omni
// launch hands them out. While the test publishes zero Twists on /omni/cmd_vel the robot gets
// zero commands only; after them, the controller drives it again.
TEST(HardwareGraph, ASafetyCommanderStopsTheRobotOverTheControllerAndHandsItBack) {
  const std::string dir = fresh_dir("commanders");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  const std::string table = "OMNI_COMMANDERS='controller=0,0,hw/controller;safety=10,0.4,hw/safety' ";
  Graph g(dir, emu.port, domain, "", "--set '*.duration=60'", table + "OMNI_COMMAND_TOKEN=hw/controller ");
  Child safety(table + "OMNI_COMMAND_TOKEN=hw/safety " + env_for(domain) + kOmni + " run teleop --params " + kSrc +
                   "/config/robotino.yaml --set '*.time_scale=4' --set '*.duration=60'",
               dir + "/safety.txt");
  ASSERT_TRUE(wait_until_moving(emu.log, 30s)) << g.bridge->output();
  core::ContextOptions options;
  options.domain_id = domain;
  options.profile_file = OMNI_LOOPBACK_PROFILE;
  options.participant_name = "safety_monitor_test";
  core::Context ctx(options);
  auto cmd_vel = ctx.create_publisher<geometry_msgs::msg::Twist>(core::dds_topic_name("/omni", "cmd_vel"));
  ASSERT_TRUE(cmd_vel->wait_for_subscriptions(1, 10s));
  // 3 s of wall clock (12 s of robot time) of zero Twists, every 50 ms.
  const double stop_from = mono_now();
  while (mono_now() < stop_from + 3.0) {
    cmd_vel->publish(geometry_msgs::msg::Twist{});
    std::this_thread::sleep_for(50ms);
  }
  const double stop_to = mono_now();
  std::this_thread::sleep_for(2500ms);
  g.stop_all();
  safety.signal(SIGTERM);
  safety.wait(10s);
  int zero = 0, nonzero = 0, after = 0;
  for (const auto& l : read_log(emu.log)) {
    if (l.kind != "cmd") continue;
    // From 0.5 s after the first Twist (the safety node's first command, a period, the
    // bridge's resend) to the last.
    if (l.mono >= stop_from + 0.5 && l.mono <= stop_to) (l.zero() ? zero : nonzero) += 1;
    // 0.5 s of wall clock after the last: the safety node's timeout, its hold, a period.
    if (l.mono >= stop_to + 0.8 && !l.zero()) ++after;
  }
  std::printf("robot commands during the stop: %d zero, %d not; after it: %d not zero\n", zero, nonzero, after);
  EXPECT_GT(zero, 20) << g.bridge->output();
  EXPECT_EQ(nonzero, 0) << "the robot was driven during the stop\n" << g.bridge->output();
  EXPECT_GT(after, 10) << "the controller did not drive the robot again\n" << g.bridge->output();
  const std::string out = g.bridge->output();
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/hardware: step [0-9]+: commander 'safety' \\(priority 10\\) drives the robot, after controller")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/hardware: step [0-9]+: commander 'controller' \\(priority 0\\) drives the robot, after safety")))
      << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/hardware commanders controller \\(0\\), safety \\(10\\): preempted ([0-9]+), takeovers 2, driving: controller")))
      << out;
  std::printf("%s\n", m[0].str().c_str());
  EXPECT_GE(std::stoi(m[1]), 10) << m[0];  // 3 s at 5 Hz x 4: about 60
}

// A Wi-Fi link, 40 ms each way with 7 ms jitter (round trips of 80 +- 10 ms, one in a
// hundred messages lost): the move to the start arrives and the run starts.
TEST(HardwareGraph, MoveToStartArrivesOverA80msRoundTripLink) {
  const std::string dir = fresh_dir("move_wifi");
  Emulator emu(dir, "emu", "--initial-pose 0.6,0.1,-1.3 --link-latency-ms 40 --link-jitter-ms 7 --link-drop-rate 0.01");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain, "--set hardware.move_to_start.enabled=true --set hardware.initial_pose=odometry",
          "--set '*.duration=4'");
  ASSERT_TRUE(g.bridge->wait_for_output("move_to_start: arrived", 30s)) << g.bridge->output();
  ASSERT_EQ(g.ctrl->wait(30s), 0) << g.ctrl->output();
  const MoveSummary m = move_summary(g.bridge->output());
  ASSERT_TRUE(m.found) << g.bridge->output();
  std::printf("move to the start over an 80 ms round trip link: %.2f s robot time, final error %.1f mm, %.4f rad\n",
              m.seconds, m.error_mm, m.error_rad);
  EXPECT_LT(m.error_mm, 10.0);
  EXPECT_LT(m.error_rad, 0.02);
  EXPECT_EQ(g.bridge->output().find("fault communication"), std::string::npos) << g.bridge->output();
  ASSERT_TRUE(obs.wait_status(0, [](const omni_msgs::msg::ControllerStatus& s) { return s.seq() >= 15; }, 2s))
      << "the run did not go on after the move";
  g.stop_all();
}

TEST(HardwareGraph, EstopLatchesUntilResetAndSigtermStops) {
  const std::string dir = fresh_dir("estop");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Graph g(dir, emu.port, domain);
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  const double t_estop = publish_trigger(domain, "estop");
  ASSERT_GT(t_estop, 0.0);
  // Stopped within 0.3 s (by the latch, or by the bridge's watchdog first when a starved
  // process sent no command in time), and from the latch's zero on, nothing but zeros.
  Line stopped, zero;
  ASSERT_TRUE(first_zero_after(emu.log, t_estop, &stopped, 3s)) << g.bridge->output();
  EXPECT_LT(stopped.mono - t_estop, 0.3);
  ASSERT_TRUE(latched_zero_after(emu.log, t_estop, &zero, 3s)) << g.bridge->output();
  EXPECT_TRUE(g.bridge->wait_for_output("fault estop", 2s)) << g.bridge->output();
  std::this_thread::sleep_for(800ms);  // the controller keeps commanding: the latch holds
  const double t_check = mono_now();
  for (const auto& l : read_log(emu.log))
    if (l.kind == "cmd" && l.mono > zero.mono) {
      EXPECT_TRUE(l.zero()) << "moved while latched at " << l.t;
    }
  publish_trigger(domain, "reset_fault");
  bool resumed = false;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (!resumed && std::chrono::steady_clock::now() < deadline) {
    for (const auto& l : read_log(emu.log)) resumed = resumed || (l.kind == "cmd" && l.mono > t_check && !l.zero());
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(resumed) << "reset_fault did not resume driving: " << g.bridge->output();
  // SIGTERM: the bridge deactivates and sends zero before it exits.
  const double t_term = mono_now();
  g.bridge->signal(SIGTERM);
  EXPECT_EQ(g.bridge->wait(10s), 128 + SIGTERM) << g.bridge->output();
  const auto log = read_log(emu.log);
  ASSERT_FALSE(log.empty());
  const Line* last_cmd = nullptr;
  for (const auto& l : log)
    if (l.kind == "cmd") last_cmd = &l;
  ASSERT_NE(last_cmd, nullptr);
  EXPECT_TRUE(last_cmd->zero()) << "the last command before exit must be zero";
  EXPECT_GE(last_cmd->mono, t_term);
  EXPECT_NE(g.bridge->output().find("/omni/hardware hardware: fault"), std::string::npos) << g.bridge->output();
  g.stop_all();
}

TEST(HardwareGraph, PaperCircleAt5HzAgainstTheEmulator) {
  const std::string dir = fresh_dir("circle");
  run_command("mkdir -p " + dir + "/conventional " + dir + "/intelligent");
  // robot_realtime.yaml moves to the start (0.5, 0, -pi/2) first: the first robot already
  // stands there (nothing to do), the second is off by 0.53 m and 0.97 rad.
  Emulator emu_c(dir, "conv", "--initial-pose 0.5,0,-1.5707963267948966"), emu_i(dir, "intel", "--initial-pose 0.9,0.35,-0.6");
  ASSERT_GT(emu_c.port, 0);
  ASSERT_GT(emu_i.port, 0);
  // 60 s of robot time at 4x: 15 s each, one after the other (on two cores, two graphs
  // side by side jitter each other by tens of ms, i.e. a large part of a 50 ms period).
  const std::string launch = kOmni + " launch " + kSrc + "/bringup/robot_realtime.yaml --arg time_scale=4";
  Child conv(env_for(next_domain()) + launch + " --arg controller=conventional --arg robot_port=" +
                 std::to_string(emu_c.port) + " --log-dir " + dir + "/conventional", dir + "/conv.txt");
  ASSERT_EQ(conv.wait(90s), 0) << conv.output();
  Child intel(env_for(next_domain()) + launch + " --arg controller=intelligent --arg robot_port=" +
                  std::to_string(emu_i.port) + " --log-dir " + dir + "/intelligent", dir + "/intel.txt");
  ASSERT_EQ(intel.wait(90s), 0) << intel.output();
  expect_move_to_start(conv.output(), emu_c.log, "computed torque run (already there)", 0);
  EXPECT_LT(move_summary(conv.output()).seconds, 0.2) << "already on the start: step 0 at once";
  EXPECT_LT(move_summary(conv.output()).distance, 0.001);
  expect_move_to_start(intel.output(), emu_i.log, "intelligent run", 100);
  const auto log_c = scenario::read_log(dir + "/conventional/omni.log"), log_i = scenario::read_log(dir + "/intelligent/omni.log");
  for (const auto* log : {&log_c, &log_i}) {  // step 0 found the robot on the reference's start
    ASSERT_FALSE(log->empty());
    const auto& row = log->front();
    EXPECT_EQ(row[scenario::col::t], 0.0);
    EXPECT_LT(std::hypot(row[scenario::col::q] - row[scenario::col::q_d], row[scenario::col::q + 1] - row[scenario::col::q_d + 1]), 0.012);
    EXPECT_LT(std::abs(row[scenario::col::q + 2] - row[scenario::col::q_d + 2]), 0.025);
  }
  const auto c = bringup::compute_metrics(log_c, 30, 60);
  const auto i = bringup::compute_metrics(log_i, 30, 60);
  EXPECT_GE(c.samples, 120);  // most of the 150 periods of 30..60 s were controlled
  EXPECT_GE(i.samples, 120);
  for (int k = 0; k < 3; ++k) EXPECT_LT(i.sum_abs[k], 0.2 * c.sum_abs[k]) << "coordinate " << k;
  std::printf("circle at 0.2 s against the emulator, E(30..60 s): computed torque %.2f %.2f %.2f, intelligent %.2f %.2f %.2f\n",
              c.sum_abs[0], c.sum_abs[1], c.sum_abs[2], i.sum_abs[0], i.sum_abs[1], i.sum_abs[2]);
  const auto r = run_command(kOmni + " report " + dir + "/conventional/omni.log " + dir + "/intelligent/omni.log");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("E_phi"), std::string::npos) << r.output;
  // The bridge accounted for its hardware at the end of each run.
  EXPECT_NE(intel.output().find("/omni/hardware hardware: fault none"), std::string::npos) << intel.output();
}

TEST(HardwareGraph, MoveToStartPausesOnEstopAndStartsTheClockOnlyWhenThere) {
  const std::string dir = fresh_dir("move");
  Emulator emu(dir, "emu", "--initial-pose -0.1,0.3,0.5");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain, "--set hardware.move_to_start.enabled=true --set hardware.initial_pose=odometry");
  ASSERT_TRUE(g.bridge->wait_for_output("move_to_start: from", 20s)) << g.bridge->output();
  ASSERT_TRUE(obs.estop->wait_for_subscriptions(1, 10s));  // the move lasts 4 s of wall clock
  ASSERT_TRUE(wait_until_moving(emu.log, 10s)) << g.bridge->output();
  // An estop during the move: zero at once, latched; no step 0 meanwhile.
  const double t_estop = obs.trigger(*obs.estop);
  // Stopped within 0.3 s (by the latch, or first by the watchdog: see latched_zero_after),
  // and from the latch's zero on, nothing but zeros.
  Line stopped, zero;
  ASSERT_TRUE(first_zero_after(emu.log, t_estop, &stopped, 3s)) << g.bridge->output();
  EXPECT_LT(stopped.mono - t_estop, 0.3);
  ASSERT_TRUE(latched_zero_after(emu.log, t_estop, &zero, 3s)) << g.bridge->output();
  std::this_thread::sleep_for(500ms);
  for (const auto& l : read_log(emu.log))
    if (l.kind == "cmd" && l.mono > zero.mono) {
      EXPECT_TRUE(l.zero()) << "moved while latched at " << l.t;
    }
  EXPECT_EQ(obs.status_count(), 0u) << "the controller ran before step 0";
  const auto h = obs.last_hardware();
  EXPECT_EQ(h.phase(), 1) << "moving to the start";
  EXPECT_EQ(h.fault(), 3) << "estop latched";
  EXPECT_TRUE(g.bridge->wait_for_output("paused by fault estop", 1s)) << g.bridge->output();
  // Reset: planned again from where it stopped, arrives, and only then does the graph run.
  const double t_reset = mono_now();
  obs.trigger(*obs.reset);
  ASSERT_TRUE(g.bridge->wait_for_output("move_to_start: arrived", 30s)) << g.bridge->output();
  ASSERT_TRUE(obs.wait_status(0, [](const omni_msgs::msg::ControllerStatus&) { return true; }, 5s))
      << "no controller status after the move";
  const MoveSummary s = move_summary(g.bridge->output());
  ASSERT_TRUE(s.found) << g.bridge->output();
  EXPECT_GT(s.mono, t_reset);
  expect_move_to_start(g.bridge->output(), emu.log, "move interrupted by an estop", 100);
  const std::regex plan("move_to_start: from");
  const std::string out = g.bridge->output();
  EXPECT_EQ(std::distance(std::sregex_iterator(out.begin(), out.end(), plan), std::sregex_iterator()), 2) << out;
  {
    std::lock_guard<std::mutex> lock(obs.mutex);
    ASSERT_FALSE(obs.statuses.empty());
    EXPECT_EQ(obs.statuses.front().seq(), 0u);
    EXPECT_LT(std::abs(obs.statuses.front().q_err()[0]), 0.012);
    EXPECT_LT(std::abs(obs.statuses.front().q_err()[1]), 0.012);
    EXPECT_LT(std::abs(obs.statuses.front().q_err()[2]), 0.025);
  }
  EXPECT_EQ(obs.last_hardware().phase(), 2);
  g.stop_all();
}

TEST(HardwareGraph, BumperEstopAndHttp500ReachControllerStatusLatchedUntilReset) {
  const std::string dir = fresh_dir("status");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain);
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  ASSERT_TRUE(obs.wait_status(0, [](const omni_msgs::msg::ControllerStatus& s) { return s.hardware_fault() == 0; }, 5s));
  // Two HTTP 500 answers on the odometry: counted and never used, below
  // max_consecutive_failures (3), so no fault.
  omni_msgs::msg::ControllerStatus s;
  size_t from = obs.status_count();
  inject(emu.port, R"({"kind": "status500", "endpoint": "odometry", "count": 2})");
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_errors() >= 2; },
                              3s, &s)) << g.bridge->output();
  EXPECT_EQ(s.hardware_fault(), 0);
  // The bridge's hardware_status reaches this observer directly and the controller, whose
  // status above counts them, too: two writers, so no order between the two topics here
  // (DDS orders each writer's samples only). Wait for it instead of expecting it first.
  for (int i = 0; i < 200 && obs.last_hardware().http_errors() < 2u; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_GE(obs.last_hardware().http_errors(), 2u);
  // The bumper, pressed for 0.4 s robot time: zero, and fault 1 in every status after.
  const double t_bumper = mono_now();
  from = obs.status_count();
  inject(emu.port, R"({"kind": "bumper", "endpoint": "bumper", "duration": 0.4})");
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 1; },
                              3s)) << g.bridge->output();
  Line zero;
  ASSERT_TRUE(latched_zero_after(emu.log, t_bumper, &zero, 3s));
  std::this_thread::sleep_for(600ms);  // released after 0.1 s wall: the latch holds
  from = obs.status_count();
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus&) { return true; }, 2s, &s));
  EXPECT_EQ(s.hardware_fault(), 1) << "bumper fault latched";
  EXPECT_GE(s.hardware_errors(), 2u);
  EXPECT_GE(obs.last_hardware().bumper_stops(), 1u);
  for (const auto& l : read_log(emu.log))
    if (l.kind == "cmd" && l.mono > zero.mono) {
      EXPECT_TRUE(l.zero()) << "moved while latched at " << l.t;
    }
  // /omni/reset_fault clears it and the robot drives again.
  double t_reset = mono_now();
  from = obs.status_count();
  obs.trigger(*obs.reset);
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 0; }, 3s));
  EXPECT_TRUE(moving_after(emu.log, t_reset, 3s)) << g.bridge->output();
  // The emergency stop latches as fault 3, cleared the same way.
  from = obs.status_count();
  obs.trigger(*obs.estop);
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 3; }, 3s));
  EXPECT_EQ(obs.last_hardware().estops(), 1u);
  t_reset = mono_now();
  from = obs.status_count();
  obs.trigger(*obs.reset);
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 0; }, 3s));
  EXPECT_TRUE(moving_after(emu.log, t_reset, 3s)) << g.bridge->output();
  g.stop_all();
}

TEST(HardwareGraph, LifecycleDeactivateActivateOverDdsClearsALatchedEstop) {
  const std::string dir = fresh_dir("lifecycle");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain);
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  size_t from = obs.status_count();
  obs.trigger(*obs.estop);
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 3; }, 3s));
  std::this_thread::sleep_for(400ms);
  const double t_latched = mono_now();
  EXPECT_FALSE(moving_after(emu.log, t_latched - 0.3, 300ms)) << "moving while latched";
  // deactivate (4) then activate (3) on /omni/hardware/lifecycle, from this process.
  obs.transition(4);
  ASSERT_TRUE(g.bridge->wait_for_output("/omni/hardware: lifecycle transition 4: now inactive", 3s)) << g.bridge->output();
  obs.transition(3);
  ASSERT_TRUE(g.bridge->wait_for_output("/omni/hardware: lifecycle transition 3: now active", 3s)) << g.bridge->output();
  EXPECT_TRUE(moving_after(emu.log, t_latched, 5s)) << "not moving after deactivate/activate: " << g.bridge->output();
  from = obs.status_count();
  ASSERT_TRUE(obs.wait_status(from, [](const omni_msgs::msg::ControllerStatus& x) { return x.hardware_fault() == 0; }, 3s));
  // A transition that is not valid from the state is refused and changes nothing.
  obs.transition(3);
  EXPECT_TRUE(g.bridge->wait_for_output("lifecycle transition 3 refused: activate needs inactive, it is active", 3s))
      << g.bridge->output();
  EXPECT_TRUE(moving_after(emu.log, mono_now(), 3s));
  g.stop_all();
}

TEST(HardwareGraph, MoveToStartNotThereInTimeStopsAndLatches) {
  // 0.5 m to go and a budget of 1 s: the move cannot make it, so the bridge stops the robot,
  // latches fault 5 (move_to_start) and never starts the clock.
  const std::string dir = fresh_dir("move_timeout");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Observer obs(domain);
  Graph g(dir, emu.port, domain,
          "--set hardware.move_to_start.enabled=true --set hardware.initial_pose=odometry "
          "--set hardware.move_to_start.timeout=1.0");
  ASSERT_TRUE(g.bridge->wait_for_output("move_to_start: not within tolerance after 1 s", 20s)) << g.bridge->output();
  const double t_fault = mono_now();
  Line zero;
  ASSERT_TRUE(latched_zero_after(emu.log, t_fault - 0.05, &zero, 3s)) << g.bridge->output();
  std::this_thread::sleep_for(500ms);
  for (const auto& l : read_log(emu.log))
    if (l.kind == "cmd" && l.mono > zero.mono) {
      EXPECT_TRUE(l.zero()) << "moved after the timeout at " << l.t;
    }
  // The bridge publishes its status every period. This observer's reader may match the
  // bridge's writer only after the fault (nothing waited for it: it saw no status at all
  // once in three -j2 runs of these tests, 21:55); its first status then carries the latch.
  for (int i = 0; i < 500 && obs.last_hardware().fault() != 5; ++i) std::this_thread::sleep_for(10ms);
  const auto h = obs.last_hardware();
  EXPECT_EQ(h.fault(), 5);
  EXPECT_EQ(h.phase(), 1);
  EXPECT_GT(std::hypot(h.move_to_start_error()[0], h.move_to_start_error()[1]), 0.3);
  EXPECT_EQ(obs.status_count(), 0u) << "the controller ran without step 0";
  g.stop_all();
}
