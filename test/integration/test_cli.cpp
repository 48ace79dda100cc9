// The omni executable as a user runs it.
#include <gtest/gtest.h>

#include <fstream>

#include "../support/run_command.hpp"
#include "omni/scenario/log_format.hpp"

using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
const std::string kRef = OMNI_REFERENCE_DIR;
std::string tmp(const std::string& name) { return ::testing::TempDir() + name; }
}  // namespace

TEST(Cli, ReportOnReferenceLogsPrintsTable1) {
  const auto r = run_command(kOmni + " report " + kRef + "/robotino_conventional.txt " + kRef +
                             "/robotino_intelligent.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"E_x               32.39           1.35           95.83",
                          "E_y               32.32           1.23           96.19",
                          "E_phi            397.45           1.09           99.73"})
    EXPECT_NE(r.output.find(row), std::string::npos) << r.output;
  const auto j = run_command(kOmni + " report " + kRef + "/robotino_conventional.txt " + kRef +
                             "/robotino_intelligent.txt --json");
  ASSERT_EQ(j.exit_code, 0);
  EXPECT_EQ(j.output.front(), '{');
  EXPECT_NE(j.output.find("\"reduction_percent\""), std::string::npos);
}

TEST(Cli, SimulateWritesLogsThatRoundTripThroughReport) {
  const std::string conv = tmp("cli_conv.log"), intel = tmp("cli_intel.log");
  for (const auto& [name, path] : {std::pair{"conventional", conv}, std::pair{"intelligent", intel}}) {
    const auto r = run_command(kOmni + " simulate --scenario " + kPaper + " --controller " + name + " --log " + path);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto rows = omni::scenario::read_log(intel);
  EXPECT_EQ(rows.size(), 600u);
  // Round-trip precision: re-simulating gives the same bytes.
  const auto again = run_command(kOmni + " simulate --quiet --scenario " + kPaper + " --controller intelligent --log " + intel + ".2");
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(run_command("cmp " + intel + " " + intel + ".2").exit_code, 0);
  const auto report = run_command(kOmni + " report " + conv + " " + intel);
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("(300 samples)"), std::string::npos);
  EXPECT_NE(report.output.find("peak torque wheel 1"), std::string::npos);
}

TEST(Cli, BadParameterFileExitsWithCode2NamingTheKey) {
  const std::string bad = tmp("cli_bad.yaml");
  std::ofstream(bad) << "controller:\n  ros__parameters:\n    rbf: {eta: [30.0, -1.0, 35.0]}\n";
  const auto r = run_command(kOmni + " simulate --scenario " + kPaper + " --scenario " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("controller.rbf.eta"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(0, 1000000]"), std::string::npos) << r.output;
}

TEST(Cli, UsageErrorsExitWithCode2) {
  EXPECT_EQ(run_command(kOmni + " simulate").exit_code, 2);
  EXPECT_EQ(run_command(kOmni + " simulate --scenario " + kPaper + " --controller fuzzy").exit_code, 2);
  EXPECT_EQ(run_command(kOmni + " simulate --scenario " + kPaper + " --bogus").exit_code, 2);
  EXPECT_EQ(run_command(kOmni + " report onlyone.log").exit_code, 2);
  EXPECT_EQ(run_command(kOmni + " nosuchcommand").exit_code, 2);
  const auto missing = run_command(kOmni + " report /nonexistent/a.log /nonexistent/b.log");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/nonexistent/a.log"), std::string::npos);
}
