// No byte sequence on the wire hangs a component (issue #28): a writer outside the project's
// middleware (raw_wire_writer: raw Fast DDS, raw bytes under the real type names) sends, for
// the whole 60 s run, random and mutated CDR on every control-path topic of the paper's
// graph, on every step: 61 random bytes, random bytes of random length (half behind a valid
// encapsulation header), an 8-byte sample, and real samples made malformed (a wrong
// encapsulation, cut short, bytes appended, a stamp's nanosec >= 1e9, a mode, fault, phase or
// boolean the IDL does not list).
//
// Pass: no hang, no crash, the run ends on the time owner's marker; every topic's samples are
// counted under `malformed` in the end-of-run summary and in /diagnostics; in lockstep the
// log is byte-identical to `omni simulate`'s. Lockstep runs with the sliding-mode observer
// (it reads measured_pose), realtime with the paper's ideal one (ground_truth), so the two
// cover every control-path topic between them. Label `fuzz`: each takes about a minute.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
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

namespace {

const char* const kKinds[] = {"junk", "random", "short", "mutate"};

std::string attacks(std::initializer_list<const char*> topics) {
  std::string a;
  for (const char* t : topics)
    for (const char* k : kKinds) a += std::string(" ") + t + ":" + k + "@every";
  return a + " --burst 2";
}

long sent_of(const std::string& raw, const std::string& topic, const std::string& kind) {
  std::smatch m;
  if (!std::regex_search(raw, m, std::regex("sent " + topic + ":" + kind + " ([0-9]+)"))) return -1;
  return std::stol(m[1]);
}

// "<key>=<value>;" of a node's newest /diagnostics status as the raw writer printed it.
long diagnostic_value(const std::string& raw, const std::string& node, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(raw, m, std::regex("diagnostics " + node + " level [0-9][^\n]*"))) return -1;
  const std::string line = m[0];
  if (!std::regex_search(line, m, std::regex(" " + key + "=([0-9]+);"))) return -1;
  return std::stol(m[1]);
}

// Every malformed kind reaches the receiver's decoder except samples longer than the type's
// maximum, which Fast DDS's preallocated reader history refuses before (docs/security.md);
// 8-byte samples always reach it. So the count is at least the short samples sent, less
// those that came after the receiver's end.
void expect_counted(const std::string& out, const std::string& raw, const std::string& node, const std::string& topic,
                    const std::string& summary_topic, bool guarded = true) {
  const long shorts = sent_of(raw, topic, "short");
  ASSERT_GT(shorts, 100) << topic << "\n" << raw;
  const long diag = diagnostic_value(raw, node, summary_topic + " malformed");
  EXPECT_GE(diag, shorts * 9 / 10) << node << " " << summary_topic << " on /diagnostics\n" << raw;
  if (!guarded) return;  // an input without a guard (a status): /diagnostics only
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex(node + " input " + summary_topic + ": [0-9]+ accepted[^\n]*malformed ([0-9]+)")))
      << node << " " << summary_topic << "\n" << out;
  EXPECT_GE(std::stol(m[1]), shorts * 9 / 10) << m[0];
}

}  // namespace

TEST(WireFuzz, LockstepMalformedCdrOnEveryTopicIsCountedAndTheLogIsTheCleanRuns) {
  const std::string kOmni = OMNI_BIN;
  const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
  const std::string dir = ::testing::TempDir() + "omni_wire_fuzz_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string env = graph_env();
  std::string out, sent;
  for (int attempt = 1;; ++attempt) {
    // Paced to 60 s of wall clock (lockstep.max_speed 1: the fuzz lasts a minute), waiting for
    // the raw writer's clock reader.
    Child graph(env + kOmni + " container --params " + kPaper +
                    " --set observer.type=sliding_mode --set plant.lockstep.min_clock_subscribers=2"
                    " --set plant.lockstep.max_speed=1"
                    " --component trajectory --component plant --component observer --component controller --log-dir " + dir,
                dir + "/graph.txt");
    // The raw writer once the graph's participants exist (see test_wire_trust.cpp).
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 100" +
                  attacks({"wheel_command", "state_estimate", "reference", "measured_pose", "clock", "hardware_status"}),
              dir + "/raw.txt");
    ASSERT_EQ(graph.wait(std::chrono::seconds(120)), 0) << graph.output();
    // It ends on the last clock step; one that never sent (its raw participants did not match
    // the graph: seen once in CI, the writer still silent 20 s after the graph's end) runs again.
    const int raw_exit = raw.wait(std::chrono::seconds(20));
    if (raw_writer_missed_the_graph(raw_exit != 0 || raw.output().find("sent ") == std::string::npos, attempt, 2))
      continue;
    ASSERT_EQ(raw_exit, 0) << raw.output();
    out = graph.output();
    sent = raw.output();
    break;
  }
  const auto direct = run_command(kOmni + " simulate --quiet --scenario " + kPaper +
                                  " --set observer.type=sliding_mode --log " + dir + "/direct.log");
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_EQ(run_command("cmp " + dir + "/direct.log " + dir + "/omni.log").exit_code, 0) << "a malformed sample was used\n"
                                                                                          << out;
  expect_counted(out, sent, "/omni/plant", "wheel_command", "/omni/wheel_command");
  expect_counted(out, sent, "/omni/controller", "state_estimate", "/omni/state_estimate");
  expect_counted(out, sent, "/omni/controller", "reference", "/omni/reference");
  expect_counted(out, sent, "/omni/controller", "hardware_status", "/omni/hardware_status", false);
  expect_counted(out, sent, "/omni/observer", "measured_pose", "/omni/measured_pose");
  expect_counted(out, sent, "/omni/trajectory", "clock", "/clock");
}

// Realtime (bringup/paper_realtime.yaml, four processes, time scale 1: 600 periods of 0.1 s):
// the same bytes for the whole run. The robot keeps its controller: (nearly) every period is
// computed, and the launch ends on the time owner's marker with exit 0.
TEST(WireFuzz, RealtimeMalformedCdrOnEveryTopicIsCountedAndTheRobotKeepsItsController) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  const std::string dir = ::testing::TempDir() + "omni_wire_fuzz_rt_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string env = graph_env();
  Child graph(env + kOmni + " launch " + kSrc + "/bringup/paper_realtime.yaml --arg time_scale=1 --arg params=" + kSrc +
                  "/config/paper_scenario.yaml --log-dir " + dir,
              dir + "/graph.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 90" +
                attacks({"wheel_command", "state_estimate", "reference", "ground_truth", "clock", "hardware_status"}),
            dir + "/raw.txt");
  ASSERT_EQ(graph.wait(std::chrono::seconds(120)), 0) << graph.output();
  ASSERT_EQ(raw.wait(std::chrono::seconds(100)), 0) << raw.output();
  const std::string out = graph.output(), sent = raw.output();
  expect_counted(out, sent, "/omni/plant", "wheel_command", "/omni/wheel_command");
  expect_counted(out, sent, "/omni/controller", "state_estimate", "/omni/state_estimate");
  expect_counted(out, sent, "/omni/controller", "reference", "/omni/reference");
  expect_counted(out, sent, "/omni/controller", "hardware_status", "/omni/hardware_status", false);
  expect_counted(out, sent, "/omni/observer", "ground_truth", "/omni/ground_truth");
  expect_counted(out, sent, "/omni/trajectory", "clock", "/clock");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/controller inputs: ([0-9]+) periods"))) << out;
  EXPECT_GE(std::stoi(m[1]), 540) << m[0];
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/plant wheel_command: ([0-9]+) periods.*, ([0-9]+) deadline misses")))
      << out;
  EXPECT_LT(std::stoi(m[2]), std::stoi(m[1]) / 4) << m[0];
}
