// omni study as a user runs it: its rows equal omni simulate's, bit for bit; an interrupted
// study (SIGINT) resumes to the same CSV; a bad study file names the key.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/run_command.hpp"
#include "omni/bringup/log_format.hpp"
#include "omni/bringup/report.hpp"

using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
std::string tmp(const std::string& name) { return ::testing::TempDir() + "omni_study_" + name; }

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') { out.back() += '"'; ++i; }
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') quoted = true;
    else if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}
std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}
// A row without its last field (wall time, the only one that may differ between runs).
std::string without_wall_time(const std::string& row) { return row.substr(0, row.rfind(',')); }

std::string write_study(const std::string& name, const std::string& duration, int seeds) {
  std::string seed_axis;
  for (int s = 1; s <= seeds; ++s)
    seed_axis += "    s" + std::to_string(s) + ": [observer.measurement.seed=" + std::to_string(s) + "]\n";
  const std::string path = tmp(name + ".yaml");
  std::ofstream(path) << "name: " << name << "\nbase: [" << kPaper << "]\nset: [run.duration=" << duration
                      << "]\nwindow: [" << std::stod(duration) / 2 << ", " << duration << "]\naxes:\n"
                      << "  controller:\n    conventional: [controller.type=conventional]\n"
                         "    intelligent: [controller.type=intelligent]\n    smc: [controller.type=smc]\n"
                         "  condition:\n    nominal: []\n"
                         "    noisy: [\"observer.measurement.noise_std=[0.002, 0.002, 0.005]\"]\n"
                         "    heavy: [plant.friction.scale=2.0, plant.payload.mass=3.0, \"plant.payload.offset=[0.05, 0.0]\"]\n"
                         "  seed:\n"
                      << seed_axis;
  return path;
}
}  // namespace

TEST(StudyCli, RowsEqualOmniSimulateBitForBit) {
  const std::string study = write_study("equal", "20", 2), out = tmp("equal_out");
  const auto r = run_command(kOmni + " study " + study + " --out " + out + " --fresh --no-plots --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = lines(out + "/study.csv");
  ASSERT_EQ(rows.size(), 1u + 3 * 3 * 2);
  const auto header = split_csv(rows[0]);
  auto col = [&](const std::string& n) { return static_cast<size_t>(std::find(header.begin(), header.end(), n) - header.begin()); };
  for (size_t pick : {1u, 10u, 18u}) {  // conventional/nominal, intelligent/heavy, smc/heavy
    const auto f = split_csv(rows[pick]);
    std::string cmd = kOmni + " simulate --quiet --scenario " + kPaper + " --log " + out + "/rerun.log";
    std::stringstream ss(f[col("overrides")]);
    std::string o;
    while (std::getline(ss, o, ';')) cmd += " --set '" + o + "'";
    const auto sim = run_command(cmd);
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const auto m = omni::bringup::compute_metrics(omni::bringup::read_log(out + "/rerun.log"), 10, 20);
    const char* xyz[3] = {"x", "y", "phi"};
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(std::strtod(f[col(std::string("sum_abs_") + xyz[i])].c_str(), nullptr), m.sum_abs[i]) << f[0];
      EXPECT_EQ(std::strtod(f[col(std::string("rms_") + xyz[i])].c_str(), nullptr), m.rms[i]) << f[0];
      EXPECT_EQ(std::strtod(f[col(std::string("max_abs_") + xyz[i])].c_str(), nullptr), m.max_abs[i]) << f[0];
      EXPECT_EQ(std::strtod(f[col("torque_peak_" + std::to_string(i + 1))].c_str(), nullptr), m.torque_peak[i]) << f[0];
    }
    EXPECT_GT(m.sum_abs[0], 0.0);
  }
  // The summary and its tables exist.
  std::ifstream md(out + "/summary.md");
  std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("## controller x condition"), std::string::npos);
}

TEST(StudyCli, InterruptedStudyResumesToTheSameCsv) {
  const std::string study = write_study("resume", "300", 12);  // 108 runs of 300 s
  const std::string whole = tmp("resume_whole"), parts = tmp("resume_parts");
  ASSERT_EQ(run_command(kOmni + " study " + study + " --out " + whole + " --fresh --no-plots --quiet").exit_code, 0);
  run_command("rm -rf " + parts);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::execl(kOmni.c_str(), kOmni.c_str(), "study", study.c_str(), "--out", parts.c_str(), "--no-plots", "--quiet",
            "--jobs", "1", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Interrupt once a few runs are journaled.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (lines(parts + "/journal.csv").size() < 6 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);  // stopped, not finished
  const size_t journaled = lines(parts + "/journal.csv").size() - 1;
  EXPECT_GE(journaled, 5u);
  EXPECT_LT(journaled, 108u);
  const auto resumed = run_command(kOmni + " study " + study + " --out " + parts + " --no-plots");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming resume: " + std::to_string(journaled) + " of 108"), std::string::npos)
      << resumed.output;
  auto a = lines(whole + "/study.csv"), b = lines(parts + "/study.csv");
  ASSERT_EQ(a.size(), 109u);
  ASSERT_EQ(a.size(), b.size());
  std::vector<std::string> sa, sb;
  for (const auto& l : a) sa.push_back(without_wall_time(l));
  for (const auto& l : b) sb.push_back(without_wall_time(l));
  std::sort(sa.begin(), sa.end());
  std::sort(sb.begin(), sb.end());
  EXPECT_EQ(sa, sb);
  // Finished ids were not run twice: the journal holds each id once.
  const auto journal = lines(parts + "/journal.csv");
  std::vector<std::string> ids;
  for (size_t i = 1; i < journal.size(); ++i) ids.push_back(split_csv(journal[i])[0]);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
  EXPECT_EQ(ids.size(), 108u);
}

TEST(StudyCli, BadStudyFileExitsWithCode2NamingTheAxisValue) {
  const std::string bad = tmp("bad.yaml");
  std::ofstream(bad) << "base: [" << kPaper << "]\naxes:\n  controller:\n    fuzzy: [controller.type=fuzzy]\n";
  const auto r = run_command(kOmni + " study " + bad + " --out " + tmp("bad_out") + " --no-plots");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("axes.controller.fuzzy"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("intelligent|conventional|pid|smc"), std::string::npos) << r.output;
  const std::string typo = tmp("typo.yaml");
  std::ofstream(typo) << "base: [" << kPaper << "]\naxis: {}\n";
  const auto t = run_command(kOmni + " study " + typo + " --no-plots");
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.output.find("axis"), std::string::npos) << t.output;
}
