// omni study as a user runs it: its rows equal omni simulate's, bit for bit; an interrupted
// study (SIGINT, a journal cut mid-line) resumes to the same CSV; a study edited and rerun into
// its old directory recomputes exactly the runs the edit changed and ends equal to a fresh run;
// a bad study file names the key.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "../support/run_command.hpp"
#include "omni/scenario/log_format.hpp"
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

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }
std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
// study.csv: run id -> row.
std::map<std::string, std::string> rows_by_id(const std::string& dir) {
  std::map<std::string, std::string> out;
  const auto l = lines(dir + "/study.csv");
  for (size_t i = 1; i < l.size(); ++i) out[split_csv(l[i])[0]] = l[i];
  return out;
}
std::string field(const std::string& dir, const std::string& row, const std::string& name) {
  const auto header = split_csv(lines(dir + "/study.csv").at(0));
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? "<no column " + name + ">" : split_csv(row).at(static_cast<size_t>(it - header.begin()));
}
// Every row of `dir` equals the same run's row of `fresh` but for the wall time (rows in the
// same matrix order too).
void expect_same_rows(const std::string& dir, const std::string& fresh) {
  const auto a = lines(dir + "/study.csv"), b = lines(fresh + "/study.csv");
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(without_wall_time(a[i]), without_wall_time(b[i])) << "row " << i;
}
std::string run_study(const std::string& study, const std::string& out, const std::string& extra = "") {
  const auto r = run_command(kOmni + " study " + study + " --out " + out + " --no-plots " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}
// "resuming NAME: R of N runs reused ...; C recomputed ..." as counts (-1: not printed).
struct Counts {
  long reused = -1, recomputed = 0, never_run = 0;
};
Counts counts(const std::string& output) {
  Counts c;
  std::smatch m;
  if (std::regex_search(output, m, std::regex(R"(: (\d+) of \d+ runs reused)"))) c.reused = std::stol(m[1]);
  if (std::regex_search(output, m, std::regex(R"(; (\d+) recomputed)"))) c.recomputed = std::stol(m[1]);
  if (std::regex_search(output, m, std::regex(R"(; (\d+) not run before)"))) c.never_run = std::stol(m[1]);
  return c;
}

// 3 controllers x 3 conditions x 2 seeds of 20 s; `noise` is the noisy condition's noise_std,
// `set_noise` the noise of every run (the study's `set:`), `extra_condition` more condition values.
std::string small_study(const std::string& name, const std::string& noise = "[0.002, 0.002, 0.005]",
                        const std::string& set_noise = "[0.0, 0.0, 0.0]", const std::string& extra_condition = "") {
  const std::string path = tmp(name + ".yaml");
  write_file(path, "name: " + name + "\nbase: [" + kPaper + "]\n" +
                       "set: [run.duration=20, \"observer.measurement.noise_std=" + set_noise + "\"]\n" +
                       "window: [10, 20]\naxes:\n"
                       "  controller:\n    conventional: [controller.type=conventional]\n"
                       "    intelligent: [controller.type=intelligent]\n    smc: [controller.type=smc]\n"
                       "  condition:\n    nominal: []\n"
                       "    noisy: [\"observer.measurement.noise_std=" + noise + "\"]\n"
                       "    heavy: [plant.friction.scale=2.0, plant.payload.mass=3.0]\n" +
                       extra_condition +
                       "  seed:\n    s1: [observer.measurement.seed=1]\n    s2: [observer.measurement.seed=2]\n");
  return path;
}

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
    const auto m = omni::bringup::compute_metrics(omni::scenario::read_log(out + "/rerun.log"), 10, 20);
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

// Stops a study with `signal` once a few runs are journaled, resumes it with the same command,
// and checks that the CSV equals an uninterrupted run's and that no finished run ran twice.
namespace {
void interrupt_and_resume(const std::string& name, int signal) {
  const std::string study = write_study(name, "300", 12);  // 108 runs of 300 s
  const std::string whole = tmp(name + "_whole"), parts = tmp(name + "_parts");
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
  ::kill(pid, signal);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (signal == SIGINT) {
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);  // stopped, not finished
  } else {
    ASSERT_TRUE(WIFSIGNALED(status));
  }
  const size_t journaled = lines(parts + "/journal.csv").size() - 1;
  EXPECT_GE(journaled, 5u);
  EXPECT_LT(journaled, 108u);
  const auto resumed = run_command(kOmni + " study " + study + " --out " + parts + " --no-plots");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming " + name + ": " + std::to_string(journaled) + " of 108 runs reused"),
            std::string::npos)
      << resumed.output;
  EXPECT_NE(resumed.output.find("(" + std::to_string(journaled) + " reused, 0 recomputed, " +
                                std::to_string(108 - journaled) + " new)"),
            std::string::npos)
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
}  // namespace

TEST(StudyCli, InterruptedStudyResumesToTheSameCsv) { interrupt_and_resume("resume", SIGINT); }

// SIGKILL: no chance to clean up; the journal, appended and fsynced row by row, is enough.
TEST(StudyCli, KilledStudyResumesToTheSameCsv) { interrupt_and_resume("killed", SIGKILL); }

TEST(StudyCli, BadStudyFileExitsWithCode2NamingTheAxisValue) {
  const std::string bad = tmp("bad.yaml");
  std::ofstream(bad) << "base: [" << kPaper << "]\naxes:\n  controller:\n    fuzzy: [controller.type=fuzzy]\n";
  const auto r = run_command(kOmni + " study " + bad + " --out " + tmp("bad_out") + " --no-plots");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("axes.controller.fuzzy': does not load (line 4)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("intelligent|conventional|pid|smc"), std::string::npos) << r.output;
  const std::string typo = tmp("typo.yaml");
  std::ofstream(typo) << "base: [" << kPaper << "]\naxis: {}\n";
  const auto t = run_command(kOmni + " study " + typo + " --no-plots");
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.output.find("key 'axis': unknown key (one of name|base|set|window|axes) (line 2)"), std::string::npos)
      << t.output;
}

// The issue's reproduction at a small scale: edit the study's `set:` (the noise of every run),
// rerun into the old directory: every run is recomputed and every row equals a fresh run's.
TEST(StudyCli, EditedStudyRerunIntoItsOldFolderEqualsAFreshRun) {
  const std::string dir = tmp("edited"), fresh = tmp("edited_fresh");
  run_command("rm -rf " + dir + " " + fresh);
  run_study(small_study("edited", "[0.002, 0.002, 0.005]", "[0.001, 0.001, 0.002]"), dir);
  const auto before = rows_by_id(dir);
  ASSERT_EQ(before.size(), 18u);
  const std::string study = small_study("edited", "[0.002, 0.002, 0.005]", "[0.003, 0.003, 0.002]");
  const std::string output = run_study(study, dir);
  const Counts c = counts(output);
  EXPECT_EQ(c.reused, 0) << output;
  EXPECT_EQ(c.recomputed, 18) << output;
  EXPECT_NE(output.find("(0 reused, 18 recomputed, 0 new)"), std::string::npos) << output;
  run_study(study, fresh, "--fresh");
  expect_same_rows(dir, fresh);
  // The rows say what they were computed from: the new noise, a new parameter hash where the
  // noise reached the run (the noisy condition overrides it), this omni's version.
  const std::string version = run_command(kOmni + " --version").output;
  for (const auto& [id, row] : rows_by_id(dir)) {
    EXPECT_NE(field(dir, row, "overrides").find("noise_std=[0.003, 0.003, 0.002]"), std::string::npos) << id;
    // The noisy condition sets its own noise after `set:`: the same parameters, but its
    // overrides column changed, so it is recomputed too (its row must show what it ran with).
    if (id.find("condition=noisy") == std::string::npos) {
      EXPECT_NE(field(dir, row, "params_hash"), field(dir, before.at(id), "params_hash")) << id;
    } else {
      EXPECT_EQ(field(dir, row, "params_hash"), field(dir, before.at(id), "params_hash")) << id;
    }
    EXPECT_NE(field(dir, row, "study_hash"), field(dir, before.at(id), "study_hash")) << id;
    EXPECT_EQ("omni " + field(dir, row, "omni_version") + "\n", version) << id;
    EXPECT_EQ(field(dir, row, "params_hash").size(), 16u);
  }
  // Rerun once more: nothing changed, nothing is computed.
  EXPECT_EQ(counts(run_study(study, dir)).reused, 18);
}

// --set is part of what every run is computed from: its overrides column, its parameters
// hash; a rerun with another value recomputes every run it reaches, and equals a fresh run.
TEST(StudyCli, SetOnTheCommandLineIsPartOfWhatARunIsComputedFrom) {
  const std::string dir = tmp("cli_set"), fresh = tmp("cli_set_fresh");
  run_command("rm -rf " + dir + " " + fresh);
  const std::string study = small_study("cli_set");
  run_study(study, dir, "--set controller.rbf.eta=[30,30,35]");
  const auto before = rows_by_id(dir);
  ASSERT_EQ(before.size(), 18u);
  for (const auto& [id, row] : before)
    EXPECT_NE(field(dir, row, "overrides").find("controller.rbf.eta=[30,30,35]"), std::string::npos) << id;
  const std::string output = run_study(study, dir, "--set controller.rbf.eta=[20,20,35]");
  const Counts c = counts(output);
  // The conventional and smc controllers do not read rbf.eta: same parameters, but the
  // overrides column changed, so every run is recomputed and says what it ran with.
  EXPECT_EQ(c.reused, 0) << output;
  EXPECT_EQ(c.recomputed, 18) << output;
  run_study(study, fresh, "--fresh --set controller.rbf.eta=[20,20,35]");
  expect_same_rows(dir, fresh);
  for (const auto& [id, row] : rows_by_id(dir)) {
    const bool intelligent = id.find("controller=intelligent") != std::string::npos;
    if (intelligent) EXPECT_NE(field(dir, row, "params_hash"), field(dir, before.at(id), "params_hash")) << id;
    if (intelligent) EXPECT_NE(field(dir, row, "sum_abs_x"), field(dir, before.at(id), "sum_abs_x")) << id;  // eta_x changed
  }
  EXPECT_EQ(counts(run_study(study, dir, "--set controller.rbf.eta=[20,20,35]")).reused, 18);
  const auto bad = run_command(kOmni + " study " + study + " --out " + dir + " --set nonsense");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--set 'nonsense'"), std::string::npos) << bad.output;
  const auto unknown = run_command(kOmni + " study " + study + " --out " + dir + " --set controller.no_such_key=1");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("no_such_key"), std::string::npos) << unknown.output;
}

// An edit that only some runs see recomputes only those; the others keep their rows byte for
// byte (wall time included). The journal keeps every version, so an edit undone reuses the
// first rows again; a new axis value runs only its new runs; a comment changes nothing.
TEST(StudyCli, EditingOneAxisValueRecomputesOnlyTheRunsThatUseIt) {
  const std::string dir = tmp("partial"), fresh = tmp("partial_fresh");
  run_command("rm -rf " + dir + " " + fresh);
  run_study(small_study("partial"), dir);
  const auto first = rows_by_id(dir);
  ASSERT_EQ(first.size(), 18u);

  const std::string edited = small_study("partial", "[0.004, 0.004, 0.005]");  // the noisy condition only
  std::string output = run_study(edited, dir);
  Counts c = counts(output);
  EXPECT_EQ(c.reused, 12) << output;
  EXPECT_EQ(c.recomputed, 6) << output;
  EXPECT_NE(output.find("parameters: 6, study file: 6, omni version: 0"), std::string::npos) << output;
  const auto second = rows_by_id(dir);
  for (const auto& [id, row] : second) {
    if (id.find("condition=noisy") == std::string::npos) {
      EXPECT_EQ(row, first.at(id)) << "reused, so identical: " << id;
    } else {
      EXPECT_NE(field(dir, row, "params_hash"), field(dir, first.at(id), "params_hash")) << id;
      EXPECT_NE(field(dir, row, "sum_abs_x"), field(dir, first.at(id), "sum_abs_x")) << id;
    }
  }
  run_study(edited, fresh, "--fresh");
  expect_same_rows(dir, fresh);

  // Undo the edit (the file written again as it was): the first noisy rows are still in the
  // journal and match again.
  c = counts(run_study(small_study("partial"), dir));
  EXPECT_EQ(c.reused, 18);
  EXPECT_EQ(c.recomputed, 0);
  EXPECT_EQ(rows_by_id(dir), first);

  // A new condition and a comment: only the new runs run.
  const std::string grown = small_study("partial", "[0.002, 0.002, 0.005]", "[0.0, 0.0, 0.0]",
                                        "    # a comment\n    light: [plant.friction.scale=0.5]\n");
  output = run_study(grown, dir);
  c = counts(output);
  EXPECT_EQ(c.reused, 18) << output;
  EXPECT_EQ(c.recomputed, 0) << output;
  EXPECT_EQ(c.never_run, 6) << output;
  run_study(grown, fresh, "--fresh");
  expect_same_rows(dir, fresh);
}

// A row computed by another build of omni (here: the journal's version column rewritten) is
// computed again; the rows of this build are reused.
TEST(StudyCli, RunsOfAnotherOmniVersionAreRecomputed) {
  const std::string dir = tmp("version");
  run_command("rm -rf " + dir);
  const std::string study = small_study("version");
  run_study(study, dir);
  const auto before = lines(dir + "/study.csv");
  auto journal = lines(dir + "/journal.csv");
  const std::string version = field(dir, before.at(1), "omni_version");
  for (size_t i : {1u, 5u, 9u}) journal[i].replace(journal[i].find("," + version + ","), version.size() + 2, ",0.0.9+gabc,");
  std::string text;
  for (const auto& l : journal) text += l + "\n";
  write_file(dir + "/journal.csv", text);
  const std::string output = run_study(study, dir);
  const Counts c = counts(output);
  EXPECT_EQ(c.reused, 15) << output;
  EXPECT_EQ(c.recomputed, 3) << output;
  EXPECT_NE(output.find("parameters: 0, study file: 0, omni version: 3"), std::string::npos) << output;
  const auto after = lines(dir + "/study.csv");
  ASSERT_EQ(after.size(), before.size());
  for (size_t i = 0; i < after.size(); ++i) EXPECT_EQ(without_wall_time(after[i]), without_wall_time(before[i])) << i;
}

// Killed while a row was being written: the torn row is dropped and run again, the others are
// reused, and the CSV equals the uninterrupted run's.
TEST(StudyCli, AJournalCutMidLineResumesToTheSameCsv) {
  const std::string dir = tmp("torn");
  run_command("rm -rf " + dir);
  const std::string study = small_study("torn");
  run_study(study, dir);
  const auto whole = lines(dir + "/study.csv");
  const std::string journal = read_file(dir + "/journal.csv");
  const size_t last = journal.rfind('\n', journal.size() - 2);
  write_file(dir + "/journal.csv", journal.substr(0, last + 40));  // the last row cut after 39 characters
  std::remove((dir + "/study.csv").c_str());
  const std::string output = run_study(study, dir);
  const Counts c = counts(output);
  EXPECT_EQ(c.reused, 17) << output;
  EXPECT_EQ(c.never_run, 1) << output;
  const auto resumed = lines(dir + "/study.csv");
  ASSERT_EQ(resumed.size(), whole.size());
  for (size_t i = 0; i < whole.size(); ++i) EXPECT_EQ(without_wall_time(resumed[i]), without_wall_time(whole[i])) << i;
  EXPECT_EQ(lines(dir + "/journal.csv").size(), 19u);  // the torn line is gone, not kept beside its rerun
}

// A journal written before omni recorded provenance cannot be checked: exit code 2 naming the
// file and line, and the file is left exactly as it was.
TEST(StudyCli, AJournalWithoutProvenanceIsAConfigurationErrorAndStaysAsItIs) {
  const std::string dir = tmp("old_journal");
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string old = "run_id,controller,condition,seed,from,to,samples,overrides,wall_time\n"
                          "controller=smc/condition=nominal/seed=s1,smc,nominal,s1,10,20,101,\"\",0.01\n";
  write_file(dir + "/journal.csv", old);
  const auto r = run_command(kOmni + " study " + small_study("old_journal") + " --out " + dir + " --no-plots");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir + "/journal.csv:1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("params_hash"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--fresh"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(dir + "/journal.csv"), old);
  // --fresh starts over.
  EXPECT_EQ(counts(run_study(small_study("old_journal"), dir, "--fresh")).reused, -1);
  EXPECT_EQ(rows_by_id(dir).size(), 18u);
}

// Two axes' overrides that load alone but not together: exit code 2 naming the run, before any
// run is made or anything written.
TEST(StudyCli, ACombinationThatDoesNotLoadIsAConfigurationErrorBeforeAnyRun) {
  const std::string dir = tmp("conflict"), study = tmp("conflict.yaml");
  run_command("rm -rf " + dir);
  write_file(study, "base: [" + kPaper + "]\naxes:\n  rate:\n    r10: []\n    r20: [run.control_rate=20]\n"
                    "  plant:\n    p400: []\n    p250: [plant.rate=250]\n");
  const auto r = run_command(kOmni + " study " + study + " --out " + dir + " --no-plots");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("run rate=r20/plant=p250': does not load (lines 5, 8)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("whole multiple of control_rate"), std::string::npos) << r.output;
  EXPECT_NE(::access(dir.c_str(), F_OK), 0) << "nothing written";
}
