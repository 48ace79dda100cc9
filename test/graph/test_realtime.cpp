// Realtime mode: the paper's scenario on the wall clock (2x faster than real time) across
// four processes tracks like the lockstep run and reports its deadline misses.
#include <gtest/gtest.h>

#include <signal.h>

#include <fstream>
#include <memory>
#include <thread>
#include <algorithm>
#include <iterator>
#include <random>
#include <regex>
#include <sstream>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"
#include "omni/bringup/report.hpp"

using namespace omni;
using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;

std::string scenario_40s(const std::string& dir) {
  std::ifstream in(kSrc + "/config/paper_scenario.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("duration: 60.0"), 14, "duration: 40.0");
  const std::string path = dir + "/paper_40s.yaml";
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(Realtime, PaperScenarioAcrossProcessesTracksLikeLockstep) {
  const std::string dir = ::testing::TempDir() + "omni_realtime_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir + "/conventional " + dir + "/intelligent");
  const std::string params = scenario_40s(dir);
  // Both controllers at once, each graph in its own DDS domain: 40 s of robot time in 20 s.
  Child conv(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_realtime.yaml --arg controller=conventional"
             " --arg time_scale=2 --arg params=" + params + " --log-dir " + dir + "/conventional", dir + "/conv.txt");
  Child intel(graph_env(1) + kOmni + " launch " + kSrc + "/bringup/paper_realtime.yaml --arg controller=intelligent"
              " --arg time_scale=2 --arg params=" + params + " --log-dir " + dir + "/intelligent", dir + "/intel.txt");
  ASSERT_EQ(conv.wait(std::chrono::seconds(60)), 0) << conv.output();
  ASSERT_EQ(intel.wait(std::chrono::seconds(60)), 0) << intel.output();
  for (const Child* c : {&conv, &intel}) {
    // Each run accounts for its deadlines, per component and topic, at the end.
    EXPECT_NE(c->output().find("/omni/controller inputs: "), std::string::npos) << c->output();
    EXPECT_NE(c->output().find("/omni/plant wheel_command: "), std::string::npos) << c->output();
    EXPECT_NE(c->output().find(" deadline misses"), std::string::npos) << c->output();
  }
  auto r = run_command(kOmni + " simulate --quiet --scenario " + params + " --controller conventional --log " + dir + "/lockstep_conv.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto lockstep = bringup::compute_metrics(scenario::read_log(dir + "/lockstep_conv.log"), 20, 40);
  const auto rt_conv = bringup::compute_metrics(scenario::read_log(dir + "/conventional/omni.log"), 20, 40);
  const auto rt_intel = bringup::compute_metrics(scenario::read_log(dir + "/intelligent/omni.log"), 20, 40);
  EXPECT_GT(rt_conv.samples, 150);  // most of the 200 periods of 20..40 s were controlled
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rt_conv.sum_abs[i], lockstep.sum_abs[i], 0.10 * lockstep.sum_abs[i]) << "coordinate " << i;
    EXPECT_LT(rt_intel.sum_abs[i], 0.10 * rt_conv.sum_abs[i]) << "coordinate " << i;
  }
  std::printf("realtime E(20..40 s): conventional %.3f %.3f %.3f (lockstep %.3f %.3f %.3f), intelligent %.4f %.4f %.4f\n",
              rt_conv.sum_abs[0], rt_conv.sum_abs[1], rt_conv.sum_abs[2], lockstep.sum_abs[0], lockstep.sum_abs[1],
              lockstep.sum_abs[2], rt_intel.sum_abs[0], rt_intel.sum_abs[1], rt_intel.sum_abs[2]);
}

TEST(Realtime, PlantStopsTheRobotWhenTheControllerDies) {
  // SIGKILL the controller process mid-run: the simulator commands zero when the
  // wheel_command writer loses its DDS liveliness (lease 0.1 s), within 0.3 s. The
  // watchdog is set to 100 periods (2.5 s at 4x), so only liveliness can explain the stop.
  // A controller started again resumes the graph; nothing else is restarted.
  const std::string dir = ::testing::TempDir() + "omni_watchdog_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string params = scenario_40s(dir);
  const std::string env = graph_env();
  const std::string common =
      " --params " + params + " --set '*.time_mode=realtime' --set '*.time_scale=4' --set '*.watchdog_periods=100'";
  Child plant(env + kOmni + " run plant" + common, dir + "/plant.txt");
  Child traj(env + kOmni + " run trajectory" + common, dir + "/traj.txt");
  Child obs(env + kOmni + " run observer" + common, dir + "/obs.txt");
  auto ctrl = std::make_unique<Child>(env + kOmni + " run controller" + common, dir + "/ctrl.txt");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_EQ(ctrl->wait(std::chrono::milliseconds(1)), -1) << "controller ended early: " << ctrl->output();
  ::kill(ctrl->pid(), SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(plant.wait_for_output("wheel_command writer lost liveliness", std::chrono::seconds(2))) << plant.output();
  const double to_zero = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(to_zero, 0.3) << "zero " << to_zero << " s after the kill";
  EXPECT_EQ(plant.output().find("no wheel command for"), std::string::npos) << "the watchdog, not liveliness\n" << plant.output();
  ctrl->wait(std::chrono::seconds(1));
  ctrl.reset();
  // The controller comes back (a new process, no --resume): the plant follows its commands
  // again, the trajectory and the observer never stopped.
  Child ctrl2(env + kOmni + " run controller" + common, dir + "/ctrl2.txt");
  EXPECT_TRUE(plant.wait_for_output("wheel_command writer alive", std::chrono::seconds(10))) << plant.output();
  EXPECT_TRUE(plant.wait_for_output("wheel_command again", std::chrono::seconds(5))) << plant.output();
  std::printf("SIGKILL of the controller -> plant commands zero via liveliness after %.3f s\n", to_zero);
  for (Child* c : {&plant, &traj, &obs, &ctrl2}) c->signal(SIGTERM);
  EXPECT_NE(plant.wait(std::chrono::seconds(10)), -1);
  EXPECT_EQ(traj.wait(std::chrono::seconds(10)), 128 + SIGTERM) << traj.output();
  EXPECT_EQ(obs.wait(std::chrono::seconds(10)), 128 + SIGTERM) << obs.output();
}

TEST(Realtime, ControllerCommandsZeroWhenTheStateEstimateMissesItsDeadline) {
  // Freeze the observer (SIGSTOP): the state_estimate DDS deadline (1.5 periods = 150 ms at
  // 10 Hz, time_scale 1) is missed and the controller commands zero with fault 3 within one
  // period past it; watchdogs at 100 periods cannot explain it. SIGCONT: control resumes.
  const std::string dir = ::testing::TempDir() + "omni_deadline_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string params = scenario_40s(dir);
  const std::string env = graph_env();
  const std::string common =
      " --params " + params + " --set '*.time_mode=realtime' --set '*.time_scale=1' --set '*.watchdog_periods=100'";
  Child plant(env + kOmni + " run plant" + common, dir + "/plant.txt");
  Child traj(env + kOmni + " run trajectory" + common, dir + "/traj.txt");
  Child obs(env + kOmni + " run observer" + common, dir + "/obs.txt");
  Child ctrl(env + kOmni + " run controller" + common, dir + "/ctrl.txt");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_EQ(ctrl.wait(std::chrono::milliseconds(1)), -1) << "controller ended early: " << ctrl.output();
  ASSERT_EQ(ctrl.output().find("deadline missed"), std::string::npos) << ctrl.output();
  obs.signal(SIGSTOP);
  const auto stopped = std::chrono::steady_clock::now();
  ASSERT_TRUE(ctrl.wait_for_output("state_estimate deadline missed", std::chrono::seconds(2))) << ctrl.output();
  const double to_zero = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped).count();
  // The last estimate came up to one period before the stop: deadline 1.5 periods after it,
  // plus one period, plus 10 ms output polling.
  EXPECT_LT(to_zero, 0.15 + 0.1 + 0.01) << "zero " << to_zero << " s after the observer froze";
  EXPECT_EQ(ctrl.output().find("no fresh input"), std::string::npos) << ctrl.output();
  obs.signal(SIGCONT);
  EXPECT_TRUE(ctrl.wait_for_output("state_estimate back", std::chrono::seconds(3))) << ctrl.output();
  std::printf("observer frozen -> controller commands zero (fault 3) after %.3f s\n", to_zero);
  for (Child* c : {&plant, &traj, &obs, &ctrl}) c->signal(SIGTERM);
  EXPECT_EQ(ctrl.wait(std::chrono::seconds(10)), 128 + SIGTERM) << ctrl.output();
  EXPECT_NE(plant.wait(std::chrono::seconds(10)), -1);
}

TEST(Supervision, KilledControllerIsStoppedRespawnedAndResumesFromItsCheckpoint) {
  const std::string dir = ::testing::TempDir() + "omni_respawn_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  std::ifstream in(kSrc + "/config/paper_scenario.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("duration: 60.0"), 14, "duration: 14.0");
  std::ofstream(dir + "/params.yaml") << text;
  // Watchdogs at 100 periods (10 s): only the wheel_command writer's liveliness can stop the robot in time.
  const std::string rt = "\"*.time_mode=realtime\", \"*.watchdog_periods=100\"";
  std::string launch = "processes:\n";
  for (const char* c : {"trajectory", "plant", "observer"})
    launch += std::string("  - {name: ") + c + ", type: component, plugin: " + c + ", namespace: /omni, parameters: [" +
              dir + "/params.yaml], overrides: [" + rt + "]}\n";
  launch += "  - {name: controller, type: component, plugin: controller, namespace: /omni, parameters: [" + dir +
            "/params.yaml], respawn: on_failure, respawn_delay: 0.2, respawn_limit: 3, overrides: [" + rt +
            ", \"controller.checkpoint.file=" + dir + "/weights.ckpt\", \"controller.checkpoint.every=5\"]}\n";
  std::ofstream(dir + "/launch.yaml") << launch;
  Child graph(graph_env() + kOmni + " launch " + dir + "/launch.yaml --verbose --log-dir " + dir, dir + "/launch.txt");
  ASSERT_TRUE(graph.wait_for_output("started 'controller'", std::chrono::seconds(10))) << graph.output();
  // Learning for 6 s of robot time of the 14 s run, however long the graph took to start:
  // the checkpoint (written every 5 steps, atomically) carries its step index (u64 at
  // offset 16, bringup/checkpoint.hpp).
  const auto learn_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  // Killed at a random step in [60, 90) (printed, to reproduce one).
  const uint64_t kill_at = 60 + static_cast<uint64_t>(std::random_device{}() % 30);
  std::printf("killing the controller once its checkpoint reaches step %llu\n", static_cast<unsigned long long>(kill_at));
  uint64_t step = 0;
  while (step < kill_at && std::chrono::steady_clock::now() < learn_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream ckpt(dir + "/weights.ckpt", std::ios::binary);
    unsigned char b[24];
    if (ckpt.read(reinterpret_cast<char*>(b), sizeof b)) {
      step = 0;
      for (int i = 7; i >= 0; --i) step = (step << 8) | b[16 + i];
    }
  }
  ASSERT_GE(step, kill_at) << "the controller did not reach step " << kill_at << " within 20 s\n" << graph.output();
  std::smatch m;
  const std::string started = graph.output();
  ASSERT_TRUE(std::regex_search(started, m, std::regex("started 'controller' \\(pid ([0-9]+)\\)"))) << started;
  const int controller_pid = std::stoi(m[1]);
  ::kill(controller_pid, SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(graph.wait_for_output("/omni/plant: wheel_command writer lost liveliness", std::chrono::seconds(2)))
      << graph.output();
  const double to_zero = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(to_zero, 0.3) << "the plant was commanded zero " << to_zero << " s after the kill";
  EXPECT_TRUE(graph.wait_for_output("respawned 'controller'", std::chrono::seconds(3))) << graph.output();
  EXPECT_TRUE(graph.wait_for_output("resumed from " + dir + "/weights.ckpt", std::chrono::seconds(5))) << graph.output();
  EXPECT_TRUE(graph.wait_for_output("/omni/plant: wheel_command again", std::chrono::seconds(5))) << graph.output();
  EXPECT_EQ(graph.output().find("no wheel command for"), std::string::npos) << graph.output();
  EXPECT_EQ(graph.wait(std::chrono::seconds(30)), 0) << graph.output();
  // The respawned controller's log: tracking again within 2 s of its restart (it resumed
  // its learnt weights), well under computed torque's steady error (0.28 m on x/y and
  // 2.2 rad on phi), despite the ~0.5 s the robot stood still.
  // The log holds every row computed before the kill (from step 0) and after the restart;
  // the steps in between are reported as missing, in the summary and on /diagnostics.
  const auto rows = scenario::read_log(dir + "/omni.log");
  ASSERT_GT(rows.size(), 30u);
  EXPECT_EQ(rows.front()[0], 0.0) << "the rows from before the kill are gone";
  // The restart: the widest gap (a realtime period may also be missed under load).
  double restart = -1, widest = 0;
  size_t gap_at = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_GT(rows[i][0], rows[i - 1][0]) << "rows out of order or repeated at row " << i;
    if (rows[i][0] - rows[i - 1][0] > widest) widest = rows[i][0] - rows[i - 1][0], restart = rows[i][0], gap_at = i;
  }
  ASSERT_GT(widest, 0.15) << "no gap in the log: the controller was dead for ~0.3 s";
  EXPECT_GE(std::lround(rows[gap_at - 1][0] * 10), static_cast<long>(kill_at) - 1) << "rows before the kill are missing";
  const long first_missing = std::lround(rows[gap_at - 1][0] * 10) + 1, last_missing = std::lround(restart * 10) - 1;
  const std::string gap = "steps " + std::to_string(first_missing) + "-" + std::to_string(last_missing);
  EXPECT_NE(graph.output().find("restarted at step " + std::to_string(last_missing + 1) + ": " + gap + " were not computed"),
            std::string::npos) << graph.output();
  EXPECT_NE(graph.output().find("missing " + gap), std::string::npos) << graph.output();
  double worst_phi = 0, worst_xy = 0;
  for (const auto& r : rows) {
    if (r[0] < restart + 2.0) continue;
    worst_phi = std::max(worst_phi, std::fabs(r[scenario::col::error + 2]));
    worst_xy = std::max({worst_xy, std::fabs(r[scenario::col::error]), std::fabs(r[scenario::col::error + 1])});
  }
  EXPECT_LT(worst_phi, 0.3) << "restart at t = " << restart;
  EXPECT_LT(worst_xy, 0.1) << "restart at t = " << restart;
  std::printf("zero command %.3f s after SIGKILL; controller restarted at t = %.1f s (%s missing, %zu rows); afterwards max |e_phi| %.4f, max |e_xy| %.4f\n",
              to_zero, restart, gap.c_str(), rows.size(), worst_phi, worst_xy);
}

// Lockstep: the controller SIGKILLed at a random step and respawned with --resume, with a
// checkpoint every 5 steps: the respawned one replays the logged steps after its checkpoint,
// so the log holds every row from step 0 and is byte-identical to the uninterrupted run
// (omni simulate, which the lockstep graph matches bit for bit).
TEST(Supervision, LockstepKilledControllerLogIsIdenticalToAnUninterruptedRun) {
  const std::string dir = ::testing::TempDir() + "omni_respawn_lockstep_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  std::ifstream in(kSrc + "/config/paper_scenario.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("duration: 60.0"), 14, "duration: 14.0");
  std::ofstream(dir + "/params.yaml") << text;
  ASSERT_EQ(run_command(kOmni + " simulate --quiet --scenario " + dir + "/params.yaml --log " + dir + "/direct.log").exit_code, 0);
  std::string launch = "processes:\n";
  for (const char* c : {"trajectory", "observer"})
    launch += std::string("  - {name: ") + c + ", type: component, plugin: " + c + ", namespace: /omni, parameters: [" +
              dir + "/params.yaml]}\n";
  // Paced (10x the robot's time: 1.4 s for the run) so that the kill lands mid-run.
  launch += "  - {name: plant, type: component, plugin: plant, namespace: /omni, parameters: [" + dir +
            "/params.yaml], overrides: [\"plant.lockstep.max_speed=10\"]}\n";
  launch += "  - {name: controller, type: component, plugin: controller, namespace: /omni, parameters: [" + dir +
            "/params.yaml], respawn: on_failure, respawn_delay: 0.2, respawn_limit: 3, overrides: [\"controller.checkpoint.file=" +
            dir + "/weights.ckpt\", \"controller.checkpoint.every=5\"]}\n";
  std::ofstream(dir + "/launch.yaml") << launch;
  const uint64_t kill_at = 20 + static_cast<uint64_t>(std::random_device{}() % 100);
  std::printf("killing the controller once its checkpoint reaches step %llu\n", static_cast<unsigned long long>(kill_at));
  Child graph(graph_env() + kOmni + " launch " + dir + "/launch.yaml --verbose --log-dir " + dir, dir + "/launch.txt");
  ASSERT_TRUE(graph.wait_for_output("started 'controller'", std::chrono::seconds(10))) << graph.output();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  uint64_t step = 0;
  while (step < kill_at && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::ifstream ckpt(dir + "/weights.ckpt", std::ios::binary);
    unsigned char b[24];
    if (ckpt.read(reinterpret_cast<char*>(b), sizeof b)) {
      step = 0;
      for (int i = 7; i >= 0; --i) step = (step << 8) | b[16 + i];
    }
  }
  ASSERT_GE(step, kill_at) << graph.output();
  // 1-4 steps (10 ms each) after that checkpoint: steps the respawned one must replay.
  const int after_ms = 15 + static_cast<int>(std::random_device{}() % 30);
  std::this_thread::sleep_for(std::chrono::milliseconds(after_ms));
  std::printf("killed %d ms after the checkpoint of step %llu\n", after_ms, static_cast<unsigned long long>(step));
  std::smatch m;
  const std::string started = graph.output();
  ASSERT_TRUE(std::regex_search(started, m, std::regex("started 'controller' \\(pid ([0-9]+)\\)"))) << started;
  ::kill(std::stoi(m[1]), SIGKILL);
  EXPECT_TRUE(graph.wait_for_output("respawned 'controller'", std::chrono::seconds(3))) << graph.output();
  EXPECT_EQ(graph.wait(std::chrono::seconds(60)), 0) << graph.output();
  EXPECT_NE(graph.output().find("continuing the log"), std::string::npos) << graph.output();
  const auto replayed = graph.output().find("replayed steps");
  std::printf("%s\n", replayed == std::string::npos ? "no step to replay (killed at its checkpoint)"
                                                    : graph.output().substr(replayed, graph.output().find('\n', replayed) - replayed).c_str());
  EXPECT_EQ(graph.output().find("outputs differ from the log"), std::string::npos) << graph.output();
  std::ifstream a(dir + "/omni.log", std::ios::binary), b(dir + "/direct.log", std::ios::binary);
  const std::string graph_log((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string direct_log((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_EQ(std::count(graph_log.begin(), graph_log.end(), '\n'), 140);
  EXPECT_TRUE(graph_log == direct_log) << "the log after a kill at step " << kill_at << " differs from the uninterrupted run";
}

TEST(Realtime, OneKilohertzAcrossProcessesCompletesAndReportsItsMisses) {
  // 1 kHz control (plant at 4 kHz, four RK4 substeps) across two processes for 10 s of wall
  // time (bringup/paper_1khz.yaml: the simulator; trajectory, observer and controller in one
  // container; every thread SCHED_FIFO where permitted): the run completes and every
  // component accounts for its deadlines. How many periods miss is a benchmark figure
  // (tools/omni_bench.py), not asserted here.
  const std::string dir = ::testing::TempDir() + "omni_1khz_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  Child launch(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_1khz.yaml --arg duration=10 --log-dir " + dir,
               dir + "/launch.txt");
  EXPECT_EQ(launch.wait(std::chrono::seconds(60)), 0) << launch.output();
  std::smatch m;
  const std::string out = launch.output();  // both processes print into the launch's output
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/plant wheel_command: ([0-9]+) periods, .* ([0-9]+) deadline misses")))
      << out;
  const long periods = std::stol(m[1]), misses = std::stol(m[2]);
  EXPECT_GT(periods, 9000) << out;  // of the 10,000
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/controller inputs: ([0-9]+) periods, .* ([0-9]+) deadline misses")))
      << out;
  const auto rows = scenario::read_log(dir + "/omni.log");
  EXPECT_GT(rows.size(), 9000u);
  std::printf("1 kHz for 10 s: plant %ld periods, %ld deadline misses (%.2f %%); controller %s periods, %s misses; %zu log rows\n",
              periods, misses, 100.0 * misses / periods, m[1].str().c_str(), m[2].str().c_str(), rows.size());
}
