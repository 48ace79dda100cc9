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
//   EndOfRun    the time owner's end-of-run step (seq >= steps): pass it on and finish
//
// No DDS here: the pieces are plain state, unit-tested without a participant
// (test/unit/test_runtime.cpp).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>

#include "omni/runtime/input_guard.hpp"

namespace omni::runtime {

enum class Action { Compute, Republish, Ignore, Drop, EndOfRun };

const char* action_name(Action a);

class StepInput {
 public:
  // `steps`: the run's control periods (RunParams::steps()); seq >= steps marks its end.
  StepInput(std::string topic, long steps) : guard_(std::move(topic)), steps_(steps) {}

  // Judges one sample of step `seq`, given `next`, the next step this component computes.
  Action judge(uint64_t seq, double stamp, std::initializer_list<InputGuard::Group> groups, double max_age,
               long next) {
    const Verdict v = guard_.check(seq, stamp, groups, max_age);
    return classify(v, static_cast<long>(seq), next);
  }
  // The same for an input whose values the guard does not check (the /clock tick).
  Action judge_step(long k, long next) const { return classify(Verdict::Accept, k, next); }

  const InputGuard& guard() const { return guard_; }
  long steps() const { return steps_; }

 private:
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
