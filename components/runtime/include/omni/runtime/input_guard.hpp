// Every received sample is checked before use (trust near a robot): non-finite values,
// values outside configured physical bounds, time stamps older than a configured age or
// further ahead of the receiver's own clock than limits.max_future, a seq outside the window
// of the step the receiver expects, and `seq` going backwards or repeating. Such a sample is
// dropped — never used, never kept as the newest — and counted per topic and per reason; the
// counts go into /diagnostics, /<ns>/controller_status and the end-of-run summary of each
// component.
//
// Per writer: seq and stamp are tracked for each writer (MessageInfo::publisher_id, the same
// on the intra-process and the DDS path). A writer's first sample starts that writer's own
// track (a restarted publisher is a new DDS writer, so it starts one too); it never moves
// another writer's track. So no single sample can change what the samples of another writer
// are judged by: a sample of seq 2^63-1, or stamped a day ahead, from anyone is dropped
// (seq_window, future_stamp), and one that passed could only move its own writer's track.
//
// The receiver's side (Expectation): its own clock (sim time in lockstep, the wall clock on
// the graph's time scale in realtime) and the step it expects. A sample is accepted only if
//   stamp <= now + max_future   and   stamp >= now - max_age   and
//   seq   <= expected + window  (window = max(1, ceil(max_future * control_rate)) steps)
// and, for a seq >= steps (the end of the run), only if it carries the time owner's explicit
// end-of-run marker from the writer the receiver follows (StepInput); else `unmarked_end`.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "omni/scenario/limits.hpp"

namespace omni::runtime {

using scenario::InputLimits;

enum class Verdict { Accept, Repeat, Drop };

// Who sent a sample (core::MessageInfo): the writer's identity and whether the sample
// carries the time owner's end-of-run marker.
struct SampleOrigin {
  uint64_t writer = 0;  // MessageInfo::publisher_id; 0: unknown (one shared track)
  bool end_of_run = false;
};

// The receiver's own view when it judges a sample. Without one (nullptr), only the values,
// the writer's own track and `max_age` against that track are checked.
struct Expectation {
  // false: the receiver has no clock yet (realtime, before its first step): `now`,
  // `expected` and `window` are not checked, the end of the run is.
  bool has_clock = true;
  double now = 0.0;       // the receiver's clock, s of graph time
  long expected = 0;      // the step it expects next
  long window = 1;        // steps a seq may lie ahead of `expected`
  double max_future = 1.0;  // s a stamp may lie ahead of `now`
  long steps = -1;        // the run's steps: seq >= steps ends the run (-1: no end)
  // The writer whose end-of-run marker counts (0: any marked sample).
  uint64_t end_writer = 0;
};

// The seq window for a control rate and limits.max_future (Expectation::window).
long seq_window(double max_future, double control_rate);

class InputGuard {
 public:
  enum Reason {
    kNonFinite, kOutOfBounds, kStale, kRepeated, kBackwards,
    kFutureStamp,  // stamped more than max_future ahead of the receiver's clock
    kSeqWindow,    // seq further ahead of the step expected than the window
    kUnmarkedEnd,  // seq >= steps without the time owner's end-of-run marker
    kMalformed,    // did not deserialise, or outside the type's documented bounds (counted by the caller)
    kForeignWriter,  // a command from a writer that is not the named commander (counted by the caller)
    kReasons
  };
  static const char* reason_name(int r);

  explicit InputGuard(std::string topic) : topic_(std::move(topic)) {}

  // Checks one sample: `values` are groups of three with their bound. Accept updates the
  // newest seq/stamp of the writer's track; Repeat (same seq as that writer's newest
  // accepted: a lockstep retransmission) and Drop are counted and the sample must not be
  // used.
  struct Group {
    const std::array<double, 3>* v;
    double bound_xy;   // bound for elements 0 and 1
    double bound_phi;  // bound for element 2
  };
  Verdict check(uint64_t seq, double stamp, std::initializer_list<Group> groups, double max_age) {
    return check(SampleOrigin{}, seq, stamp, groups, max_age, nullptr);
  }
  Verdict check(const SampleOrigin& from, uint64_t seq, double stamp, std::initializer_list<Group> groups,
                double max_age, const Expectation* expect);

  // A drop decided outside check() (kMalformed, kForeignWriter): counted here.
  void count_drop(Reason r) { ++counts_[r]; }
  // The samples of this input that the middleware refused to decode (core::Subscription::
  // malformed_counter(), counted on its receive thread) are counted as kMalformed.
  void count_malformed_of(std::shared_ptr<const std::atomic<uint64_t>> counter) { malformed_ = std::move(counter); }

  uint64_t dropped() const;  // all reasons except kRepeated
  uint64_t count(int reason) const {
    return counts_[reason] + (reason == kMalformed && malformed_ ? malformed_->load(std::memory_order_relaxed) : 0);
  }
  uint64_t accepted() const { return accepted_; }
  const std::string& topic() const { return topic_; }
  std::string summary() const;  // "topic: N accepted, dropped: non_finite 1, ..."
  size_t writers() const { return tracks_.size(); }  // writers with a track

 private:
  struct Track {
    uint64_t writer = 0;
    uint64_t newest_seq = 0;
    double newest_stamp = 0.0;
    uint64_t used = 0;  // for eviction: the least recently used track goes first
  };
  static constexpr size_t kMaxTracks = 16;  // a flood of new writers evicts only old tracks
  Track* find(uint64_t writer);

  std::string topic_;
  std::array<uint64_t, kReasons> counts_{};
  uint64_t accepted_ = 0;
  uint64_t clock_ = 0;
  std::vector<Track> tracks_;
  std::shared_ptr<const std::atomic<uint64_t>> malformed_;
};

}  // namespace omni::runtime
