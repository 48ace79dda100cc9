#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>

#include "omni/bringup/report.hpp"

using namespace omni::bringup;
using namespace omni::scenario;

namespace {

const std::string kRef = OMNI_REFERENCE_DIR;
double round2(double v) { return std::round(v * 100.0) / 100.0; }
}  // namespace

TEST(Table1, ReproducedFromTheReferenceLogs) {
  const auto conv = compute_metrics(read_log(kRef + "/robotino_conventional.txt"), 30, 60);
  const auto intel = compute_metrics(read_log(kRef + "/robotino_intelligent.txt"), 30, 60);
  EXPECT_EQ(conv.samples, 150);
  EXPECT_EQ(intel.samples, 150);
  const double paper_conv[3] = {32.39, 32.32, 397.45};
  const double paper_intel[3] = {1.35, 1.23, 1.09};
  const double paper_red[3] = {95.83, 96.19, 99.73};
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(round2(conv.sum_abs[i]), paper_conv[i]);
    EXPECT_DOUBLE_EQ(round2(intel.sum_abs[i]), paper_intel[i]);
    EXPECT_DOUBLE_EQ(round2(reduction_percent(conv.sum_abs[i], intel.sum_abs[i], true)), paper_red[i]);
  }
  // docs/reproduction.md: unrounded, phi gives 99.72 %.
  EXPECT_NEAR(conv.sum_abs[2], 397.447368, 1e-6);
  EXPECT_NEAR(intel.sum_abs[2], 1.094262, 1e-6);
  EXPECT_DOUBLE_EQ(round2(reduction_percent(conv.sum_abs[2], intel.sum_abs[2], false)), 99.72);
}

TEST(Table1, TextAndJsonCarryTheNumbers) {
  Comparison c;
  c.conventional = compute_metrics(read_log(kRef + "/robotino_conventional.txt"), 30, 60);
  c.intelligent = compute_metrics(read_log(kRef + "/robotino_intelligent.txt"), 30, 60);
  const std::string table = format_table(c);
  for (const char* s : {"32.39", "1.35", "95.83", "32.32", "1.23", "96.19", "397.45", "1.09", "99.73", "RMS torque"})
    EXPECT_NE(table.find(s), std::string::npos) << s;
  const std::string json = format_json(c);
  EXPECT_NE(json.find("\"reduction_percent\""), std::string::npos);
  EXPECT_NE(json.find("\"samples\": 150"), std::string::npos);
}

TEST(LogFormat, RoundTripsBitForBit) {
  LogRow row;
  for (int i = 0; i < kLogColumns; ++i) row[i] = std::nextafter(0.1 * (i + 1), 1e9) * (i % 2 ? -1 : 1) / 3.0;
  const std::string path = ::testing::TempDir() + "omni_roundtrip.log";
  {
    LogWriter w(path);
    w.add(row);
    w.add(row);
    w.commit();
  }
  const auto rows = read_log(path);
  ASSERT_EQ(rows.size(), 2u);
  for (int i = 0; i < kLogColumns; ++i) EXPECT_EQ(rows[0][i], row[i]);
}

// A respawned component continues its predecessor's .tmp after the last complete row: the
// rows before the crash stay, a torn last row is cut off, nothing is truncated.
TEST(LogFormat, ContinueKeepsTheRowsOfTheProcessBeforeAndCutsATornRow) {
  const std::string path = ::testing::TempDir() + "omni_continue.log";
  std::remove((path + ".tmp").c_str());
  auto row_at = [](int k) {
    LogRow r{};
    for (int i = 0; i < kLogColumns; ++i) r[i] = 0.1 * k + i;
    return r;
  };
  const pid_t pid = ::fork();
  if (pid == 0) {  // the process before: "killed" after 5 rows, nothing committed or destroyed
    LogWriter w(path, LogOpen::Stream);
    for (int k = 0; k < 5; ++k) w.add(row_at(k));
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  {
    std::FILE* f = std::fopen((path + ".tmp").c_str(), "ab");
    std::fputs("0.5\t1\t2", f);  // a torn row
    std::fclose(f);
  }
  {
    LogWriter w(path, LogOpen::Continue);
    EXPECT_EQ(w.kept_rows(), 5);
    EXPECT_DOUBLE_EQ(w.last_time(), 0.4);
    for (int k = 5; k < 8; ++k) w.add(row_at(k));
    w.commit();
  }
  const auto rows = read_log(path);
  ASSERT_EQ(rows.size(), 8u);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(rows[k], row_at(k)) << k;
  // Without a .tmp, Continue starts a new log.
  LogWriter fresh(path + "_none", LogOpen::Continue);
  EXPECT_EQ(fresh.kept_rows(), 0);
}

// append_row() formats with std::to_chars; the format is printf's "%.17g" byte for byte
// (logs written before and after that change are identical), including signed zeros,
// subnormals, infinities and NaN, which a log does not normally hold.
TEST(LogFormat, ValuesAreWrittenAsPrintfG17) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> unit(-100.0, 100.0);
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.1, 1e16, 1e17, 1e-4, 1e-5, 9.9999999999999995e-5,
                                123456789012345678.0, 5e-324, 1e-310, std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                std::numeric_limits<double>::quiet_NaN()};
  for (int i = 0; i < 500000; ++i) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    values.push_back(v);                                                            // any bit pattern
    values.push_back(unit(rng));                                                    // what a log holds
    values.push_back(std::ldexp(unit(rng), static_cast<int>(rng() % 80) - 40));  // wide exponents
  }
  LogRow row{};
  std::string got, want;
  char buf[64];
  for (size_t i = 0; i < values.size(); i += kLogColumns) {
    got.clear();
    want.clear();
    for (int c = 0; c < kLogColumns; ++c) {
      row[c] = values[(i + c) % values.size()];
      want.append(buf, static_cast<size_t>(std::snprintf(buf, sizeof buf, "%.17g\t", row[c])));
    }
    want.push_back('\n');
    append_row(got, row);
    ASSERT_EQ(got, want) << "row starting at value " << i;
  }
}

TEST(LogFormat, UncommittedLogLeavesNoFile) {
  const std::string path = ::testing::TempDir() + "omni_uncommitted.log";
  std::remove(path.c_str());
  {
    LogWriter w(path);
    w.add(LogRow{});
  }
  std::FILE* f = std::fopen(path.c_str(), "r");
  EXPECT_EQ(f, nullptr);
  f = std::fopen((path + ".tmp").c_str(), "r");
  EXPECT_EQ(f, nullptr);
}

TEST(LogFormat, BadRowsAreNamed) {
  const std::string path = ::testing::TempDir() + "omni_bad.log";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("1\t2\t3\n", f);
    std::fclose(f);
  }
  try {
    read_log(path);
    FAIL();
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 34 columns"), std::string::npos) << e.what();
  }
}
