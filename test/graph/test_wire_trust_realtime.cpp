// Trust on the wire (issue #28), realtime at 4x: the paper's graph in four processes
// (bringup/paper_realtime.yaml) under the same samples from the future as the lockstep test
// (test_wire_trust.cpp), sent by a raw Fast DDS writer. Before the per-writer guard, one
// wheel_command of seq 2^63-1 left the robot stopped for 159 of 200 periods; now every
// forged sample is dropped and counted, the controller computes every period and the
// launch ends on the time owner's marker.
#include <gtest/gtest.h>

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

TEST(WireTrust, RealtimeSamplesFromTheFutureAreDroppedAndTheRobotKeepsItsController) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  const std::string dir = ::testing::TempDir() + "omni_wire_trust_rt_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  std::ifstream in(kSrc + "/config/paper_scenario.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("duration: 60.0"), 14, "duration: 30.0");
  std::ofstream(dir + "/p30.yaml") << text;
  const std::string env = graph_env();
  for (int attempt = 1;; ++attempt) {
  Child graph(env + kOmni + " launch " + kSrc + "/bringup/paper_realtime.yaml --arg time_scale=4 --arg params=" + dir +
                  "/p30.yaml --log-dir " + dir,
              dir + "/graph.txt");
  // Attacks from step 100 (2.5 s of wall clock in), each once its writer has matched.
  // The raw writer once the graph's participants exist: raw Fast DDS participants created
  // before them were seen to miss them for the whole run.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 20 --steps 300"
                " wheel_command:seqmax@100 state_estimate:seq+1000@105 state_estimate:future+1e6@110"
                " reference:seqmax@115 ground_truth:seqmax@120 clock:seqmax@125 wheel_command:future+1e6@130"
                " state_estimate:seq=300@295",
            dir + "/raw.txt");
  ASSERT_EQ(graph.wait(std::chrono::seconds(40)), 0) << graph.output();
  // It ends on the last clock step, or after its 20 s if it missed that one.
  const int raw_exit = raw.wait(std::chrono::seconds(25));
  if (raw_writer_missed_the_graph(raw_exit != 0 || raw.output().find("sent 8\n") == std::string::npos, attempt)) continue;
  ASSERT_EQ(raw_exit, 0) << raw.output();
  const std::string out = graph.output();
  EXPECT_NE(raw.output().find("sent 8\n"), std::string::npos) << raw.output();
  const std::pair<const char*, const char*> counted[] = {
      // A launch: the stranger's commands are refused before the guard, as foreign_writer.
      {"/omni/wheel_command: [0-9]+ accepted", "foreign_writer 2"},
      {"/omni/state_estimate: [0-9]+ accepted", "future_stamp 1, seq_window 1, unmarked_end 1"},
      {"/omni/reference: [0-9]+ accepted", "seq_window 1"},
      {"/omni/ground_truth: [0-9]+ accepted", "seq_window 1"},
      {"/clock: [0-9]+ accepted", "future_stamp 1"}};
  for (const auto& [topic, counts] : counted)
    EXPECT_TRUE(std::regex_search(out, std::regex(std::string(topic) + ".*" + counts))) << topic << ": " << counts << "\n" << out;
  // The controller computed (nearly) every period and the plant applied its commands: a
  // captured input would leave most periods without a command (the old 159 of 200).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/plant wheel_command: ([0-9]+) periods.*, ([0-9]+) deadline misses"))) << out;
  EXPECT_LT(std::stoi(m[2]), std::stoi(m[1]) / 4) << m[0];
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/controller inputs: ([0-9]+) periods"))) << out;
  EXPECT_GE(std::stoi(m[1]), 270) << m[0];
  break;
  }
}
