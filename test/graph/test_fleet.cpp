// A fleet: bringup/fleet.yaml makes N robots (repeat: N), each in its own namespace with its
// own clock and its own offset circle. In lockstep every robot's log is the log it would
// give alone (the direct runner with that robot's circle), byte for byte.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::graph_env;
using omni::test::run_command;

TEST(Fleet, TenRobotsInLockstepEachGiveTheirOwnAloneLog) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  const std::string dir = ::testing::TempDir() + "omni_fleet_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir + "/fleet");
  constexpr int kRobots = 10;
  const auto run = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/fleet.yaml --arg robots=" +
                               std::to_string(kRobots) + " --log-dir " + dir + "/fleet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (int i = 0; i < kRobots; ++i) {
    char center[64];
    std::snprintf(center, sizeof center, "[%.17g, 0.0]", i * 1.5);
    const std::string alone = dir + "/alone_" + std::to_string(i) + ".log";
    const auto direct = run_command(kOmni + " simulate --quiet --scenario " + kSrc + "/config/paper_scenario.yaml" +
                                    " --set 'trajectory.circle.center=" + center + "' --log " + alone);
    ASSERT_EQ(direct.exit_code, 0) << direct.output;
    const std::string mine = dir + "/fleet/robot_" + std::to_string(i) + ".log";
    EXPECT_EQ(run_command("cmp " + alone + " " + mine).exit_code, 0) << "robot " << i << " differs from its alone run";
  }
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
  const std::string ok = dir + "/ok.yaml";
  std::ofstream(ok) << "processes:\n  - name: robot\n    repeat: 3\n    type: container\n    namespace: /robot_$(index)\n"
                    << "    parameters: [" << params << "]\n    components:\n      - plugin: plant\n";
  const auto r = run_command(kOmni + " launch --check " + ok);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 processes"), std::string::npos) << r.output;
}
