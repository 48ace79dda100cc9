// A fleet: bringup/fleet.yaml makes N robots (repeat: N), each in its own namespace with its
// own clock and its own offset circle, in one container process, spread over K processes,
// or one process per robot (--arg processes=K). In lockstep every robot's log is the log it
// would give alone (the direct runner with that robot's circle), byte for byte.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::graph_env;
using omni::test::run_command;

namespace {
// Robot i of bringup/fleet.yaml alone: the direct runner with its circle.
void expect_each_robot_alone(const std::string& dir, const std::string& fleet_dir, int robots) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  for (int i = 0; i < robots; ++i) {
    char center[64];
    std::snprintf(center, sizeof center, "[%.17g, 0.0]", i * 1.5);
    const std::string alone = dir + "/alone_" + std::to_string(i) + ".log";
    const auto direct = run_command(kOmni + " simulate --quiet --scenario " + kSrc + "/config/paper_scenario.yaml" +
                                    " --set 'trajectory.circle.center=" + center + "' --log " + alone);
    ASSERT_EQ(direct.exit_code, 0) << direct.output;
    const std::string mine = fleet_dir + "/robot_" + std::to_string(i) + ".log";
    EXPECT_EQ(run_command("cmp " + alone + " " + mine).exit_code, 0) << "robot " << i << " differs from its alone run";
  }
}

// How many processes omni launch --verbose said it started.
int started_processes(const std::string& output) {
  int n = 0;
  for (size_t at = output.find("omni launch: started '"); at != std::string::npos;
       at = output.find("omni launch: started '", at + 1))
    ++n;
  return n;
}

struct FleetRun {
  std::string dir;        // the test's scratch folder (alone runs go here)
  std::string fleet_dir;  // dir/fleet: the fleet's logs
  std::string launch;     // the omni launch command line, without --verbose/--log-dir
  omni::test::CommandResult result;
};

// Runs bringup/fleet.yaml with `robots` robots over `processes` processes in lockstep, and
// checks what every fleet test needs: exit 0, that many processes started, and each robot's
// log byte-identical to its run alone.
FleetRun run_fleet(const std::string& name, int robots, int processes, const std::string& env_prefix = "") {
  FleetRun f;
  f.dir = ::testing::TempDir() + "omni_fleet_" + name + "_" + std::to_string(::getpid());
  f.fleet_dir = f.dir + "/fleet";
  run_command("rm -rf " + f.dir + " && mkdir -p " + f.fleet_dir);
  f.launch = std::string(OMNI_BIN) + " launch " + OMNI_SOURCE_DIR + "/bringup/fleet.yaml --arg processes=" +
             std::to_string(processes) + " --arg robots=" + std::to_string(robots);
  f.result = run_command(graph_env() + env_prefix + f.launch + " --verbose --log-dir " + f.fleet_dir);
  EXPECT_EQ(f.result.exit_code, 0) << f.result.output;
  EXPECT_EQ(started_processes(f.result.output), processes) << f.result.output;
  if (f.result.exit_code == 0) expect_each_robot_alone(f.dir, f.fleet_dir, robots);
  return f;
}
}  // namespace

TEST(Fleet, TenRobotsInLockstepEachGiveTheirOwnAloneLog) {
  const std::string kOmni = OMNI_BIN;
  constexpr int kRobots = 10;
  // One process per robot (each its own participant).
  const FleetRun f = run_fleet("each", kRobots, kRobots);
  ASSERT_EQ(f.result.exit_code, 0);
  const std::string& dir = f.dir;
  // The fleet report: a row per robot and the fleet's totals.
  std::string logs;
  for (int i = 0; i < kRobots; ++i) logs += " " + dir + "/fleet/robot_" + std::to_string(i) + ".log";
  const auto report = run_command(kOmni + " report --fleet" + logs);
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("Fleet report: 10 robots"), std::string::npos) << report.output;
  EXPECT_NE(report.output.find("robot_9.log"), std::string::npos) << report.output;
  EXPECT_NE(report.output.find("fleet total"), std::string::npos) << report.output;
  const auto json = run_command(kOmni + " report --fleet --json" + logs);
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_NE(json.output.find("\"total_sum_abs\""), std::string::npos) << json.output;
  // The robots really were apart: robot 9's reference starts 13.5 m from robot 0's.
  std::ifstream r0(dir + "/fleet/robot_0.log"), r9(dir + "/fleet/robot_9.log");
  std::string h, l0, l9;
  std::getline(r0, h);
  std::getline(r0, l0);
  std::getline(r9, h);
  std::getline(r9, l9);
  EXPECT_NE(l0, l9);
}

// Twelve robots in ONE container process: 48 components in 12 namespaces, one participant.
// Each robot's log is its alone run's, and no sample went through DDS (every hop, inside
// each robot, was intra-process; the robots did not discover each other over DDS).
TEST(Fleet, TwelveRobotsInOneContainerEachGiveTheirOwnAloneLog) {
  const FleetRun f = run_fleet("one", 12, 1, "OMNI_DEBUG_COUNTERS=1 ");
  ASSERT_EQ(f.result.exit_code, 0);
  const auto& run = f.result;
  EXPECT_NE(run.output.find("omni launch: started 'fleet_0'"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("omni-counters topic=rt/robot_11/wheel_command published=600 loaned=0 serialized=0 intra_only=600"),
            std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("omni-counters total serialize=0 deserialize=0 loaned=0"), std::string::npos) << run.output;
}

// Ten robots spread over three processes (blocks of 3, 3 and 4 robots): each robot's log is
// its alone run's.
TEST(Fleet, TenRobotsSpreadOverThreeProcessesEachGiveTheirOwnAloneLog) {
  const FleetRun f = run_fleet("three", 10, 3);
  ASSERT_EQ(f.result.exit_code, 0);
  // Blocks: fleet_0 holds robots 0-2, fleet_2 robots 6-9 (the command lines say so).
  const auto check = run_command(f.launch + " --check");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("(3 processes)"), std::string::npos) << check.output;
}

// omni container: several namespaces in one process; mistakes are refused with exit 2,
// naming what is wrong.
TEST(Fleet, ContainerNamespaceMistakesAreRefused) {
  const std::string kOmni = OMNI_BIN;
  const std::string params = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
  auto refused = [&](const std::string& args, const std::string& expected) {
    const auto r = run_command(kOmni + " container --params " + params + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << ": " << r.output;
  };
  refused("--component plant@/r0 --component plant@/r0", "two components named 'plant' in namespace /r0");
  refused("--component plant@", "the namespace is empty");
  refused("--component plant@r0", "namespace 'r0' is not a valid ROS namespace");
  refused("--component plant@/r0 --set '/r1/plant.rate=800'", "no component of this container runs in namespace /r1");
  refused("--component plant@/r0 --set '/r0/plant=800'", "a namespaced override is /NAMESPACE/node.key=value");
  // A namespaced override reaches only its namespace: /r1's plant gets an invalid rate, /r0's does not.
  refused("--component plant@/r0 --component plant@/r1 --set '/r1/plant.rate=-5'", "rate");
}

TEST(Fleet, RepeatMistakesAreRefusedNamingTheKey) {
  const std::string kOmni = OMNI_BIN;
  const std::string dir = ::testing::TempDir() + "omni_fleet_bad_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string params = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
  auto check = [&](const std::string& name, const std::string& process, const std::string& expected) {
    const std::string file = dir + "/" + name + ".yaml";
    std::ofstream(file) << "processes:\n  - name: robot\n    type: container\n    parameters: [" << params << "]\n"
                        << process << "    components:\n      - plugin: plant\n";
    const auto r = run_command(kOmni + " launch --check " + file);
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << name << ": " << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << name << ": " << r.output;
  };
  check("zero", "    repeat: 0\n", "processes[0].repeat");
  check("word", "    repeat: many\n", "expected an integer in [1, 10000]");
  check("outside", "    namespace: /robot_$(index)\n", "$(index) is only defined in a process with repeat:");
  check("scale", "    repeat: 2\n    namespace: /r$(index x)\n", "$(index SCALE) needs a number");
  // Groups of components (robots) inside one container.
  auto check_group = [&](const std::string& name, const std::string& process, const std::string& comps,
                         const std::string& expected) {
    const std::string file = dir + "/" + name + ".yaml";
    std::ofstream(file) << "processes:\n  - name: fleet\n    type: container\n    parameters: [" << params << "]\n"
                        << process << "    components:\n" << comps;
    const auto r = run_command(kOmni + " launch --check " + file);
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << name << ": " << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << name << ": " << r.output;
  };
  const std::string group = "      - components: [{plugin: plant}, {plugin: trajectory}]\n";
  check_group("same_ns", "", group + "        namespace: /r\n        repeat: 2\n", "two components named 'plant' in namespace /r");
  check_group("bad_ns", "", group + "        namespace: r_$(index)\n        repeat: 2\n",
              "processes[0].components[0].namespace");
  check_group("spread_word", "    repeat: 2\n", group + "        namespace: /r$(index)\n        repeat: 4\n        spread: evenly\n",
              "processes[0].components[0].spread");
  check_group("spread_alone", "", group + "        namespace: /r\n        spread: blocks\n", "has no repeat:");
  check_group("too_many_processes", "    repeat: 3\n", group + "        namespace: /r$(index)\n        repeat: 2\n        spread: blocks\n",
              "of 3 gets no components");
  check_group("group_override", "", group + "        namespace: /r\n        overrides: [\"rate=5\"]\n",
              "a group's override is node.key=value");
  check_group("group_plugin", "", "      - components: [{plugin: plant}]\n        plugin: plant\n", "processes[0].components[0].plugin");
  check_group("repeat_range", "", group + "        namespace: /r$(index)\n        repeat: 0\n", "processes[0].components[0].repeat");
  check_group("same_ns_two_processes", "    repeat: 2\n", group + "        namespace: /r$(index)\n        repeat: 2\n",
              "is already started by another process");
  const std::string ok = dir + "/ok.yaml";
  std::ofstream(ok) << "processes:\n  - name: robot\n    repeat: 3\n    type: container\n    namespace: /robot_$(index)\n"
                    << "    parameters: [" << params << "]\n    components:\n      - plugin: plant\n"
                    // a plant alone would wait for a wheel_command nobody publishes: refused
                    << "      - plugin: trajectory\n      - plugin: observer\n      - plugin: controller\n";
  const auto r = run_command(kOmni + " launch --check " + ok);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 processes"), std::string::npos) << r.output;
}
