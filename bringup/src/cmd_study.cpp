// omni study FILE: every combination of a study's axes, in parallel, resumable.
//
// Output directory (--out, default out/study/<name>):
//   journal.csv   one line per finished run, appended and fsynced as each run ends; on a
//                 restart the runs named there are skipped (an interrupted study resumes)
//   study.csv     the journal sorted in matrix order, written when every run is done
//   summary.md    tables: every axis value's mean metrics, and the first axis against each other axis
//   *.png         heatmaps and box plots (tools/study_plots.py, run with /usr/bin/python3)
// SIGINT (Ctrl-C) stops cleanly: runs in flight finish and are journaled, exit code 130.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/study.hpp"
#include "omni/core/params.hpp"

#ifndef OMNI_SOURCE_DIR_FOR_TOOLS
#define OMNI_SOURCE_DIR_FOR_TOOLS "."
#endif

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni study FILE [--out DIR] [--jobs N] [--no-plots] [--quiet] [--fresh]\n\n"
    "Runs every combination of the study's axes (each axis a named list of override sets\n"
    "\"node.key=value\" over the base scenario) in the direct runner, on all cores. Each\n"
    "finished run is appended to DIR/journal.csv; rerunning the same command after an\n"
    "interruption (Ctrl-C) skips the runs already there. At the end writes DIR/study.csv\n"
    "(one row per run, matrix order), DIR/summary.md and plots (tools/study_plots.py).\n"
    "--fresh discards an existing journal. Default DIR: out/study/<name>.\n";

// Set by the SIGINT handler on the main thread, read by the worker threads: a lock-free
// atomic (signal-safe), not a volatile sig_atomic_t, which is safe against the handler only
// on the thread it interrupts (ThreadSanitizer: data race with the workers).
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free, "g_stop must be usable from a signal handler");
void on_sigint(int) { g_stop.store(1); }

bool mkdirs(const std::string& path) {
  std::string cur;
  std::stringstream ss(path);
  std::string part;
  if (!path.empty() && path[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  return true;
}

// A minimal CSV splitter (fields may be double-quoted, "" inside quotes).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') { out.back() += '"'; ++i; }
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

// Reads the journal: run id -> line. A torn last line (power cut mid-write) is dropped and
// the file truncated to its last complete line; a journal of another study is an error.
std::map<std::string, std::string> read_journal(const std::string& path, const std::string& header) {
  std::map<std::string, std::string> done;
  std::ifstream in(path, std::ios::binary);
  if (!in) return done;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  size_t complete = text.rfind('\n');
  complete = complete == std::string::npos ? 0 : complete + 1;
  if (complete != text.size()) {
    if (::truncate(path.c_str(), static_cast<off_t>(complete)) != 0)
      throw std::runtime_error(path + ": cannot drop the torn last line: " + std::strerror(errno));
    text.resize(complete);
  }
  std::stringstream ss(text);
  std::string line;
  bool first = true;
  const size_t fields = split_csv(header).size();
  while (std::getline(ss, line)) {
    if (first) {
      if (line != header)
        throw params::ConfigError(path, "", "this journal belongs to a study with other axes or columns "
                                            "(use --fresh or another --out)");
      first = false;
      continue;
    }
    const auto f = split_csv(line);
    if (f.size() != fields) continue;  // not a complete row: run it again
    done[f[0]] = line;
  }
  return done;
}

void append_synced(int fd, const std::string& line) {
  const std::string data = line + "\n";
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("journal write failed: ") + std::strerror(errno));
    }
    off += static_cast<size_t>(n);
  }
  ::fsync(fd);
}

std::string fmt_seconds(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1f s", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

void progress(size_t done, size_t total, size_t skipped, double elapsed) {
  const int width = 30;
  const double frac = total ? static_cast<double>(done) / total : 1.0;
  std::string bar(static_cast<size_t>(frac * width), '#');
  bar.resize(width, '.');
  const size_t fresh = done - skipped;
  const double left = fresh ? elapsed / fresh * (total - done) : 0.0;
  std::fprintf(stderr, "\r[%s] %zu/%zu runs  %s elapsed  ~%s left   ", bar.c_str(), done, total,
               fmt_seconds(elapsed).c_str(), fresh ? fmt_seconds(left).c_str() : "?");
  std::fflush(stderr);
}

// ------------------------------------------------------------------ summary.md
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> cols;  // per row
};

std::string summary_markdown(const bringup::StudySpec& spec, const std::vector<std::vector<std::string>>& rows,
                             const std::vector<std::string>& header, double wall) {
  auto col = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    return header.size();
  };
  const std::vector<std::string> metrics = {"sum_abs_x", "sum_abs_y", "sum_abs_phi", "rms_x", "rms_y", "rms_phi",
                                            "torque_rms_1", "torque_variation", "saturation_time"};
  std::string md = "# Study " + spec.name + "\n\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "%zu runs; %s; metrics over the window of the study file (%s).\n\n", rows.size(),
                ("study file `" + spec.file + "`").c_str(),
                spec.has_window ? (std::to_string(spec.from) + " s .. " + std::to_string(spec.to) + " s").c_str()
                                : "second half of each run");
  md += buf;
  std::snprintf(buf, sizeof buf, "Wall time of the runs summed over threads: %.2f s.\n\n", wall);
  md += buf;
  md += "Means over every other axis; `sum_abs` is the paper's Table 1 measure (sum of |q - q_d| over the window's samples).\n\n";
  auto mean_table = [&](const std::vector<size_t>& group_cols) {
    std::map<std::vector<std::string>, std::vector<std::vector<double>>> groups;
    std::vector<std::vector<std::string>> order;
    for (const auto& r : rows) {
      std::vector<std::string> key;
      for (size_t g : group_cols) key.push_back(r[g]);
      if (!groups.count(key)) order.push_back(key);
      std::vector<double> v;
      for (const auto& m : metrics) v.push_back(std::strtod(r[col(m)].c_str(), nullptr));
      groups[key].push_back(v);
    }
    std::string t = "|";
    for (size_t g : group_cols) t += " " + header[g] + " |";
    for (const auto& m : metrics) t += " " + m + " |";
    t += " runs |\n|";
    for (size_t i = 0; i < group_cols.size() + metrics.size() + 1; ++i) t += "---|";
    t += "\n";
    for (const auto& key : order) {
      const auto& g = groups[key];
      t += "|";
      for (const auto& k : key) t += " " + k + " |";
      for (size_t m = 0; m < metrics.size(); ++m) {
        double s = 0;
        for (const auto& v : g) s += v[m];
        std::snprintf(buf, sizeof buf, " %.4g |", s / g.size());
        t += buf;
      }
      t += " " + std::to_string(g.size()) + " |\n";
    }
    return t + "\n";
  };
  const size_t axes = spec.axes.size();
  for (size_t a = 0; a < axes; ++a) {
    md += "## By " + spec.axes[a].name + "\n\n" + mean_table({1 + a});
  }
  for (size_t a = 1; a < axes; ++a) {
    md += "## " + spec.axes[0].name + " x " + spec.axes[a].name + "\n\n" + mean_table({1, 1 + a});
  }
  return md;
}

int study(const std::vector<std::string>& argv) {
  Args args("study", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  std::string out = args.value("out");
  const std::string jobs_text = args.value("jobs");
  const bool no_plots = args.flag("no-plots"), quiet = args.flag("quiet"), fresh = args.flag("fresh");
  const auto pos = args.positionals();
  args.finish();
  if (pos.size() != 1) args.usage_error("expects exactly one study FILE");
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  if (!jobs_text.empty()) {
    char* end = nullptr;
    const long j = std::strtol(jobs_text.c_str(), &end, 10);
    if (*end || j < 1 || j > 1024) args.usage_error("--jobs must be an integer in [1, 1024]");
    jobs = static_cast<unsigned>(j);
  }
  const bringup::StudySpec spec = bringup::load_study(pos[0]);
  if (out.empty()) out = "out/study/" + spec.name;
  if (!mkdirs(out)) throw std::runtime_error(out + ": cannot create the output directory");
  const std::vector<bringup::StudyRun> runs = bringup::expand(spec);
  const std::string header = bringup::csv_header(spec);
  const std::string journal = out + "/journal.csv";
  if (fresh) std::remove(journal.c_str());
  std::map<std::string, std::string> done = read_journal(journal, header);
  const int fd = ::open(journal.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw std::runtime_error(journal + ": cannot open: " + std::strerror(errno));
  struct stat st{};
  ::fstat(fd, &st);
  if (st.st_size == 0) append_synced(fd, header);

  std::vector<const bringup::StudyRun*> todo;
  for (const auto& r : runs)
    if (!done.count(r.id)) todo.push_back(&r);
  const size_t skipped = runs.size() - todo.size();
  if (!quiet && skipped)
    std::fprintf(stderr, "resuming %s: %zu of %zu runs already in %s\n", spec.name.c_str(), skipped, runs.size(),
                 journal.c_str());

  g_stop = 0;
  struct sigaction sa{}, old_int{}, old_term{};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);

  std::atomic<size_t> next{0};
  std::atomic<size_t> finished{skipped};
  std::mutex mutex;
  std::string error;
  double wall_sum = 0.0;
  const auto start = std::chrono::steady_clock::now();
  auto last_draw = start - std::chrono::seconds(1);
  auto worker = [&] {
    for (;;) {
      if (g_stop) return;
      const size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      const bringup::StudyRun& run = *todo[i];
      std::string line;
      double wall = 0;
      try {
        const bringup::RunResult r = bringup::run_one(spec, run);
        line = bringup::csv_row(spec, run, r);
        wall = r.wall_time;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        if (error.empty()) error = run.id + ": " + e.what();
        g_stop = 1;
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      append_synced(fd, line);
      done[run.id] = line;
      wall_sum += wall;
      const size_t n = ++finished;
      const auto now = std::chrono::steady_clock::now();
      if (!quiet && (now - last_draw > std::chrono::milliseconds(100) || n == runs.size())) {
        last_draw = now;
        progress(n, runs.size(), skipped, std::chrono::duration<double>(now - start).count());
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < std::min<size_t>(jobs, std::max<size_t>(todo.size(), 1)); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  ::close(fd);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!quiet) std::fprintf(stderr, "\n");
  if (!error.empty()) {
    std::fprintf(stderr, "omni study: run %s\n", error.c_str());
    return kExitFailure;
  }
  if (done.size() < runs.size()) {
    std::fprintf(stderr, "omni study: interrupted after %zu of %zu runs; rerun the same command to resume (%s)\n",
                 done.size(), runs.size(), journal.c_str());
    return 130;
  }

  // study.csv: matrix order.
  const std::string csv = out + "/study.csv";
  {
    std::ofstream f(csv + ".tmp", std::ios::binary);
    f << header << "\n";
    for (const auto& r : runs) f << done[r.id] << "\n";
    f.close();
    if (!f || std::rename((csv + ".tmp").c_str(), csv.c_str()) != 0)
      throw std::runtime_error(csv + ": cannot write");
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : runs) rows.push_back(split_csv(done[r.id]));
  std::ofstream(out + "/summary.md") << summary_markdown(spec, rows, split_csv(header), wall_sum);
  if (!no_plots) {
    std::string axes;
    for (const auto& a : spec.axes) axes += (axes.empty() ? "" : ",") + a.name;
    const std::string cmd = "/usr/bin/python3 " + std::string(OMNI_SOURCE_DIR_FOR_TOOLS) + "/tools/study_plots.py '" +
                            csv + "' '" + out + "' --axes '" + axes + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "omni study: plotting failed (%s)\n", cmd.c_str());
  }
  if (!quiet)
    std::printf("study %s: %zu runs (%zu new) in %.2f s on %u threads; %s, %s/summary.md\n", spec.name.c_str(),
                runs.size(), runs.size() - skipped, elapsed, jobs, csv.c_str(), out.c_str());
  return kExitOk;
}

const Register reg("study", "run a matrix of scenarios in parallel (resumable) and summarise it", study);

}  // namespace
}  // namespace omni::cli
