// What omni launch prints (issue 20): one line when each process starts (name, pid), exits
// or respawns, and a last line with the outcome; --quiet keeps only errors; --log-dir and the
// --record folder are created when missing.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::graph_env;
using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "omni_launch_out_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf " + d);
  return d;
}

// The paper graph in one container, and a process that fails at start (a Fast DDS profile
// that does not exist), with `extra` keys.
std::string failing_launch(const std::string& dir, const std::string& extra, const std::string& ns = "/omni") {
  const std::string file = dir + "/failing.yaml";
  std::ofstream(file) << "processes:\n  - name: graph\n    type: container\n    namespace: /omni\n    parameters: [" +
                             kPaper + "]\n"
                             "    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}]\n"
                             "  - name: crasher\n    type: component\n    plugin: trajectory\n    node: other\n"
                             "    namespace: " + ns + "\n    parameters: [" + kPaper + "]\n"
                             "    env: {OMNI_FASTDDS_PROFILE: /nonexistent/profile.xml}\n" + extra;
  return file;
}

int count(const std::string& text, const std::regex& re) {
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}
}  // namespace

TEST(LaunchOutput, EachProcessStartAndExitIsALineAndTheLastLineIsTheOutcome) {
  const std::string dir = fresh_dir("lines");
  const std::string logs = dir + "/not/yet/there";  // created by --log-dir
  const auto r = run_command(graph_env() + kOmni + " launch " + kSrc +
                             "/bringup/paper_processes.yaml --arg controller=intelligent --log-dir " + logs);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* p : {"trajectory", "plant", "observer", "controller"}) {
    EXPECT_EQ(count(r.output, std::regex(std::string("omni launch: started '") + p + "' \\(pid [0-9]+\\)\n")), 1)
        << p << ":\n" << r.output;
    EXPECT_EQ(count(r.output, std::regex(std::string("omni launch: process '") + p +
                                         "' \\(pid [0-9]+\\) exited with status 0\n")),
              1)
        << p << ":\n" << r.output;
  }
  // The last line: the outcome.
  std::string last = r.output.substr(0, r.output.size() - 1);
  last = last.substr(last.rfind('\n') + 1);
  EXPECT_TRUE(std::regex_match(last, std::regex("omni launch: done: 4 processes exited with status 0 in [0-9.]+ s")))
      << last;
  struct stat st;
  EXPECT_EQ(::stat((logs + "/omni.log").c_str(), &st), 0) << "no log in the created --log-dir";
  run_command("rm -rf " + dir);
}

TEST(LaunchOutput, QuietPrintsNothingOnSuccess) {
  const std::string dir = fresh_dir("quiet");
  const auto r = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_container.yaml --quiet --log-dir " +
                             dir + "/logs");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("omni launch:"), std::string::npos) << r.output;
  run_command("rm -rf " + dir);
}

TEST(LaunchOutput, AFailureIsReportedEvenWhenQuietAndTheOutcomeNamesIt) {
  const std::string dir = fresh_dir("fail");
  run_command("mkdir -p " + dir);
  const std::string file = failing_launch(dir, "");
  for (const std::string quiet : {"", " --quiet"}) {
    const auto r = run_command(graph_env() + kOmni + " launch " + file + quiet);
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("omni launch: process 'crasher' (pid "), std::string::npos) << quiet << r.output;
    EXPECT_NE(r.output.find("exited with status"), std::string::npos) << quiet << r.output;
    EXPECT_NE(r.output.find("omni launch: failed: 'crasher' exited with status"), std::string::npos) << quiet << r.output;
    EXPECT_EQ(r.output.find("started 'crasher'") != std::string::npos, quiet.empty()) << quiet << r.output;
  }
  run_command("rm -rf " + dir);
}

TEST(LaunchOutput, RespawnsAreLines) {
  // A process that fails at once, respawned twice: one line per start, exit and respawn. (In a
  // namespace of its own: no start barrier with the graph.)
  const std::string dir = fresh_dir("respawn");
  run_command("mkdir -p " + dir);
  const std::string file =
      failing_launch(dir, "    respawn: on_failure\n    respawn_delay: 0.05\n    respawn_limit: 2\n    on_exit: continue\n",
                     "/other");
  const auto r = run_command(graph_env() + kOmni + " launch " + file);
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, std::regex("omni launch: respawning 'crasher' in [0-9.e-]+ s \\([12] of at most 2\\)\n")), 2)
      << r.output;
  EXPECT_EQ(count(r.output, std::regex("omni launch: respawned 'crasher' \\(pid [0-9]+\\) with --resume\n")), 2)
      << r.output;
  EXPECT_EQ(count(r.output, std::regex("omni launch: process 'crasher' \\(pid [0-9]+\\) exited with status")), 3)
      << r.output;
  const auto quiet = run_command(graph_env() + kOmni + " launch " + file + " --quiet");
  EXPECT_EQ(quiet.output.find("respawning"), std::string::npos) << quiet.output;
  run_command("rm -rf " + dir);
}

TEST(LaunchOutput, RecordFolderIsCreated) {
  const std::string dir = fresh_dir("record");
  const auto r = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_container.yaml --quiet --record " +
                             dir + "/rec/run.mcap");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  struct stat st;
  EXPECT_EQ(::stat((dir + "/rec/run.mcap").c_str(), &st), 0) << r.output;
  run_command("rm -rf " + dir);
}
