// The inputs of step k (DESIGN.md "Time", runtime/lockstep.hpp), written once for every
// component: each sample is checked by the input guard, then judged against the steps the
// component has computed:
//
//   Compute     a new step (seq >= the next step to compute): run the algorithm
//   Republish   the step computed last came again (a lockstep retransmission): publish the
//               cached output, never compute again
//   Ignore      an older step, or a repeat of one not computed last
//   Drop        refused by the guard (non-finite, out of bounds, stale, backwards): counted,
//               never used
//   EndOfRun    the time owner's end-of-run step (seq >= steps) carrying its explicit
//               end-of-run marker (core::MessageInfo::end_of_run), from the writer this input
//               follows (the one whose sample it computed last): pass the marker on and
//               finish. A seq >= steps without it is dropped (unmarked_end), never an end.
//
// The receiver's clock (Pace, InputGuard's Expectation): in lockstep the sim time of the
// step it computes next; in realtime the step it computed last, advanced on the wall clock
// at the graph's time scale. In realtime a receiver has no clock before its first step, nor
// after `reanchor_after` of wall clock without one (a pause, a respawn, the graph's start):
// then the first good sample it computes sets it again, so a sample that passed while there
// was no clock can hold the receiver for at most that long.
//
// No DDS here: the pieces are plain state, unit-tested without a participant
// (test/unit/test_runtime.cpp).
#pragma once

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <algorithm>
#include <array>

#include "omni/runtime/input_guard.hpp"

namespace omni::runtime {

enum class Action { Compute, Republish, Ignore, Drop, EndOfRun };

const char* action_name(Action a);

// How a receiver's clock runs (StepInput::pace).
struct Pace {
  double period = 0.1;       // control period, s of graph time
  double max_future = 1.0;   // limits.max_future, s
  bool realtime = false;
  double time_scale = 1.0;   // graph seconds per wall second (realtime)
  std::chrono::nanoseconds reanchor_after{std::chrono::seconds(1)};  // realtime, wall clock
};

class StepInput {
 public:
  using SteadyClock = std::chrono::steady_clock;
  // `steps`: the run's control periods (RunParams::steps()); seq >= steps marks its end.
  StepInput(std::string topic, long steps) : guard_(std::move(topic)), steps_(steps) {}
  // With a pace, every sample is judged against the receiver's clock and expectation, and
  // the end of the run needs the marker (the components' inputs). Without one (the
  // overloads without a SampleOrigin), the caller vouches for the samples.
  StepInput(std::string topic, long steps, const Pace& pace) : guard_(std::move(topic)), steps_(steps), pace_(pace) {
    has_pace_ = true;
  }

  // Judges one sample of step `seq`, given `next`, the next step this component computes.
  Action judge(uint64_t seq, double stamp, std::initializer_list<InputGuard::Group> groups, double max_age,
               long next) {
    const Verdict v = guard_.check(seq, stamp, groups, max_age);
    return classify(v, static_cast<long>(seq), next);
  }
  // The same, from `from`, judged against the receiver's clock. `expected` (>= next): the
  // step the receiver expects, when it is not `next` (a controller resumed from a
  // checkpoint expects the step after its log's last row).
  Action judge(const SampleOrigin& from, uint64_t seq, double stamp, std::initializer_list<InputGuard::Group> groups,
               double max_age, long next, long expected = -1, SteadyClock::time_point now = SteadyClock::now()) {
    const Expectation e = expectation(next, expected, now);
    const Verdict v = guard_.check(from, seq, stamp, groups, max_age, has_pace_ ? &e : nullptr);
    const Action a = classify(v, v == Verdict::Accept && seq > static_cast<uint64_t>(kMaxStep) ? kMaxStep : static_cast<long>(seq), next);
    if (a == Action::Compute) followed(from.writer, static_cast<long>(seq), now);
    return a;
  }
  // The same for an input whose values the guard does not check (the /clock tick).
  Action judge_step(long k, long next) const { return classify(Verdict::Accept, k, next); }
  // ... from `from` (the tick's step k from its stamp): the window, the end marker and
  // the writer's track, as judge() does.
  Action judge_step(const SampleOrigin& from, long k, double stamp, long next,
                    SteadyClock::time_point now = SteadyClock::now()) {
    const std::array<double, 3> none{0.0, 0.0, 0.0};
    return judge(from, k < 0 ? 0 : static_cast<uint64_t>(k), stamp, {{&none, 1.0, 1.0}}, 1e300, next, -1, now);
  }

  // The receiver's expectation now (for the plant's own guard too).
  Expectation expectation(long next, long expected = -1, SteadyClock::time_point now = SteadyClock::now()) const {
    Expectation e;
    e.max_future = pace_.max_future;
    e.window = seq_window(pace_.max_future, 1.0 / pace_.period);
    e.steps = steps_;
    e.end_writer = followed_writer_;
    long step = std::max(next, expected);
    double t = step * pace_.period;
    if (pace_.realtime) {
      const auto since = now - anchored_at_;
      e.has_clock = anchored_ && since < pace_.reanchor_after;
      if (e.has_clock) {
        const double graph = std::chrono::duration<double>(since).count() * pace_.time_scale;
        step = std::max(step, anchor_step_ + static_cast<long>(graph / pace_.period));
        t = std::max(t, anchor_step_ * pace_.period + graph);
      }
    }
    e.expected = step;
    e.now = t;
    return e;
  }

  InputGuard& guard() { return guard_; }
  const InputGuard& guard() const { return guard_; }
  long steps() const { return steps_; }

 private:
  static constexpr long kMaxStep = std::numeric_limits<long>::max();
  void followed(uint64_t writer, long k, SteadyClock::time_point now) {
    followed_writer_ = writer;
    anchored_ = true;
    anchor_step_ = k;
    anchored_at_ = now;
  }

  Action classify(Verdict v, long k, long next) const {
    if (v == Verdict::Drop) return Action::Drop;
    if (v == Verdict::Repeat) return k == next - 1 ? Action::Republish : Action::Ignore;
    if (k >= steps_) return Action::EndOfRun;
    if (k == next - 1) return Action::Republish;  // the step computed last, not seen as a repeat by the guard
    if (k < next) return Action::Ignore;
    return Action::Compute;
  }

  InputGuard guard_;
  long steps_;
  Pace pace_;
  bool has_pace_ = false;
  uint64_t followed_writer_ = 0;  // the writer of the sample computed last (its end marker counts)
  bool anchored_ = false;         // realtime: the clock runs from anchor_step_ at anchored_at_
  long anchor_step_ = 0;
  SteadyClock::time_point anchored_at_{};
};

// The output of the step computed last, kept to answer a retransmission with the same bytes.
template <class Msg>
class StepOutput {
 public:
  void computed(long k, const Msg& m) {
    k_ = k;
    msg_ = m;
  }
  long next() const { return k_ + 1; }  // the next step to compute (0 before the first)
  long last() const { return k_; }
  const std::optional<Msg>& message() const { return msg_; }

 private:
  long k_ = -1;
  std::optional<Msg> msg_;
};

// The join of two inputs of the same step (the controller's reference and state estimate):
// the newest accepted sample of each; ready() once both are of the same step, not yet computed.
template <class A, class B>
class StepJoin {
 public:
  void put_first(long k, const A& a) { a_ = std::make_pair(k, a); }
  void put_second(long k, const B& b) { b_ = std::make_pair(k, b); }
  // The step both inputs are of, when it is >= `next`.
  std::optional<long> ready(long next) const {
    if (!a_ || !b_ || a_->first != b_->first || a_->first < next) return std::nullopt;
    return a_->first;
  }
  const A& first() const { return a_->second; }
  const B& second() const { return b_->second; }
  bool has_second() const { return b_.has_value(); }

 private:
  std::optional<std::pair<long, A>> a_;
  std::optional<std::pair<long, B>> b_;
};

}  // namespace omni::runtime
