// Every received sample is checked before use (trust near a robot): non-finite values,
// values outside configured physical bounds, time stamps older than a configured age, and
// `seq` going backwards or repeating. Such a sample is dropped — never used — and counted
// per topic and per reason; the counts go into /<ns>/controller_status and the end-of-run
// summary of each component.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "omni/scenario/limits.hpp"

namespace omni::runtime {

using scenario::InputLimits;

enum class Verdict { Accept, Repeat, Drop };

class InputGuard {
 public:
  enum Reason { kNonFinite, kOutOfBounds, kStale, kRepeated, kBackwards, kReasons };
  static const char* reason_name(int r);

  explicit InputGuard(std::string topic) : topic_(std::move(topic)) {}

  // Checks one sample: `values` are groups of three with their bound. Accept updates the
  // newest seq/stamp; Repeat (same seq as the newest accepted: a lockstep retransmission)
  // and Drop are counted and the sample must not be used.
  struct Group {
    const std::array<double, 3>* v;
    double bound_xy;   // bound for elements 0 and 1
    double bound_phi;  // bound for element 2
  };
  Verdict check(uint64_t seq, double stamp, std::initializer_list<Group> groups, double max_age);

  uint64_t dropped() const;  // all reasons except kRepeated
  uint64_t count(int reason) const { return counts_[reason]; }
  uint64_t accepted() const { return accepted_; }
  const std::string& topic() const { return topic_; }
  std::string summary() const;  // "topic: N accepted, dropped: non_finite 1, ..."

 private:
  std::string topic_;
  std::array<uint64_t, kReasons> counts_{};
  uint64_t accepted_ = 0;
  bool any_ = false;
  uint64_t newest_seq_ = 0;
  double newest_stamp_ = 0.0;
};

}  // namespace omni::runtime
