// The graph gives the direct runner's results, byte for byte, in one container and in
// four processes; a monitor in another process sees every sample in order.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "omni_graph_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf '" + d + "' && mkdir -p '" + d + "'");
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class GraphEquivalence : public ::testing::TestWithParam<std::string> {};

TEST_P(GraphEquivalence, DirectContainerAndProcessesGiveByteIdenticalLogs) {
  const std::string controller = GetParam();
  const std::string dir = fresh_dir(controller);
  auto r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --controller " + controller + " --log " + dir + "/direct.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  run_command("mkdir -p " + dir + "/container " + dir + "/processes");
  r = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_container.yaml --arg controller=" + controller +
                  " --log-dir " + dir + "/container");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --arg controller=" + controller +
                  " --log-dir " + dir + "/processes");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const std::string direct = slurp(dir + "/direct.log");
  ASSERT_GT(direct.size(), 100000u);
  EXPECT_TRUE(direct == slurp(dir + "/container/omni.log")) << "container log differs from the direct runner's";
  EXPECT_TRUE(direct == slurp(dir + "/processes/omni.log")) << "multi-process log differs from the direct runner's";
  // The same holds on the hardware-like path (wheel-speed plant, sliding-mode observer),
  // with the components started by hand as separate `omni run` processes.
  const std::string hw = " --set plant.model=wheel_speed --set observer.type=sliding_mode --set controller.type=" + controller;
  r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + hw + " --log " + dir + "/direct_hw.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  run_command("mkdir -p " + dir + "/hw");
  const std::string env = graph_env();
  std::string cmd;
  for (const char* c : {"trajectory", "plant", "observer", "controller"})
    cmd += env + kOmni + " run " + c + " --params " + kPaper + hw + " --log-dir " + dir + "/hw & ";
  r = run_command("(" + cmd + "wait)");
  EXPECT_TRUE(slurp(dir + "/direct_hw.log") == slurp(dir + "/hw/omni.log")) << r.output;
}

INSTANTIATE_TEST_SUITE_P(Controllers, GraphEquivalence, ::testing::Values("intelligent", "conventional", "intelligent_robust"));

// Both dispatch modes (OMNI_DISPATCH: receive, the default, and executor) across processes
// over the default transport (shared memory): the same log, and every component's
// end-of-run wait for its readers' acknowledgements succeeds. Under dispatch on receive
// that wait once ran inside the callback that ended the run, on Fast DDS's receive thread,
// which then could not take in the ACKNACKs it waited for: every process ran into the 2 s
// timeout (and warned, as checked here).
class DispatchModes : public ::testing::TestWithParam<std::string> {};

TEST_P(DispatchModes, AcrossProcessesGiveTheIdenticalLogAndEveryAcknowledgement) {
  const std::string dir = fresh_dir("dispatch_" + GetParam());
  auto r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --log " + dir + "/direct.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  run_command("mkdir -p " + dir + "/processes");
  r = run_command(graph_env() + "OMNI_DISPATCH=" + GetParam() + " " + kOmni + " launch " + kSrc +
                  "/bringup/paper_processes.yaml --log-dir " + dir + "/processes");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("not acknowledged"), std::string::npos) << r.output;
  const std::string direct = slurp(dir + "/direct.log");
  ASSERT_GT(direct.size(), 100000u);
  EXPECT_TRUE(direct == slurp(dir + "/processes/omni.log")) << "multi-process log differs from the direct runner's";
}

INSTANTIATE_TEST_SUITE_P(Dispatch, DispatchModes, ::testing::Values("receive", "executor"));

// Lockstep deadlines count in simulation time: a participant slowed down on the wall clock
// (the observer process frozen with SIGSTOP for 250 ms out of every 400 ms, longer than the
// 200 ms retransmission period, so steps are retransmitted too) changes when steps happen,
// never what they compute. No wall-clock DDS deadline is armed in lockstep.
TEST(LockstepTime, SlowedParticipantGivesTheIdenticalLog) {
  const std::string dir = fresh_dir("slowed");
  auto r = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --controller intelligent --log " + dir + "/direct.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string env = graph_env();
  const std::string common = " --params " + kPaper + " --set controller.type=intelligent --set plant.lockstep.max_speed=30";
  Child plant(env + kOmni + " run plant" + common, dir + "/plant.txt");
  Child traj(env + kOmni + " run trajectory" + common, dir + "/traj.txt");
  Child obs(env + kOmni + " run observer" + common, dir + "/obs.txt");
  Child ctrl(env + kOmni + " run controller" + common + " --log-dir " + dir, dir + "/ctrl.txt");
  int freezes = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (ctrl.wait(std::chrono::milliseconds(150)) == -1 && std::chrono::steady_clock::now() < deadline) {
    obs.signal(SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    obs.signal(SIGCONT);
    ++freezes;
  }
  obs.signal(SIGCONT);
  ASSERT_EQ(ctrl.wait(std::chrono::seconds(10)), 0) << ctrl.output();
  for (Child* c : {&plant, &traj, &obs}) EXPECT_EQ(c->wait(std::chrono::seconds(10)), 0) << c->output();
  EXPECT_GE(freezes, 3) << "the run ended before the observer was slowed";
  const std::string direct = slurp(dir + "/direct.log");
  ASSERT_GT(direct.size(), 100000u);
  EXPECT_TRUE(direct == slurp(dir + "/omni.log")) << "a slowed observer changed the lockstep log";
  std::printf("observer frozen %d times for 250 ms: log identical\n", freezes);
}

TEST(GraphMonitor, AnotherProcessReceivesEverySampleInOrder) {
  const std::string dir = fresh_dir("monitor");
  const std::string env = graph_env();
  Child monitor(env + std::string(OMNI_GRAPH_MONITOR) + " /omni 600 60", dir + "/monitor.txt");
  ASSERT_TRUE(monitor.wait_for_output("ready", std::chrono::seconds(10)));
  // The simulator waits for two clock readers: the trajectory and the monitor.
  const auto r = run_command(env + kOmni + " container --params " + kPaper +
                             " --set plant.lockstep.min_clock_subscribers=2 --component trajectory --component plant"
                             " --component observer --component controller --log-dir " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(monitor.wait(std::chrono::seconds(30)), 0) << monitor.output();
  const std::string out = monitor.output();
  EXPECT_NE(out.find("MONITOR OK"), std::string::npos) << out;
  EXPECT_NE(out.find("controller_status  received 600"), std::string::npos) << out;
}

}  // namespace
