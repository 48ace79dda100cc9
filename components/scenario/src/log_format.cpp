#include "omni/scenario/log_format.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <unistd.h>

namespace omni::scenario {

LogRow make_row(double t, const observer::Estimate& est, const trajectory::ReferencePoint& ref,
                const control::ControllerOutput& out) {
  LogRow r{};
  r[col::t] = t;
  for (int i = 0; i < 3; ++i) {
    r[col::q + i] = est.q(i);
    r[col::q_dot + i] = est.q_dot(i);
    r[col::q_d + i] = ref.q(i);
    r[col::q_d_dot + i] = ref.q_dot(i);
    r[col::q_d_ddot + i] = ref.q_ddot(i);
    r[col::error + i] = out.error(i);
    r[col::error_dot + i] = out.error_dot(i);
    r[col::s + i] = out.combined_error(i);
    r[col::torque + i] = out.torque(i);
    r[col::rpm + i] = out.wheel_speed_rpm(i);
    r[col::d_hat + i] = out.d_hat(i);
  }
  return r;
}

// Each value as printf's "%.17g" writes it (round-trip exact). std::to_chars with
// chars_format::general and a precision is specified as that conversion, byte for byte
// (the log format is unchanged; test LogFormat.ValuesAreWrittenAsPrintfG17 checks it on
// 1.5 million values), and takes about a third of snprintf's time: 600 rows of 40 values
// cost a 60 s scenario ~3.6 ms with snprintf, ~1.2 ms with to_chars.
void append_row(std::string& out, const LogRow& row) {
  char buf[40];
  for (double v : row) {
    const auto r = std::to_chars(buf, buf + sizeof buf - 1, v, std::chars_format::general, 17);
    *r.ptr = '\t';
    out.append(buf, static_cast<size_t>(r.ptr + 1 - buf));
  }
  out.push_back('\n');
}

namespace {
// The length of the prefix of `text` made of complete rows (each ending in '\n' with
// kLogColumns finite numbers), their count and the time of the last one.
size_t complete_rows(const std::string& text, long& rows, double& last_t) {
  size_t good = 0, start = 0;
  rows = 0;
  while (start < text.size()) {
    const size_t nl = text.find('\n', start);
    if (nl == std::string::npos) break;  // a torn last row
    const std::string line = text.substr(start, nl - start);
    const char* p = line.c_str();
    int n = 0;
    double first = 0;
    bool ok = true;
    while (*p && ok) {
      while (*p == ' ' || *p == '\t') ++p;
      if (!*p) break;
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      ok = end != p && std::isfinite(v) && (!*end || *end == ' ' || *end == '\t') && n < kLogColumns;
      if (n == 0) first = v;
      ++n;
      p = end;
    }
    if (!ok || n != kLogColumns) break;  // not a row we wrote: keep what came before
    ++rows;
    last_t = first;
    good = nl + 1;
    start = nl + 1;
  }
  return good;
}
}  // namespace

LogWriter::LogWriter(std::string path, LogOpen mode)
    : path_(std::move(path)), tmp_(path_ + ".tmp"), write_through_(mode != LogOpen::Fresh) {
  if (mode == LogOpen::Continue) {
    std::ifstream in(tmp_, std::ios::binary);
    if (in) {
      const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      const size_t keep = complete_rows(text, kept_rows_, last_time_);
      if (keep < text.size() && ::truncate(tmp_.c_str(), static_cast<off_t>(keep)) != 0)
        throw LogError(tmp_ + ": cannot cut the torn last row: " + std::strerror(errno));
      file_ = std::fopen(tmp_.c_str(), "ab");
      if (!file_) throw LogError(tmp_ + ": cannot continue the log: " + std::strerror(errno));
      return;
    }
  }
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw LogError(path_ + ": cannot create the log: " + std::strerror(errno));
}

LogWriter::~LogWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_.c_str());
  }
}

void LogWriter::flush_buffer() {
  if (buffer_.empty()) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    throw LogError(path_ + ": write failed: " + std::strerror(errno));
  buffer_.clear();
}

void LogWriter::add(const LogRow& row) {
  append_row(buffer_, row);
  if (write_through_) {
    flush_buffer();
    if (std::fflush(file_) != 0) throw LogError(path_ + ": write failed: " + std::strerror(errno));
  } else if (buffer_.size() > (1u << 16)) {
    flush_buffer();
  }
}

void LogWriter::commit() {
  if (!file_) return;
  flush_buffer();
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
    throw LogError(path_ + ": cannot flush the log: " + std::strerror(errno));
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw LogError(path_ + ": cannot move the finished log into place: " + std::strerror(errno));
}

std::vector<LogRow> read_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LogError(path + ": cannot open the log");
  std::vector<LogRow> rows;
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;  // blank line
    if (line[first] == '#') continue;          // comment
    LogRow row{};
    int n = 0;
    const char* p = line.c_str();
    while (*p) {
      while (*p == ' ' || *p == '\t') ++p;
      if (!*p) break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || (*end && *end != ' ' && *end != '\t'))
        throw LogError(path + ":" + std::to_string(line_no) + ": column " + std::to_string(n + 1) +
                       " is not a number");
      if (n >= kLogColumns)
        throw LogError(path + ":" + std::to_string(line_no) + ": more than " +
                       std::to_string(kLogColumns) + " columns");
      if (!std::isfinite(v))
        throw LogError(path + ":" + std::to_string(line_no) + ": column " + std::to_string(n + 1) +
                       " is not finite");
      row[n++] = v;
      p = end;
    }
    if (n != kLogColumns)
      throw LogError(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(kLogColumns) +
                     " columns, found " + std::to_string(n));
    rows.push_back(row);
  }
  if (rows.empty()) throw LogError(path + ": the log holds no rows");
  return rows;
}

}  // namespace omni::scenario
