// Bad samples on every control-path topic are dropped, counted and never used: the run
// under injection gives the clean run's log byte for byte.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <utility>
#include <vector>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

// The injector answers clock ticks and may lag the lockstep graph on a loaded machine (in CI
// it once lagged by more than 20 s of sim time, and the lockstep graph ended before it had
// sent much). So the run is paced (lockstep.max_speed = 30: 2 s of wall time, results
// unchanged) and max_age = 1000 s keeps its late repeated and backward samples from being
// classed as stale, while its stale ones (10,000 s old) still are.
TEST(BadInput, EveryBadSampleKindIsDroppedCountedAndNeverUsed) {
  const std::string kOmni = OMNI_BIN;
  const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
  const std::string dir = ::testing::TempDir() + "omni_bad_input_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  for (const char* observer : {"ideal", "sliding_mode"}) {
    const std::string env = graph_env();
    Child injector(env + std::string(OMNI_INJECTOR) + " /omni 60", dir + "/injector_" + observer + ".txt");
    ASSERT_TRUE(injector.wait_for_output("ready", std::chrono::seconds(10)));
    const auto run = run_command(env + kOmni + " container --params " + kPaper + " --set observer.type=" + observer +
                                 " --set plant.lockstep.min_clock_subscribers=2 --set '*.limits.max_age=1000' --set plant.lockstep.max_speed=30"
                                 " --component trajectory --component plant"
                                 " --component observer --component controller --log-dir " + dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    ASSERT_EQ(injector.wait(std::chrono::seconds(20)), 0) << injector.output();
    const auto direct = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --set observer.type=" + observer +
                                    " --log " + dir + "/direct.log");
    ASSERT_EQ(direct.exit_code, 0);
    EXPECT_EQ(run_command("cmp " + dir + "/direct.log " + dir + "/omni.log").exit_code, 0)
        << "a bad sample was used (" << observer << ")";
    // Counted per topic and per reason.
    const std::string& out = run.output;
    for (const char* topic : {"wheel_command", "reference", "state_estimate"}) {
      for (const char* reason : {"non_finite", "out_of_bounds", "stale", "backward_seq"}) {
        const std::regex re(std::string(topic) + ": [0-9]+ accepted.*" + reason + " [1-9]");
        EXPECT_TRUE(std::regex_search(out, re)) << topic << " " << reason << "\n" << out;
      }
    }
    const std::string input_topic = std::string(observer) == "ideal" ? "ground_truth" : "measured_pose";
    EXPECT_NE(out.find("/omni/" + input_topic + ": "), std::string::npos) << out;
    // The controller reports its drops in controller_status.
    std::smatch m;
    const std::string inj = injector.output();
    ASSERT_TRUE(std::regex_search(inj, m, std::regex("controller dropped_samples ([0-9]+)"))) << inj;
    EXPECT_GT(std::stoi(m[1]), 100) << inj;
    // ... and every component on /diagnostics (diagnostic_msgs/msg/DiagnosticArray): its
    // counts per input topic and per reason, level WARN (1) for the drops.
    const std::pair<const char*, std::vector<std::string>> diag[] = {
        {"/omni/controller", {"/omni/reference", "/omni/state_estimate"}},
        {"/omni/observer", {"/omni/" + input_topic}},
        {"/omni/plant", {"/omni/wheel_command"}}};
    for (const auto& [node, topics] : diag) {
      const std::regex line_re(std::string("diagnostics ") + node + " level ([0-9]) [^\n]*");
      ASSERT_TRUE(std::regex_search(inj, m, line_re)) << node << "\n" << inj;
      const std::string line = m[0];
      EXPECT_EQ(m[1], "1") << line;
      for (const auto& topic : topics) {
        EXPECT_TRUE(std::regex_search(line, std::regex(" " + topic + " accepted=[1-9][0-9]*;"))) << line;
        for (const char* reason : {"non_finite", "out_of_bounds", "stale", "backward_seq"})
          EXPECT_TRUE(std::regex_search(line, std::regex(" " + topic + " " + reason + "=[1-9][0-9]*;"))) << reason << ": " << line;
      }
    }
  }
}
