// omni report: Table 1 of the paper from two logs.
#include <cstdio>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/report.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni report CONVENTIONAL_LOG INTELLIGENT_LOG [--from 30] [--to 60] [--json]\n\n"
    "Prints Table 1 of the paper: per coordinate the sum of |q - q_d| over the logged samples\n"
    "with FROM <= t <= TO, the reduction in percent (from the sums rounded to two decimals,\n"
    "as the paper computes it; the unrounded figures are printed too), RMS and maximum\n"
    "error, and the control effort (RMS and peak wheel torque). --json prints one JSON object.\n";

double number(Args& args, const std::string& name, double fallback) {
  const std::string v = args.value(name);
  if (v.empty()) return fallback;
  try {
    size_t used = 0;
    const double d = std::stod(v, &used);
    if (used != v.size()) throw std::invalid_argument(v);
    return d;
  } catch (...) {
    args.usage_error("--" + name + " must be a number, got '" + v + "'");
  }
}

int report(const std::vector<std::string>& argv) {
  Args args("report", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  bringup::Comparison c;
  c.from = number(args, "from", 30.0);
  c.to = number(args, "to", 60.0);
  const bool json = args.flag("json");
  const auto logs = args.positionals();
  args.finish();
  if (logs.size() != 2) args.usage_error("expected two logs: CONVENTIONAL_LOG INTELLIGENT_LOG");
  if (!(c.to > c.from)) args.usage_error("--to must be greater than --from");
  c.conventional_name = logs[0];
  c.intelligent_name = logs[1];
  c.conventional = bringup::compute_metrics(bringup::read_log(logs[0]), c.from, c.to);
  c.intelligent = bringup::compute_metrics(bringup::read_log(logs[1]), c.from, c.to);
  for (const auto* m : {&c.conventional, &c.intelligent}) {
    if (m->samples == 0)
      throw std::runtime_error("no samples of " + std::string(m == &c.conventional ? logs[0] : logs[1]) +
                               " lie in the window " + std::to_string(c.from) + " <= t <= " + std::to_string(c.to));
  }
  std::fputs((json ? bringup::format_json(c) : bringup::format_table(c)).c_str(), stdout);
  return kExitOk;
}

const Register reg("report", "Table 1 (sum, RMS, max error, control effort) from two logs", report);

}  // namespace
}  // namespace omni::cli
