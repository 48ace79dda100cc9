// Who sent a sample, for the input guard (input_guard.hpp), and the receiver's pace
// (step_input.hpp) from a component's parameters.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include <string>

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

// OMNI_COMMAND_TOKEN (omni launch hands it to every process of a launch) as the 16 bytes a
// sender token carries (core::Publisher::set_sender_token); all zero when it is not set.
inline core::Gid command_token_from_env() {
  core::Gid g{};
  const char* env = std::getenv("OMNI_COMMAND_TOKEN");
  if (env == nullptr || *env == '\0') return g;
  uint64_t h[2] = {1469598103934665603ULL, 0x9e3779b97f4a7c15ULL};
  for (const char* c = env; *c; ++c) {
    h[0] = (h[0] ^ static_cast<unsigned char>(*c)) * 1099511628211ULL;
    h[1] = (h[1] ^ static_cast<unsigned char>(*c)) * 0x100000001b3ULL + 0x7f4a7c15ULL;
  }
  for (size_t i = 0; i < 16; ++i) g[i] = static_cast<uint8_t>(h[i / 8] >> (8 * (i % 8)));
  if (g == core::Gid{}) g[0] = 1;
  return g;
}

// Who may command a robot (the plant's and the hardware bridge's wheel_command): with a
// commander token (a launch), only writers whose samples carry it; the others are dropped
// and counted as foreign_writer, named by GUID. Without one (a bare `omni container` or
// `omni run`), any writer the guard accepts. Either way every writer seen is listed, and
// more than one is a warning.
class CommandWriters {
 public:
  explicit CommandWriters(core::Gid token = command_token_from_env()) : token_(token) {}
  bool named() const { return token_ != core::Gid{}; }
  // False (counted in `guard` as foreign_writer, said once per writer on stderr) if the
  // sample is not the commander's.
  bool accept(const core::MessageInfo& info, InputGuard& guard, const std::string& who) {
    const bool known = std::find(seen_.begin(), seen_.end(), info.publisher_gid) != seen_.end();
    if (!known && seen_.size() < kMaxListed) seen_.push_back(info.publisher_gid);
    if (!named() || info.sender_token == token_) return true;
    guard.count_drop(InputGuard::kForeignWriter);
    const std::string gid = gid_string(info.publisher_gid);
    if (std::find(foreign_.begin(), foreign_.end(), gid) == foreign_.end() && foreign_.size() < kMaxListed) {
      foreign_.push_back(gid);
      std::fprintf(stderr, "%s: wheel_command from foreign writer %s (not the launch's commander): dropped\n",
                   who.c_str(), gid.c_str());
    }
    return false;
  }
  size_t writers_seen() const { return seen_.size(); }
  std::string seen_list() const { return join(seen_); }
  const std::vector<std::string>& foreign() const { return foreign_; }
  std::string foreign_list() const {
    std::string s;
    for (const auto& f : foreign_) s += (s.empty() ? "" : ", ") + f;
    return s;
  }

 private:
  static constexpr size_t kMaxListed = 16;
  static std::string join(const std::vector<core::Gid>& v) {
    std::string s;
    for (const auto& g : v) s += (s.empty() ? "" : ", ") + gid_string(g);
    return s;
  }
  core::Gid token_;
  std::vector<core::Gid> seen_;
  std::vector<std::string> foreign_;
};

}  // namespace omni::runtime
