// omni study FILE: every combination of a study's axes, in parallel, resumable.
//
// Output directory (--out, default out/study/<name>):
//   journal.csv   one line per finished run, appended and fsynced as each run ends, with what
//                 the run was computed from (params_hash, study_hash, omni_version). On a
//                 restart a journaled run is reused only when all three equal the current run's
//                 (an interrupted study resumes; a changed study recomputes what changed)
//   study.csv     the current run of every id, in matrix order, written when every run is done
//   summary.md    tables: every axis value's mean metrics, and the first axis against each other axis
//   *.png         heatmaps and box plots (tools/study_plots.py, run with /usr/bin/python3)
// SIGINT (Ctrl-C) stops cleanly: runs in flight finish and are journaled, exit code 130.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <chrono>
#include <csignal>
#include <exception>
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
#include "omni/scenario/params.hpp"

#ifndef OMNI_SOURCE_DIR_FOR_TOOLS
#define OMNI_SOURCE_DIR_FOR_TOOLS "."
#endif

namespace omni::cli {
namespace {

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

// One journaled run: its line and what it was computed from.
struct JournalRow {
  std::string line;
  bringup::RunProvenance provenance;
};

// Reads the journal: run id -> its rows in file order (a run whose inputs changed has one row
// per version; the one that matches is reused). A torn last line (power cut mid-write) is
// dropped and the file truncated to its last complete line; a journal of another study, or of
// an omni that did not record provenance, is an error (nothing is reused or changed then).
std::map<std::string, std::vector<JournalRow>> read_journal(const std::string& path, const std::string& header) {
  std::map<std::string, std::vector<JournalRow>> rows;
  std::ifstream in(path, std::ios::binary);
  if (!in) return rows;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  // Checked before the torn-line repair, so that a foreign file is left exactly as it is. A
  // header cut short (killed while writing it) is torn like any last line.
  const size_t eol = text.find('\n');
  const std::string first_line = text.substr(0, eol);
  const bool torn_header = eol == std::string::npos && header.compare(0, text.size(), text) == 0;
  if (!text.empty() && first_line != header && !torn_header) {
    const auto old = split_csv(first_line);
    if (std::find(old.begin(), old.end(), "params_hash") == old.end() && !old.empty() && old[0] == "run_id")
      throw params::ConfigError(path + ":1", "params_hash",
                                "this journal was written by an omni that did not record what each run was "
                                "computed from, so none of its runs can be checked against this study "
                                "(use --fresh or another --out)");
    throw params::ConfigError(path + ":1", "", "this journal belongs to a study with other axes or columns "
                                               "(use --fresh or another --out)");
  }
  size_t complete = text.rfind('\n');
  complete = complete == std::string::npos ? 0 : complete + 1;
  if (complete != text.size()) {
    if (::truncate(path.c_str(), static_cast<off_t>(complete)) != 0)
      throw std::runtime_error(path + ": cannot drop the torn last line: " + std::strerror(errno));
    text.resize(complete);
  }
  const auto columns = split_csv(header);
  auto column = [&](const char* name) {
    return static_cast<size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  const size_t params_col = column("params_hash"), study_col = column("study_hash"), version_col = column("omni_version");
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);  // the header
  while (std::getline(ss, line)) {
    const auto f = split_csv(line);
    if (f.size() != columns.size()) continue;  // not a complete row: run it again
    rows[f[0]].push_back({line, {f[params_col], f[study_col], f[version_col]}});
  }
  return rows;
}

void write_all(int fd, const std::string& data, const std::string& what) {
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::write(fd, data.data() + off, data.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(what + ": write failed: " + std::strerror(errno));
    }
    off += static_cast<size_t>(n);
  }
}

void append_synced(int fd, const std::string& line) {
  write_all(fd, line + "\n", "journal");
  ::fsync(fd);
}

// Replaces `path` with `text` as a whole: written to path.tmp, fsynced, renamed over it, so a
// crash leaves the old file or the new one, never half of one.
void replace_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot open: " + std::strerror(errno));
  try {
    write_all(fd, text, tmp);
  } catch (...) {
    ::close(fd);
    throw;
  }
  const bool synced = ::fsync(fd) == 0;
  if (::close(fd) != 0 || !synced || std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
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

// What the rerun does with each run of the study: how many journaled runs it reuses, and why
// the others are computed again.
struct Plan {
  std::vector<const bringup::StudyRun*> todo;
  std::map<std::string, std::string> done;  // run id -> reused journal line
  size_t reused = 0, recomputed = 0, never_run = 0;
  size_t changed_params = 0, changed_study = 0, changed_version = 0;  // of the recomputed
};

Plan plan(const std::vector<bringup::StudyRun>& runs, const std::vector<bringup::RunProvenance>& provenance,
          const std::map<std::string, std::vector<JournalRow>>& journal) {
  Plan p;
  for (size_t i = 0; i < runs.size(); ++i) {
    const auto it = journal.find(runs[i].id);
    if (it == journal.end()) {
      ++p.never_run;
      p.todo.push_back(&runs[i]);
      continue;
    }
    const JournalRow* match = nullptr;
    for (const auto& row : it->second)
      if (row.provenance == provenance[i]) match = &row;  // the last one that matches
    if (match) {
      ++p.reused;
      p.done[runs[i].id] = match->line;
      continue;
    }
    const bringup::RunProvenance& last = it->second.back().provenance;
    ++p.recomputed;
    p.changed_params += last.params_hash != provenance[i].params_hash;
    p.changed_study += last.study_hash != provenance[i].study_hash;
    p.changed_version += last.version != provenance[i].version;
    p.todo.push_back(&runs[i]);
  }
  return p;
}

// The provenance of every run, on `jobs` threads (a scenario loads in about 0.1 ms). Every
// combination is loaded here, before anything is run or written: one that does not load
// (a conflict between two axes' overrides) is a configuration error naming the run.
std::vector<bringup::RunProvenance> provenance_of(const bringup::StudySpec& spec,
                                                  const std::vector<bringup::StudyRun>& runs, unsigned jobs) {
  std::vector<bringup::RunProvenance> out(runs.size());
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      try {
        out[i] = bringup::provenance(spec, runs[i], bringup::load_run_scenario(spec, runs[i]));
      } catch (const params::ConfigError& e) {
        std::string lines;
        for (int l : runs[i].lines)
          if (l > 0) lines += (lines.empty() ? " (lines " : ", ") + std::to_string(l);
        if (!lines.empty()) lines += ")";
        std::lock_guard<std::mutex> lock(mutex);
        if (!error)
          error = std::make_exception_ptr(params::ConfigError(spec.file, "run " + runs[i].id,
                                                              "does not load" + lines + ": " + e.what()));
        next = runs.size();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = runs.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned j = 0; j < std::min<size_t>(jobs, std::max<size_t>(runs.size(), 1)); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

struct StudyArgs {
  std::string file, out;
  int jobs = 0;
  bool no_plots = false, quiet = false, fresh = false;
  std::vector<std::string> sets;
};

int study(const Options& o, StudyArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<StudyArgs>();
  o.description(
      "Runs every combination of the study's axes (each a named list of override sets node.key=value over the "
      "base scenario) in the direct runner, on all cores, and writes DIR/study.csv (one row per run), "
      "DIR/summary.md and plots. An interrupted study resumes; an edited one recomputes only the runs the edit "
      "changed.");
  o.positional("FILE", a->file, "the study file (config/studies/*.yaml)");
  o.option("--out", a->out, "DIR", "where the results go (default out/study/<name>; created when missing)");
  o.option("--jobs", a->jobs, "N", "parallel runs, 1-1024 (default: one per core)");
  o.list("--set", a->sets, "NODE.KEY=VALUE", "an override for every run, after the study's set: and before its axes");
  o.flag("--no-plots", a->no_plots, "write no plots");
  o.flag("-q,--quiet", a->quiet, "no progress bar");
  o.flag("--fresh", a->fresh, "discard an existing journal and compute every run");
  o.footer(
      "Each finished run is appended to DIR/journal.csv with the hash of its resolved parameters, the hash of "
      "its part of the study file and omni's version; a rerun reuses a journaled run only when all three are "
      "unchanged.");
  return [o, a] { return study(o, *a); };
}

int study(const Options& o, StudyArgs& a) {
  std::string out = a.out;
  const bool no_plots = a.no_plots, quiet = a.quiet, fresh = a.fresh;
  const std::vector<std::string>& sets = a.sets;
  const std::vector<std::string> pos{a.file};
  for (const auto& s : sets)
    if (s.find('=') == std::string::npos || s.find('.') > s.find('='))
      o.fail("--set '" + s + "' is not NODE.KEY=VALUE");
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  if (o.given("--jobs")) {
    if (a.jobs < 1 || a.jobs > 1024) o.fail("--jobs must be an integer in [1, 1024]");
    jobs = static_cast<unsigned>(a.jobs);
  }
  bringup::StudySpec spec = bringup::load_study(pos[0]);
  // --set: after the study's own `set:`, before the axes' values (bringup/study.hpp).
  spec.common.insert(spec.common.end(), sets.begin(), sets.end());
  if (out.empty()) out = "out/study/" + spec.name;
  const std::vector<bringup::StudyRun> runs = bringup::expand(spec);
  const std::vector<bringup::RunProvenance> provenance = provenance_of(spec, runs, jobs);
  if (!mkdirs(out)) throw std::runtime_error(out + ": cannot create the output directory");
  const std::string header = bringup::csv_header(spec);
  const std::string journal = out + "/journal.csv";
  if (fresh) std::remove(journal.c_str());
  Plan p = plan(runs, provenance, read_journal(journal, header));
  const int fd = ::open(journal.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw std::runtime_error(journal + ": cannot open: " + std::strerror(errno));
  struct stat st{};
  ::fstat(fd, &st);
  if (st.st_size == 0) append_synced(fd, header);

  const std::vector<const bringup::StudyRun*>& todo = p.todo;
  std::map<std::string, std::string>& done = p.done;
  const size_t skipped = p.reused;
  if (!quiet && (p.reused || p.recomputed)) {
    std::string why;
    if (p.recomputed) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "; %zu recomputed: what they are computed from changed (parameters: %zu, "
                    "study file: %zu, omni version: %zu)", p.recomputed, p.changed_params, p.changed_study,
                    p.changed_version);
      why = buf;
    }
    if (p.never_run) why += "; " + std::to_string(p.never_run) + " not run before";
    std::fprintf(stderr, "resuming %s: %zu of %zu runs reused from %s%s\n", spec.name.c_str(), p.reused,
                 runs.size(), journal.c_str(), why.c_str());
  }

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
        // The row records the provenance of the very scenario that ran.
        const sim::Scenario scenario = bringup::load_run_scenario(spec, run);
        const bringup::RunResult r = bringup::run_one(spec, scenario);
        line = bringup::csv_row(spec, run, r, bringup::provenance(spec, run, scenario));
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
  std::string text = header + "\n";
  for (const auto& r : runs) text += done[r.id] + "\n";
  replace_file(csv, text);
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : runs) rows.push_back(split_csv(done[r.id]));
  replace_file(out + "/summary.md", summary_markdown(spec, rows, split_csv(header), wall_sum));
  if (!no_plots) {
    std::string axes;
    for (const auto& a : spec.axes) axes += (axes.empty() ? "" : ",") + a.name;
    const std::string cmd = "/usr/bin/python3 " + std::string(OMNI_SOURCE_DIR_FOR_TOOLS) + "/tools/study_plots.py '" +
                            csv + "' '" + out + "' --axes '" + axes + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "omni study: plotting failed (%s)\n", cmd.c_str());
  }
  if (!quiet)
    std::printf("study %s: %zu runs (%zu reused, %zu recomputed, %zu new) in %.2f s on %u threads; %s, %s/summary.md\n",
                spec.name.c_str(), runs.size(), p.reused, p.recomputed, p.never_run, elapsed, jobs, csv.c_str(),
                out.c_str());
  return kExitOk;
}

const Register reg("study", "run a matrix of scenarios in parallel (resumable) and summarise it", define);

}  // namespace
}  // namespace omni::cli
