// The 34-column run log of ../shared/reference-data (the authors' layout), written by the
// direct runner and by the graph's controller component, read by `omni report`.
//
//  1 t | 2-4 q measured | 5-7 q_dot estimate | 8-10 q_d | 11-13 q_d_dot | 14-16 q_d_ddot
//  17-19 q - q_d | 20-22 velocity error | 23-25 s | 26-28 torque | 29-31 rpm | 32-34 d_hat
//
// Rows are tab-separated, every value followed by a tab (as in the reference logs), numbers
// printed with 17 significant digits so that two logs compare byte for byte.
#pragma once

#include <array>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "omni/controller/controller.hpp"

namespace omni::scenario {

constexpr int kLogColumns = 34;
using LogRow = std::array<double, kLogColumns>;

// Memory the direct runner may reserve for a run's rows (all kept in memory); longer runs are
// refused at load time (load_scenario) rather than failing with std::bad_alloc.
inline constexpr std::size_t kMaxInMemoryLogBytes = std::size_t{1} << 30;  // 1 GiB

namespace col {
constexpr int t = 0, q = 1, q_dot = 4, q_d = 7, q_d_dot = 10, q_d_ddot = 13, error = 16,
              error_dot = 19, s = 22, torque = 25, rpm = 28, d_hat = 31;
}

LogRow make_row(double t, const observer::Estimate& est, const trajectory::ReferencePoint& ref,
                const control::ControllerOutput& out);

// Appends one formatted row (with '\n') to `out`.
void append_row(std::string& out, const LogRow& row);

// Writes a log so that it is never seen half-written: rows go to "<path>.tmp", and
// commit() flushes, fsyncs and renames it onto <path>. Without commit() the temporary
// file is removed.
//
// A component's log (LogOpen::Continue) writes every row through to the file as it comes
// (one write per row: a SIGKILL loses at most the row being written), and a respawned
// component continues its predecessor's "<path>.tmp" after its last complete row (a torn
// last row is cut off) instead of starting a new one: nothing computed before a crash is lost.
enum class LogOpen {
  Fresh,     // a new .tmp (an old one is replaced); rows buffered (omni simulate, reports)
  Stream,    // a new .tmp; every row written through (a component's first start)
  Continue,  // continue an existing .tmp after its last complete row (else a new one); written through
};

class LogWriter {
 public:
  explicit LogWriter(std::string path, LogOpen mode = LogOpen::Fresh);
  // Continue: the complete rows found in the .tmp (0 when there was none) and the time
  // column of the last one (-inf when none).
  long kept_rows() const { return kept_rows_; }
  double last_time() const { return last_time_; }
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  void add(const LogRow& row);
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush_buffer();
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  bool write_through_ = false;
  long kept_rows_ = 0;
  double last_time_ = -1e308;
};

class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads a log (ours or the reference logs: tabs or spaces, trailing tab, CRLF or LF).
// Throws LogError naming the file and line of the first bad row.
std::vector<LogRow> read_log(const std::string& path);

}  // namespace omni::scenario
