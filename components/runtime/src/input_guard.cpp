#include "omni/runtime/input_guard.hpp"

#include <cmath>

namespace omni::runtime {

const char* InputGuard::reason_name(int r) {
  switch (r) {
    case kNonFinite: return "non_finite";
    case kOutOfBounds: return "out_of_bounds";
    case kStale: return "stale";
    case kRepeated: return "repeated_seq";
    case kBackwards: return "backward_seq";
  }
  return "?";
}

Verdict InputGuard::check(uint64_t seq, double stamp, std::initializer_list<Group> groups, double max_age) {
  bool finite = std::isfinite(stamp);
  bool bounded = true;
  for (const Group& g : groups) {
    for (int i = 0; i < 3; ++i) {
      const double x = (*g.v)[i];
      if (!std::isfinite(x)) finite = false;
      else if (std::fabs(x) > (i < 2 ? g.bound_xy : g.bound_phi)) bounded = false;
    }
  }
  int reason = -1;
  if (!finite) reason = kNonFinite;
  else if (!bounded) reason = kOutOfBounds;
  else if (any_ && stamp < newest_stamp_ - max_age) reason = kStale;
  else if (any_ && seq == newest_seq_) reason = kRepeated;
  else if (any_ && seq < newest_seq_) reason = kBackwards;
  if (reason >= 0) {
    ++counts_[reason];
    return reason == kRepeated ? Verdict::Repeat : Verdict::Drop;
  }
  any_ = true;
  newest_seq_ = seq;
  newest_stamp_ = std::max(newest_stamp_, stamp);
  ++accepted_;
  return Verdict::Accept;
}

uint64_t InputGuard::dropped() const {
  uint64_t n = 0;
  for (int r = 0; r < kReasons; ++r)
    if (r != kRepeated) n += counts_[r];
  return n;
}

std::string InputGuard::summary() const {
  std::string s = topic_ + ": " + std::to_string(accepted_) + " accepted";
  for (int r = 0; r < kReasons; ++r)
    if (counts_[r]) s += ", " + std::string(reason_name(r)) + " " + std::to_string(counts_[r]);
  return s;
}

}  // namespace omni::runtime
