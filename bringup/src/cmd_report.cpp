// omni report: Table 1 of the paper from two logs or recordings; with --out also the
// Fig. 5 panels (PNG, drawn by tools/omni_report_plots.py) and a Markdown summary.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/report.hpp"
#ifdef OMNI_WITH_RECORDINGS
#include "mcap_ros.hpp"
#endif

namespace omni::cli {
namespace {

// A log, or a recording ("x.mcap", "x.mcap:/ns", or a crashed recorder's "x.mcap.active")
// decoded into log rows.
std::vector<scenario::LogRow> load_rows(const std::string& spec) {
  size_t end = std::string::npos;
  for (const std::string suffix : {".mcap.active", ".mcap"}) {
    const auto pos = spec.rfind(suffix);
    if (pos != std::string::npos && (pos + suffix.size() == spec.size() || spec[pos + suffix.size()] == ':')) {
      end = pos + suffix.size();
      break;
    }
  }
  if (end == std::string::npos) return scenario::read_log(spec);
#ifdef OMNI_WITH_RECORDINGS
  const std::string path = spec.substr(0, end);
  const std::string ns = end < spec.size() ? spec.substr(end + 1) : "";
  const auto rec = bringup::mcap::read(path);
  if (!rec.complete)
    std::fprintf(stderr, "omni report: warning: %s: %s; using the messages it holds\n", path.c_str(),
                 rec.problem.c_str());
  return bringup::rows_from_recording(rec, path, ns);
#else
  throw std::runtime_error(spec + ": this omni was built without the middleware; recordings cannot be decoded");
#endif
}

void write_log(const std::string& path, const std::vector<scenario::LogRow>& rows) {
  scenario::LogWriter w(path);
  for (const auto& r : rows) w.add(r);
  w.commit();
}

// Runs the plot script; its own message explains a missing matplotlib.
void draw_figures(const std::string& dir, const std::string& conventional, const std::string& intelligent,
                  int figure) {
  const std::vector<std::string> cmd = {OMNI_PYTHON, OMNI_REPORT_PLOTS, "--conventional", conventional,
                                        "--intelligent", intelligent, "--out", dir, "--figure",
                                        std::to_string(figure)};
  if (::access(OMNI_PYTHON, X_OK) != 0)
    throw std::runtime_error(std::string("cannot run ") + OMNI_PYTHON +
                             " for the figures (needs python3-matplotlib; configure with -DOMNI_PYTHON=...)");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "omni report: cannot start %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(std::string("the figures were not drawn: ") + OMNI_REPORT_PLOTS + " failed" +
                             (WIFEXITED(status) && WEXITSTATUS(status) == 3 ? " (matplotlib missing)" : ""));
}

std::string markdown(const bringup::Comparison& c, int figure) {
  char buf[256];
  std::string s = "# Tracking report: conventional vs intelligent controller\n\n";
  s += "- conventional: `" + c.conventional_name + "` (" + std::to_string(c.conventional.samples) +
       " samples in the window)\n";
  s += "- intelligent: `" + c.intelligent_name + "` (" + std::to_string(c.intelligent.samples) +
       " samples in the window)\n\n";
  std::snprintf(buf, sizeof buf, "## Table 1: sum of |q - q_d| over the samples with %g <= t <= %g s\n\n", c.from,
                c.to);
  s += buf;
  s += "| | Conventional | Intelligent | Reduction (%) |\n|---|---:|---:|---:|\n";
  const char* names[] = {"x", "y", "phi"};
  for (int i = 0; i < 3; ++i) {
    std::snprintf(buf, sizeof buf, "| E_%s | %.2f | %.2f | %.2f |\n", names[i], c.conventional.sum_abs[i],
                  c.intelligent.sum_abs[i],
                  bringup::reduction_percent(c.conventional.sum_abs[i], c.intelligent.sum_abs[i], true));
    s += buf;
  }
  s += "\nThe reduction is computed the paper's way, from the sums rounded to two decimals.\n"
       "All metrics (`omni report`):\n\n```\n" +
       bringup::format_table(c) + "```\n\n";
  const std::string f = "fig" + std::to_string(figure);
  s += "## Figures: the panels of the paper's Fig. " + std::to_string(figure) +
       (figure == 7 ? " (the robot experiment)" : " (the numerical study)") + "\n\n";
  s += "![(a) trajectory](" + f + "a_trajectory.png)\n\n";
  s += "![(b) tracking error](" + f + "b_tracking_error.png)\n\n";
  s += "![(c) control signals](" + f + "c_control.png)\n\n";
  s += "![(d) uncertainty estimates](" + f + "d_d_hat.png)\n\n";
  s += "All four: [" + f + ".png](" + f + ".png)\n";
  return s;
}

// --fleet: per robot metrics and the fleet's summary.
int fleet_report(const std::vector<std::string>& logs, double from, double to, bool json) {
  std::vector<bringup::LogMetrics> m;
  for (const auto& l : logs) {
    m.push_back(bringup::compute_metrics(load_rows(l), from, to));
    if (m.back().samples == 0)
      throw std::runtime_error("no samples of " + l + " lie in the window " + std::to_string(from) + " <= t <= " +
                               std::to_string(to));
  }
  std::array<double, 3> total{}, worst_sum{};
  std::array<size_t, 3> worst{};
  for (size_t r = 0; r < m.size(); ++r)
    for (int i = 0; i < 3; ++i) {
      total[i] += m[r].sum_abs[i];
      if (m[r].sum_abs[i] > worst_sum[i]) worst_sum[i] = m[r].sum_abs[i], worst[i] = r;
    }
  const double n = static_cast<double>(m.size());
  char buf[512];
  std::string out;
  if (json) {
    out = "{\"from\": " + std::to_string(from) + ", \"to\": " + std::to_string(to) + ", \"robots\": [";
    for (size_t r = 0; r < m.size(); ++r) {
      std::snprintf(buf, sizeof buf,
                    "%s{\"log\": \"%s\", \"samples\": %d, \"sum_abs\": [%.17g, %.17g, %.17g], \"rms\": [%.17g, %.17g, "
                    "%.17g], \"max_abs\": [%.17g, %.17g, %.17g]}",
                    r ? ", " : "", logs[r].c_str(), m[r].samples, m[r].sum_abs[0], m[r].sum_abs[1], m[r].sum_abs[2],
                    m[r].rms[0], m[r].rms[1], m[r].rms[2], m[r].max_abs[0], m[r].max_abs[1], m[r].max_abs[2]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "], \"total_sum_abs\": [%.17g, %.17g, %.17g], \"mean_sum_abs\": [%.17g, %.17g, %.17g], "
                  "\"worst\": [%zu, %zu, %zu]}\n",
                  total[0], total[1], total[2], total[0] / n, total[1] / n, total[2] / n, worst[0], worst[1], worst[2]);
    out += buf;
  } else {
    std::snprintf(buf, sizeof buf, "Fleet report: %zu robots, sum of |q - q_d| over %g <= t <= %g s\n\n", m.size(),
                  from, to);
    out += buf;
    std::snprintf(buf, sizeof buf, "%-4s %-34s %8s %10s %10s %10s %10s %10s %10s\n", "#", "log", "samples", "E_x", "E_y",
                  "E_phi", "RMS x", "RMS y", "RMS phi");
    out += buf;
    for (size_t r = 0; r < m.size(); ++r) {
      std::string name = logs[r];
      if (name.size() > 34) name = "..." + name.substr(name.size() - 31);
      std::snprintf(buf, sizeof buf, "%-4zu %-34s %8d %10.2f %10.2f %10.2f %10.6f %10.6f %10.6f\n", r, name.c_str(),
                    m[r].samples, m[r].sum_abs[0], m[r].sum_abs[1], m[r].sum_abs[2], m[r].rms[0], m[r].rms[1],
                    m[r].rms[2]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, "\n%-48s %10.2f %10.2f %10.2f\n%-48s %10.2f %10.2f %10.2f\n%-48s %10zu %10zu %10zu\n",
                  "fleet total", total[0], total[1], total[2], "fleet mean per robot", total[0] / n, total[1] / n,
                  total[2] / n, "worst robot (#)", worst[0], worst[1], worst[2]);
    out += buf;
  }
  std::fputs(out.c_str(), stdout);
  return kExitOk;
}

struct ReportArgs {
  std::vector<std::string> logs;
  double from = 30.0, to = 60.0;
  int figure = 5;
  bool json = false, fleet = false;
  std::string out;
};

int report(const Options& o, const ReportArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<ReportArgs>();
  o.description(
      "Prints Table 1 of the paper: per coordinate the sum of |q - q_d| over the logged samples with "
      "FROM <= t <= TO, the reduction in percent (from the sums rounded to two decimals, as the paper computes "
      "it; the unrounded figures too), RMS and maximum error, and the control effort.");
  o.positionals("LOG", a->logs, "CONVENTIONAL INTELLIGENT: 34-column logs or recordings (FILE.mcap[:/NAMESPACE])");
  o.option("--from", a->from, "S", "start of the window, s (default 30)");
  o.option("--to", a->to, "S", "end of the window, s (default 60)");
  o.flag("--json", a->json, "print one JSON object instead of the tables");
  o.option("--out", a->out, "DIR",
           "also write the figures (Fig. 5, or Fig. 7 for the authors' robot logs), the two logs and report.md "
           "(created when missing)");
  o.option("--figure", a->figure, "5|7",
           "with --out: draw the paper's Fig. 5 (numerical study, default) or Fig. 7 (the robot experiment)");
  o.flag("--fleet", a->fleet, "LOG... are the robots of a fleet: a row per robot, the total, mean and worst");
  o.footer("The figures need /usr/bin/python3 with matplotlib (tools/omni_report_plots.py).");
  return [o, a] { return report(o, *a); };
}

int report(const Options& o, const ReportArgs& a) {
  if (!(a.to > a.from)) o.fail("--to must be greater than --from");
  if (a.figure != 5 && a.figure != 7) o.fail("--figure must be 5 or 7, got " + std::to_string(a.figure));
  if (a.fleet) {
    if (!a.out.empty()) o.fail("--out is not available with --fleet");
    return fleet_report(a.logs, a.from, a.to, a.json);
  }
  bringup::Comparison c;
  c.from = a.from;
  c.to = a.to;
  const bool json = a.json;
  const std::string& out_dir = a.out;
  const auto& logs = a.logs;
  if (logs.size() != 2) o.fail("expected two logs: CONVENTIONAL_LOG INTELLIGENT_LOG");
  make_directory(o, "--out", out_dir);
  c.conventional_name = logs[0];
  c.intelligent_name = logs[1];
  const auto conventional_rows = load_rows(logs[0]);
  const auto intelligent_rows = load_rows(logs[1]);
  c.conventional = bringup::compute_metrics(conventional_rows, c.from, c.to);
  c.intelligent = bringup::compute_metrics(intelligent_rows, c.from, c.to);
  for (const auto* m : {&c.conventional, &c.intelligent}) {
    if (m->samples == 0)
      throw std::runtime_error("no samples of " + std::string(m == &c.conventional ? logs[0] : logs[1]) +
                               " lie in the window " + std::to_string(c.from) + " <= t <= " + std::to_string(c.to));
  }
  std::fputs((json ? bringup::format_json(c) : bringup::format_table(c)).c_str(), stdout);
  if (!out_dir.empty()) {
    const std::string conv = out_dir + "/conventional.log", intel = out_dir + "/intelligent.log";
    write_log(conv, conventional_rows);
    write_log(intel, intelligent_rows);
    draw_figures(out_dir, conv, intel, a.figure);
    const std::string md_path = out_dir + "/report.md";
    std::ofstream md(md_path, std::ios::binary);
    md << markdown(c, a.figure);
    if (!md.flush()) throw std::runtime_error(md_path + ": cannot write the report");
    std::fprintf(stderr, "omni report: wrote %s and the figures\n", md_path.c_str());
  }
  return kExitOk;
}

const Register reg("report", "Table 1 (sum, RMS, max error, control effort) from two logs", define);

}  // namespace
}  // namespace omni::cli
