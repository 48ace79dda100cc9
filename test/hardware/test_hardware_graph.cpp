// The whole graph against the Robotino emulator, every part its own process, DDS on
// loopback in a domain of its own, HTTP on 127.0.0.1, time_scale 4: the controller dies
// (the bridge's watchdog zeroes), the bridge dies (the robot's own 200 ms timeout stops
// it), an estop message latches until reset_fault, SIGTERM zeroes, and the paper's circle
// at 0.2 s through the graph (intelligent vs computed torque, Table 1 of the run).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "omni/bringup/report.hpp"
#include "omni/core/messages.hpp"
#include "omni/core/transport.hpp"

using namespace omni;
using omni::test::Child;
using omni::test::run_command;
using namespace std::chrono_literals;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;

int next_domain() {
  static std::atomic<int> counter{0};
  return 100 + (static_cast<int>(::getpid()) * 7 + 13 + counter++) % 120;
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
  Emulator(const std::string& dir, const std::string& name) : log(dir + "/" + name + "_cmd.log"),
      child(kOmni + " robotino-emulator --port 0 --time-scale 4 --command-log " + log, dir + "/" + name + "_emu.txt") {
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

// The four components as separate `omni run` processes against an emulator.
struct Graph {
  Graph(const std::string& dir, int port, int domain) {
    const std::string common = " --params " + kSrc + "/config/robotino.yaml --set '*.time_scale=4'";
    const std::string env = env_for(domain);
    bridge = std::make_unique<Child>(env + kOmni + " run robot_bridge" + common +
                                         " --set hardware.robotino.port=" + std::to_string(port), dir + "/bridge.txt");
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

void publish_trigger(int domain, const std::string& topic) {
  core::ContextOptions co;
  co.domain_id = domain;
  co.profile_file = OMNI_LOOPBACK_PROFILE;
  co.participant_name = "hw_test_" + topic;
  core::Context ctx(co);
  auto pub = ctx.create_publisher<omni_msgs::msg::Trigger>(core::dds_topic_name("/omni", topic));
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 10s)) << topic << " has no subscriber";
  omni_msgs::msg::Trigger t;
  t.seq(1);
  pub->publish(t);
  pub->wait_for_acknowledgments(2000ms);
}
}  // namespace

TEST(HardwareGraph, ControllerKilledEmulatorGetsZeroWithin300ms) {
  const std::string dir = fresh_dir("ctrl_kill");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  Graph g(dir, emu.port, next_domain());
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  ASSERT_EQ(g.ctrl->wait(1ms), -1) << "controller ended early: " << g.ctrl->output();
  const double t_kill = mono_now();
  ::kill(g.ctrl->pid(), SIGKILL);
  Line zero;
  ASSERT_TRUE(first_zero_after(emu.log, t_kill, &zero, 3s)) << g.bridge->output();
  const double latency = zero.mono - t_kill;
  std::printf("controller SIGKILL -> zero velocity at the emulator after %.1f ms wall (%.1f ms robot time)\n",
              latency * 1e3, latency * 4e3);
  EXPECT_LT(latency, 0.3);
  EXPECT_TRUE(g.bridge->wait_for_output("no fresh wheel command", 2s)) << g.bridge->output();
  std::this_thread::sleep_for(500ms);
  for (const auto& l : read_log(emu.log))  // and it stays stopped
    if (l.kind == "cmd" && l.mono > zero.mono) EXPECT_TRUE(l.zero()) << "moving again at " << l.t;
  g.stop_all();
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

TEST(HardwareGraph, EstopLatchesUntilResetAndSigtermStops) {
  const std::string dir = fresh_dir("estop");
  Emulator emu(dir, "emu");
  ASSERT_GT(emu.port, 0);
  const int domain = next_domain();
  Graph g(dir, emu.port, domain);
  ASSERT_TRUE(wait_until_moving(emu.log, 20s)) << g.bridge->output();
  const double t_estop = mono_now();
  publish_trigger(domain, "estop");
  Line zero;
  ASSERT_TRUE(first_zero_after(emu.log, t_estop, &zero, 3s)) << g.bridge->output();
  EXPECT_LT(zero.mono - t_estop, 0.3);
  EXPECT_TRUE(g.bridge->wait_for_output("fault estop", 2s)) << g.bridge->output();
  std::this_thread::sleep_for(800ms);  // the controller keeps commanding: the latch holds
  const double t_check = mono_now();
  for (const auto& l : read_log(emu.log))
    if (l.kind == "cmd" && l.mono > zero.mono) EXPECT_TRUE(l.zero()) << "moved while latched at " << l.t;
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
  Emulator emu_c(dir, "conv"), emu_i(dir, "intel");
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
  const auto c = bringup::compute_metrics(bringup::read_log(dir + "/conventional/omni.log"), 30, 60);
  const auto i = bringup::compute_metrics(bringup::read_log(dir + "/intelligent/omni.log"), 30, 60);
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
