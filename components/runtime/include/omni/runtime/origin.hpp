// Who sent a sample, for the input guard (input_guard.hpp), and the receiver's pace
// (step_input.hpp) from a component's parameters.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "omni/core/transport.hpp"
#include "omni/runtime/step_input.hpp"
#include "omni/scenario/limits.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/scenario/timing.hpp"

namespace omni::runtime {

inline SampleOrigin origin_of(const core::MessageInfo& m) { return SampleOrigin{m.publisher_id, m.end_of_run}; }

// "01.0f.1a.2b.3c.4d.5e.6f.70.81.92.a3|0.0.1.3": a GUID as Fast DDS prints it (prefix|entity).
inline std::string gid_string(const core::Gid& g) {
  std::string s;
  char b[4];
  for (size_t i = 0; i < 16; ++i) {
    std::snprintf(b, sizeof b, i < 12 ? "%02x" : "%x", g[i]);
    s += b;
    if (i < 11) s += '.';
    else if (i == 11) s += '|';
    else if (i < 15) s += '.';
  }
  return s;
}

// The pace of a component's inputs: lockstep, or realtime on the graph's time scale, with
// the clock lost after watchdog_periods (at least 2) without a step.
inline Pace pace_of(const sim::RunParams& run, const scenario::TimingParams& timing, const scenario::InputLimits& l) {
  Pace p;
  p.period = run.period();
  p.max_future = l.max_future;
  p.realtime = timing.mode == scenario::TimeMode::Realtime;
  p.time_scale = timing.time_scale;
  p.reanchor_after = timing.wall(std::max(2.0, timing.watchdog_periods) * run.period());
  return p;
}

// A commander token's text (OMNI_COMMAND_TOKEN, OMNI_COMMANDERS) as the 16 bytes a sender
// token carries (core::Publisher::set_sender_token); all zero for an empty text.
inline core::Gid command_token_of(const std::string& text) {
  core::Gid g{};
  if (text.empty()) return g;
  uint64_t h[2] = {1469598103934665603ULL, 0x9e3779b97f4a7c15ULL};
  for (const char c : text) {
    h[0] = (h[0] ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    h[1] = (h[1] ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL + 0x7f4a7c15ULL;
  }
  for (size_t i = 0; i < 16; ++i) g[i] = static_cast<uint8_t>(h[i / 8] >> (8 * (i % 8)));
  if (g == core::Gid{}) g[0] = 1;
  return g;
}

// OMNI_COMMAND_TOKEN: omni launch hands each process of a launch its commander token.
inline core::Gid command_token_from_env() {
  const char* env = std::getenv("OMNI_COMMAND_TOKEN");
  return command_token_of(env == nullptr ? "" : env);
}

// One process that may command the robot (a launch file's `commanders:` entry).
struct Commander {
  std::string name;       // the launch file's process
  core::Gid token{};      // the token its commands carry
  int priority = 0;       // the higher commands over the lower
  long hold_periods = 0;  // control periods it keeps the robot after its newest command
};

// OMNI_COMMANDERS, as omni launch writes it for a launch file with `commanders:`:
// "NAME=PRIORITY,HOLD_SECONDS,TOKEN;..." (HOLD in graph seconds, turned into periods at
// `control_rate`). Throws std::invalid_argument naming what is wrong.
inline std::vector<Commander> parse_commanders(const std::string& text, double control_rate) {
  std::vector<Commander> out;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find(';', at);
    if (end == std::string::npos) end = text.size();
    const std::string entry = text.substr(at, end - at);
    at = end + 1;
    if (entry.empty()) continue;
    const size_t eq = entry.find('='), c1 = entry.find(',', eq), c2 = entry.find(',', c1 == std::string::npos ? c1 : c1 + 1);
    if (eq == std::string::npos || eq == 0 || c1 == std::string::npos || c2 == std::string::npos || c2 + 1 >= entry.size())
      throw std::invalid_argument("OMNI_COMMANDERS: '" + entry + "' is not NAME=PRIORITY,HOLD,TOKEN");
    Commander c;
    c.name = entry.substr(0, eq);
    try {
      size_t used = 0;
      const std::string pr = entry.substr(eq + 1, c1 - eq - 1), hold = entry.substr(c1 + 1, c2 - c1 - 1);
      c.priority = std::stoi(pr, &used);
      if (used != pr.size()) throw std::invalid_argument(pr);
      const double h = std::stod(hold, &used);
      if (used != hold.size() || !(h >= 0.0 && h <= 60.0)) throw std::invalid_argument(hold);
      c.hold_periods = static_cast<long>(std::ceil(h * control_rate - 1e-9));
    } catch (const std::exception&) {
      throw std::invalid_argument("OMNI_COMMANDERS: '" + entry + "': priority or hold is not a number (hold: 0-60 s)");
    }
    c.token = command_token_of(entry.substr(c2 + 1));
    // Equal priorities are allowed: commanders of different robots (a fleet) never meet at
    // one receiver; of one robot, omni launch refuses them, and neither preempts the other.
    for (const auto& o : out)
      if (o.name == c.name || o.token == c.token)
        throw std::invalid_argument("OMNI_COMMANDERS: '" + c.name + "' repeats the name or token of '" + o.name + "'");
    out.push_back(c);
  }
  return out;
}

// Who may command a robot (the plant's and the hardware bridge's wheel_command).
//   - With the commanders of a launch file (OMNI_COMMANDERS): each named process's token
//     and priority. A command of step k from a commander is preempted (dropped, counted) while
//     a higher-priority one holds the robot: its newest accepted command is of step k - hold
//     or later. A higher commander's command of step k also overrides a lower one already
//     taken for that step (the receiver latches the newest until the period ends).
//   - Else with a launch's one commander token (OMNI_COMMAND_TOKEN): only writers whose
//     samples carry it.
//   - Without either (a bare `omni container` or `omni run`): any writer the guard accepts.
// Writers with no commander's token are dropped and counted as foreign_writer, named by
// GUID. Every writer seen is listed, and more than one is a warning.
class CommandWriters {
 public:
  static constexpr int kForeign = -1;
  static constexpr int kPreempted = -2;

  // `control_rate`: the receiver's (hold seconds -> periods). OMNI_COMMANDERS wins over
  // OMNI_COMMAND_TOKEN.
  explicit CommandWriters(double control_rate) {
    const char* table = std::getenv("OMNI_COMMANDERS");
    if (table != nullptr && *table != '\0') {
      commanders_ = parse_commanders(table, control_rate);
    } else if (const core::Gid token = command_token_from_env(); token != core::Gid{}) {
      commanders_.push_back(Commander{"commander", token, 0, 0});
    }
    newest_.assign(commanders_.size(), -1);
  }
  explicit CommandWriters(std::vector<Commander> commanders) : commanders_(std::move(commanders)) {
    newest_.assign(commanders_.size(), -1);
  }
  bool named() const { return !commanders_.empty(); }
  size_t commanders() const { return commanders_.size(); }

  // Before the guard: the commander (index) of a command of step `seq`, kForeign (counted in
  // `guard` as foreign_writer, said once per writer on stderr) or kPreempted (counted in
  // preempted()). Without named commanders, 0.
  int admit(const core::MessageInfo& info, uint64_t seq, InputGuard& guard, const std::string& who) {
    const bool known = std::find(seen_.begin(), seen_.end(), info.publisher_gid) != seen_.end();
    if (!known && seen_.size() < kMaxListed) seen_.push_back(info.publisher_gid);
    if (!named()) return 0;
    int c = kForeign;
    for (size_t i = 0; i < commanders_.size(); ++i)
      if (info.sender_token == commanders_[i].token) c = static_cast<int>(i);
    if (c == kForeign) {
      guard.count_drop(InputGuard::kForeignWriter);
      const std::string gid = gid_string(info.publisher_gid);
      if (std::find(foreign_.begin(), foreign_.end(), gid) == foreign_.end() && foreign_.size() < kMaxListed) {
        foreign_.push_back(gid);
        std::fprintf(stderr, "%s: wheel_command from foreign writer %s (not a commander of the launch): dropped\n",
                     who.c_str(), gid.c_str());
      }
      return kForeign;
    }
    for (size_t h = 0; h < commanders_.size(); ++h) {
      const Commander& high = commanders_[h];
      if (high.priority <= commanders_[c].priority || newest_[h] < 0) continue;
      if (static_cast<long long>(seq) <= newest_[h] + high.hold_periods) {
        ++preempted_;
        return kPreempted;
      }
    }
    return c;
  }
  // After the guard accepted commander c's command of step `seq`: it drives the robot; a
  // change of commander is said on stderr.
  void drove(int c, uint64_t seq, const std::string& who) {
    if (c < 0 || static_cast<size_t>(c) >= commanders_.size()) return;
    newest_[c] = std::max<long long>(newest_[c], static_cast<long long>(seq));
    if (c == active_) return;
    if (commanders_.size() > 1) {
      std::fprintf(stderr, "%s: step %llu: commander '%s' (priority %d) drives the robot%s%s\n", who.c_str(),
                   static_cast<unsigned long long>(seq), commanders_[c].name.c_str(), commanders_[c].priority,
                   active_ >= 0 ? ", after " : "", active_ >= 0 ? commanders_[active_].name.c_str() : "");
      if (active_ >= 0) ++takeovers_;
    }
    active_ = c;
  }

  size_t writers_seen() const { return seen_.size(); }
  std::string seen_list() const { return join(seen_); }
  const std::vector<std::string>& foreign() const { return foreign_; }
  std::string foreign_list() const {
    std::string s;
    for (const auto& f : foreign_) s += (s.empty() ? "" : ", ") + f;
    return s;
  }
  uint64_t preempted() const { return preempted_; }
  uint64_t takeovers() const { return takeovers_; }
  // The commander that drove last ("" before any, or without named commanders).
  std::string active() const { return active_ >= 0 && commanders_.size() > 1 ? commanders_[active_].name : ""; }
  // "commanders controller (0), safety (10): preempted 12, takeovers 2, driving: controller"
  std::string summary() const {
    return "commanders " + table() + ": preempted " + std::to_string(preempted_) + ", takeovers " +
           std::to_string(takeovers_) + ", driving: " + (active().empty() ? std::string("none") : active());
  }
  // "controller (0), safety (10)"
  std::string table() const {
    std::string s;
    for (const auto& c : commanders_) s += (s.empty() ? "" : ", ") + c.name + " (" + std::to_string(c.priority) + ")";
    return s;
  }

 private:
  static constexpr size_t kMaxListed = 16;
  static std::string join(const std::vector<core::Gid>& v) {
    std::string s;
    for (const auto& g : v) s += (s.empty() ? "" : ", ") + gid_string(g);
    return s;
  }
  std::vector<Commander> commanders_;
  std::vector<long long> newest_;  // per commander: its newest accepted step (-1: none)
  int active_ = -1;
  uint64_t preempted_ = 0, takeovers_ = 0;
  std::vector<core::Gid> seen_;
  std::vector<std::string> foreign_;
};

// A receiver's commanders (its on_configure). Several, with their priorities, arbitrate a
// realtime robot; a lockstep plant advances on the one command of each step, so it refuses
// them, naming the time mode it was given.
inline CommandWriters load_commanders(const params::ParameterSet& p, const sim::RunParams& run,
                                        const scenario::TimingParams& timing) {
  CommandWriters w{std::vector<Commander>{}};
  try {
    w = CommandWriters(run.control_rate);
  } catch (const std::invalid_argument& e) {
    throw params::ConfigError("environment", "OMNI_COMMANDERS", e.what());
  }
  if (w.commanders() > 1 && timing.mode != scenario::TimeMode::Realtime)
    throw params::ConfigError(p.origin("time_mode"), p.node_name() + ".time_mode",
                              "the launch names " + std::to_string(w.commanders()) + " commanders (" + w.table() +
                                  "): arbitrating them needs time_mode: realtime (a lockstep plant advances on the "
                                  "one command of each step)");
  return w;
}

}  // namespace omni::runtime
