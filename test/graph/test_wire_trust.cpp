// Trust on the wire (issue #28), lockstep: a writer outside the project's middleware
// (raw_wire_writer: raw Fast DDS, hand-set seq and stamps) sends, on every input topic of
// the paper's graph, samples from the future (seq 2^63-1, seq + 1000, stamps 1e6 s ahead),
// an early end of the run (seq = steps at step 41) and a late one without the time owner's
// marker (seq = steps at step 595). None may capture an input: the run ends on the time
// owner's marker, the log is byte-identical to the direct runner's, and every sample is
// counted under its reason.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::raw_writer_missed_the_graph;
using omni::test::run_command;


TEST(WireTrust, LockstepSamplesFromTheFutureNeverCaptureAnInput) {
  const std::string kOmni = OMNI_BIN;
  const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
  const std::string dir = ::testing::TempDir() + "omni_wire_trust_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string env = graph_env();
  for (int attempt = 1;; ++attempt) {
  // The graph first (it waits for the raw writer's clock reader: min_clock_subscribers 2),
  // paced so that the raw writer, which follows the clock, keeps up.
  Child graph(env + kOmni + " container --params " + kPaper +
                  " --set plant.lockstep.min_clock_subscribers=2 --set plant.lockstep.max_speed=20"
                  " --component trajectory --component plant --component observer --component controller --log-dir " + dir,
              dir + "/graph.txt");
  // The raw writer once the graph's participants exist: raw Fast DDS participants created
  // before them were seen to miss them for the whole run.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 60"
                " wheel_command:seqmax@20 wheel_command:future+1e6@21 wheel_command:seq+1000@22"
                " state_estimate:seq+1000@25 state_estimate:future+1e6@30 state_estimate:seq=600@41 state_estimate:seqmax@42"
                " reference:seqmax@45 reference:future+1e6@46 ground_truth:seqmax@50 ground_truth:future+1e6@51"
                " clock:seqmax@55 state_estimate:seq=600@595 reference:seq=600@596",
            dir + "/raw.txt");
  ASSERT_EQ(graph.wait(std::chrono::seconds(60)), 0) << graph.output();
  const int raw_exit = raw.wait(std::chrono::seconds(10));
  if (raw_writer_missed_the_graph(raw_exit != 0 || raw.output().find("sent 14\n") == std::string::npos, attempt)) continue;
  ASSERT_EQ(raw_exit, 0) << raw.output();
  const std::string out = graph.output();
  const auto direct = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --log " + dir + "/direct.log");
  ASSERT_EQ(direct.exit_code, 0);
  EXPECT_EQ(run_command("cmp " + dir + "/direct.log " + dir + "/omni.log").exit_code, 0) << "a forged sample was used\n" << out;
  // Every attack was sent once its writer had matched, and counted by its receiver.
  EXPECT_NE(raw.output().find("sent 14\n"), std::string::npos) << raw.output();
  const std::pair<const char*, const char*> counted[] = {
      {"/omni/wheel_command: [0-9]+ accepted", "future_stamp 1, seq_window 2"},
      {"/omni/state_estimate: [0-9]+ accepted", "future_stamp 1, seq_window 3, unmarked_end 1"},
      {"/omni/reference: [0-9]+ accepted", "future_stamp 1, seq_window 1, unmarked_end 1"},
      {"/omni/ground_truth: [0-9]+ accepted", "future_stamp 1, seq_window 1"},
      {"/clock: [0-9]+ accepted", "future_stamp 1"}};
  for (const auto& [topic, counts] : counted)
    EXPECT_TRUE(std::regex_search(out, std::regex(std::string(topic) + ".*" + counts))) << topic << ": " << counts << "\n" << out;
  break;
  }
}

// One commander per robot: a launch (bringup/paper_processes.yaml, each component in its own
// process) hands its processes the commander token; a raw Fast DDS writer that offers
// plausible commands (3 N m, seq = the step, stamp of the step) on every step is a
// foreign_writer: dropped, counted, named by GUID, and the robot follows its controller alone
// (the log byte-identical to the direct runner's).
TEST(WireTrust, LockstepCommandsOfAForeignWriterAreDroppedAndNamed) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  const std::string dir = ::testing::TempDir() + "omni_wire_foreign_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  std::ifstream in(kSrc + "/config/paper_scenario.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // The plant waits for the raw writer's clock reader and paces the run for it.
  text.replace(text.find("plant:\n  ros__parameters:\n"), 26,
               "plant:\n  ros__parameters:\n    lockstep.min_clock_subscribers: 2\n    lockstep.max_speed: 10\n");
  std::ofstream(dir + "/params.yaml") << text;
  const std::string env = graph_env();
  for (int attempt = 1;; ++attempt) {
  Child graph(env + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --arg params=" + dir +
                  "/params.yaml --log-dir " + dir,
              dir + "/graph.txt");
  // The raw writer once the graph's participants exist: raw Fast DDS participants created
  // before them were seen to miss them for the whole run.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 60 wheel_command:drive@every", dir + "/raw.txt");
  ASSERT_EQ(graph.wait(std::chrono::seconds(60)), 0) << graph.output();
  const int raw_exit = raw.wait(std::chrono::seconds(10));
  const std::string out = graph.output();
  const std::string sent = raw.output();
  std::smatch m;
  const bool counted = std::regex_search(sent, m, std::regex("sent wheel_command:drive ([0-9]+)"));
  if (raw_writer_missed_the_graph(raw_exit != 0 || !counted || std::stoi(m[1]) <= 100, attempt)) continue;
  ASSERT_EQ(raw_exit, 0) << sent;
  ASSERT_TRUE(counted) << sent;
  const std::string forged = m[1];
  EXPECT_GT(std::stoi(forged), 100) << sent;
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/plant: wheel_command from foreign writer [0-9a-f.]+\\|[0-9a-f.]+"))) << out;
  // Every forged command the plant received before its end is a foreign_writer drop (the
  // last few may come after it finished); the controller's 600 are accepted.
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/wheel_command: 600 accepted.*foreign_writer ([0-9]+)"))) << out;
  EXPECT_GE(std::stoi(m[1]), std::stoi(forged) - 5) << out;
  const auto direct =
      run_command(kOmni + " simulate --quiet --scenario " + kSrc + "/config/paper_scenario.yaml --log " + dir + "/direct.log");
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_EQ(run_command("cmp " + dir + "/direct.log " + dir + "/omni.log").exit_code, 0) << "a foreign command was used\n" << out;
  break;
  }
}
