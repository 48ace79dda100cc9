#include "omni/runtime/input_guard.hpp"

#include <algorithm>
#include <cmath>

namespace omni::runtime {

const char* InputGuard::reason_name(int r) {
  switch (r) {
    case kNonFinite: return "non_finite";
    case kOutOfBounds: return "out_of_bounds";
    case kStale: return "stale";
    case kRepeated: return "repeated_seq";
    case kBackwards: return "backward_seq";
    case kFutureStamp: return "future_stamp";
    case kSeqWindow: return "seq_window";
    case kUnmarkedEnd: return "unmarked_end";
    case kMalformed: return "malformed";
    case kForeignWriter: return "foreign_writer";
  }
  return "?";
}

long seq_window(double max_future, double control_rate) {
  return std::max(1L, static_cast<long>(std::ceil(max_future * control_rate - 1e-9)));
}

InputGuard::Track* InputGuard::find(uint64_t writer) {
  for (Track& t : tracks_)
    if (t.writer == writer) return &t;
  return nullptr;
}

Verdict InputGuard::check(const SampleOrigin& from, uint64_t seq, double stamp, std::initializer_list<Group> groups,
                          double max_age, const Expectation* e) {
  bool finite = std::isfinite(stamp);
  bool bounded = true;
  for (const Group& g : groups) {
    for (int i = 0; i < 3; ++i) {
      const double x = (*g.v)[i];
      if (!std::isfinite(x)) finite = false;
      else if (std::fabs(x) > (i < 2 ? g.bound_xy : g.bound_phi)) bounded = false;
    }
  }
  Track* track = find(from.writer);
  int reason = -1;
  if (!finite) reason = kNonFinite;
  else if (!bounded) reason = kOutOfBounds;
  else if (e && e->has_clock && stamp > e->now + e->max_future) reason = kFutureStamp;
  else if (e && e->has_clock && seq > static_cast<uint64_t>(e->expected) + static_cast<uint64_t>(e->window))
    reason = kSeqWindow;
  else if (e && e->steps >= 0 && seq >= static_cast<uint64_t>(e->steps) &&
           !(from.end_of_run && (e->end_writer == 0 || e->end_writer == from.writer)))
    reason = kUnmarkedEnd;
  else if ((e && e->has_clock && stamp < e->now - max_age) || (track && stamp < track->newest_stamp - max_age)) reason = kStale;
  else if (track && seq == track->newest_seq) reason = kRepeated;
  else if (track && seq < track->newest_seq) reason = kBackwards;
  if (reason >= 0) {
    ++counts_[reason];
    return reason == kRepeated ? Verdict::Repeat : Verdict::Drop;
  }
  if (!track) {
    if (tracks_.size() >= kMaxTracks)
      tracks_.erase(std::min_element(tracks_.begin(), tracks_.end(),
                                     [](const Track& a, const Track& b) { return a.used < b.used; }));
    tracks_.push_back(Track{from.writer, seq, stamp, 0});
    track = &tracks_.back();
  }
  track->newest_seq = seq;
  track->newest_stamp = std::max(track->newest_stamp, stamp);
  track->used = ++clock_;
  ++accepted_;
  return Verdict::Accept;
}

uint64_t InputGuard::dropped() const {
  uint64_t n = 0;
  for (int r = 0; r < kReasons; ++r)
    if (r != kRepeated) n += count(r);
  return n;
}

std::string InputGuard::summary() const {
  std::string s = topic_ + ": " + std::to_string(accepted_) + " accepted";
  for (int r = 0; r < kReasons; ++r)
    if (count(r)) s += ", " + std::string(reason_name(r)) + " " + std::to_string(count(r));
  return s;
}

}  // namespace omni::runtime
