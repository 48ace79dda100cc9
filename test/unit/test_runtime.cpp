// The runtime's step protocol without DDS (components/runtime/include/omni/runtime/
// step_input.hpp): repeats, the end of the run, out-of-order and bad input, and the join of
// two inputs of one step.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "omni/runtime/faults.hpp"
#include "omni/runtime/input_age.hpp"
#include "omni/runtime/step_input.hpp"

using namespace omni::runtime;

namespace {

const std::array<double, 3> kGood{0.1, 0.2, 0.3};
const std::array<double, 3> kNaN{0.1, std::numeric_limits<double>::quiet_NaN(), 0.3};
const std::array<double, 3> kHuge{1e9, 0.0, 0.0};
constexpr double kPeriod = 0.1;
constexpr double kMaxAge = 1.0;

Action judge(StepInput& in, uint64_t seq, long next, const std::array<double, 3>& v = kGood, double stamp = -1) {
  return in.judge(seq, stamp < 0 ? seq * kPeriod : stamp, {{&v, 100.0, 1e6}}, kMaxAge, next);
}

}  // namespace

TEST(RuntimeStepInput, NewStepsAreComputedInOrder) {
  StepInput in("/omni/state_estimate", 600);
  EXPECT_EQ(judge(in, 0, 0), Action::Compute);
  EXPECT_EQ(judge(in, 1, 1), Action::Compute);
  EXPECT_EQ(judge(in, 2, 2), Action::Compute);
  EXPECT_EQ(in.guard().accepted(), 3u);
}

TEST(RuntimeStepInput, ARepeatOfTheStepComputedLastIsRepublishedNeverComputed) {
  StepInput in("/omni/state_estimate", 600);
  ASSERT_EQ(judge(in, 0, 0), Action::Compute);
  ASSERT_EQ(judge(in, 1, 1), Action::Compute);
  // Step 1 was computed (next is 2): a retransmission of it gets the cached output.
  EXPECT_EQ(judge(in, 1, 2), Action::Republish);
  EXPECT_EQ(judge(in, 1, 2), Action::Republish);
  EXPECT_EQ(in.guard().count(InputGuard::kRepeated), 2u);
  EXPECT_EQ(in.guard().dropped(), 0u);  // repeats are the protocol, not bad input
  // A repeat of a step accepted but not computed yet (waiting for the other input): ignored.
  ASSERT_EQ(judge(in, 2, 2), Action::Compute);
  EXPECT_EQ(judge(in, 2, 2), Action::Ignore);
}

TEST(RuntimeStepInput, TheEndOfTheRunIsTheTimeOwnersStepAtTheNumberOfSteps) {
  StepInput in("/omni/state_estimate", 3);
  for (long k = 0; k < 3; ++k) ASSERT_EQ(judge(in, k, k), Action::Compute);
  EXPECT_EQ(judge(in, 3, 3), Action::EndOfRun);
  // Its retransmission is a repeat of a step never computed: ignored, never a second end.
  EXPECT_EQ(judge(in, 3, 3), Action::Ignore);
}

TEST(RuntimeStepInput, OutOfOrderAndBackwardSamplesAreNeverComputed) {
  StepInput in("/omni/state_estimate", 600);
  ASSERT_EQ(judge(in, 5, 0), Action::Compute);  // realtime may skip steps
  EXPECT_EQ(judge(in, 3, 6), Action::Drop);     // backwards against the newest accepted
  EXPECT_EQ(in.guard().count(InputGuard::kBackwards), 1u);
  ASSERT_EQ(judge(in, 6, 6), Action::Compute);
  EXPECT_EQ(judge(in, 6, 8), Action::Ignore);   // accepted earlier, older than the next step
}

TEST(RuntimeStepInput, BadValuesAreDroppedCountedAndNeverChangeTheNextVerdict) {
  StepInput in("/omni/state_estimate", 600);
  ASSERT_EQ(judge(in, 0, 0), Action::Compute);
  EXPECT_EQ(judge(in, 1, 1, kNaN), Action::Drop);
  EXPECT_EQ(judge(in, 1, 1, kHuge), Action::Drop);
  EXPECT_EQ(judge(in, 1, 1, kGood, std::numeric_limits<double>::infinity()), Action::Drop);
  EXPECT_EQ(in.guard().count(InputGuard::kNonFinite), 2u);
  EXPECT_EQ(in.guard().count(InputGuard::kOutOfBounds), 1u);
  // The dropped samples moved nothing: the good sample of step 1 is computed.
  EXPECT_EQ(judge(in, 1, 1), Action::Compute);
}

TEST(RuntimeStepInput, AStepTickWithoutValues) {
  StepInput clock("/clock", 10);
  EXPECT_EQ(clock.judge_step(0, 0), Action::Compute);
  EXPECT_EQ(clock.judge_step(0, 1), Action::Republish);
  EXPECT_EQ(clock.judge_step(2, 1), Action::Compute);
  EXPECT_EQ(clock.judge_step(1, 3), Action::Ignore);
  EXPECT_EQ(clock.judge_step(10, 3), Action::EndOfRun);
  EXPECT_STREQ(action_name(Action::Republish), "republish");
}

TEST(RuntimeStepOutput, KeepsTheStepComputedLast) {
  StepOutput<std::string> out;
  EXPECT_EQ(out.next(), 0);
  EXPECT_FALSE(out.message().has_value());
  out.computed(0, "step 0");
  out.computed(1, "step 1");
  EXPECT_EQ(out.next(), 2);
  EXPECT_EQ(out.last(), 1);
  EXPECT_EQ(*out.message(), "step 1");
}

TEST(RuntimeStepJoin, ReadyOnlyWhenBothInputsAreOfTheSameStepNotYetComputed) {
  StepJoin<std::string, int> join;
  EXPECT_FALSE(join.ready(0));
  join.put_first(0, "ref 0");
  EXPECT_FALSE(join.ready(0));  // the estimate of step 0 is missing
  join.put_second(1, 10);
  EXPECT_FALSE(join.ready(0));  // out of order: different steps
  join.put_first(1, "ref 1");
  ASSERT_TRUE(join.ready(0));
  EXPECT_EQ(*join.ready(0), 1);
  EXPECT_EQ(join.first(), "ref 1");
  EXPECT_EQ(join.second(), 10);
  EXPECT_FALSE(join.ready(2));  // step 1 computed already
}

TEST(RuntimeFaults, CodesOnTheWireAreNamed) {
  EXPECT_EQ(code(ControllerFault::None), 0);
  EXPECT_EQ(code(ControllerFault::InputsStale), 1);
  EXPECT_EQ(code(ControllerFault::NonFinite), 2);
  EXPECT_EQ(code(ControllerFault::EstimateDeadline), 3);
  EXPECT_STREQ(fault_name(ControllerFault::EstimateDeadline), "state_estimate_deadline");
  EXPECT_EQ(code(HardwareFault::EmergencyStop), 3);
  EXPECT_STREQ(fault_name(HardwareFault::Communication), "communication");
}

// Issue #28: a guard that one sample cannot capture (input_guard.hpp, step_input.hpp).
namespace {
Pace lockstep_pace() {
  Pace p;
  p.period = kPeriod;
  p.max_future = 1.0;  // window: 10 steps at 10 Hz
  return p;
}
Action from(StepInput& in, uint64_t writer, uint64_t seq, long next, double stamp = -1, bool end = false) {
  return in.judge(SampleOrigin{writer, end}, seq, stamp < 0 ? seq * kPeriod : stamp, {{&kGood, 100.0, 1e6}}, kMaxAge,
                  next);
}
}  // namespace

TEST(RuntimeWireTrust, ASampleFromTheFutureIsDroppedAndNeverBecomesTheNewest) {
  StepInput in("/omni/state_estimate", 600, lockstep_pace());
  ASSERT_EQ(from(in, 1, 0, 0), Action::Compute);
  // seq 2^63-1, seq 1000 and a stamp 1e6 s ahead, from the same writer and from a stranger.
  for (uint64_t w : {1u, 2u}) {
    EXPECT_EQ(from(in, w, static_cast<uint64_t>(INT64_MAX), 1, 0.1), Action::Drop);  // the stamp of the step
    EXPECT_EQ(from(in, w, 1000, 1, 0.1), Action::Drop);
    EXPECT_EQ(from(in, w, 1, 1, 1e6), Action::Drop);
  }
  EXPECT_EQ(in.guard().count(InputGuard::kSeqWindow), 4u);
  EXPECT_EQ(in.guard().count(InputGuard::kFutureStamp), 2u);
  // Nothing moved: the next real samples are computed.
  EXPECT_EQ(from(in, 1, 1, 1), Action::Compute);
  EXPECT_EQ(from(in, 1, 2, 2), Action::Compute);
  EXPECT_EQ(in.guard().count(InputGuard::kBackwards) + in.guard().count(InputGuard::kStale), 0u);
}

TEST(RuntimeWireTrust, EachWriterHasItsOwnTrackAndARestartedWriterStartsANewOne) {
  StepInput in("/omni/state_estimate", 600, lockstep_pace());
  for (long k = 0; k < 5; ++k) ASSERT_EQ(from(in, 1, k, k), Action::Compute);
  // A stranger in the window moves only its own track: seq 9, then the real writer's 5.
  EXPECT_EQ(from(in, 2, 9, 5), Action::Compute);
  EXPECT_EQ(from(in, 1, 5, 10), Action::Ignore);  // older than the step computed (judged, not dropped)
  EXPECT_EQ(in.guard().count(InputGuard::kBackwards), 0u);
  // A publisher that restarts is a new writer counting from 0 again: its own track, not
  // backward against the old one.
  StepInput again("/omni/state_estimate", 600, lockstep_pace());
  for (long k = 0; k < 5; ++k) ASSERT_EQ(from(again, 1, k, k), Action::Compute);
  EXPECT_EQ(from(again, 3, 0, 5), Action::Ignore);
  EXPECT_EQ(from(again, 3, 5, 5), Action::Compute);
  EXPECT_EQ(again.guard().count(InputGuard::kBackwards), 0u);
  EXPECT_EQ(again.guard().writers(), 2u);
}

TEST(RuntimeWireTrust, TheEndOfTheRunNeedsTheMarkerFromTheWriterFollowed) {
  StepInput in("/omni/state_estimate", 10, lockstep_pace());
  for (long k = 0; k < 10; ++k) ASSERT_EQ(from(in, 1, k, k), Action::Compute);
  EXPECT_EQ(from(in, 1, 10, 10), Action::Drop);                 // seq >= steps, no marker
  EXPECT_EQ(from(in, 2, 10, 10, -1, /*end=*/true), Action::Drop);  // marked, but not the writer followed
  EXPECT_EQ(in.guard().count(InputGuard::kUnmarkedEnd), 2u);
  EXPECT_EQ(from(in, 1, 10, 10, -1, /*end=*/true), Action::EndOfRun);
  // Early in the run a large seq is out of the window before it is an end.
  StepInput early("/omni/state_estimate", 600, lockstep_pace());
  ASSERT_EQ(from(early, 1, 40, 40), Action::Compute);
  EXPECT_EQ(from(early, 1, 600, 41, 4.1, true), Action::Drop);
  EXPECT_EQ(early.guard().count(InputGuard::kSeqWindow), 1u);
}

TEST(RuntimeWireTrust, RealtimeClockRunsFromTheStepComputedLastAndIsLostAfterASilence) {
  Pace p = lockstep_pace();
  p.realtime = true;
  p.time_scale = 1.0;
  p.reanchor_after = std::chrono::milliseconds(300);
  StepInput in("/omni/state_estimate", 6000, p);
  const auto t0 = StepInput::SteadyClock::now();
  auto at = [&](double s) { return t0 + std::chrono::duration_cast<StepInput::SteadyClock::duration>(std::chrono::duration<double>(s)); };
  const SampleOrigin w{1, false};
  auto judge_at = [&](uint64_t seq, long next, double when, double stamp = -1) {
    return in.judge(w, seq, stamp < 0 ? seq * kPeriod : stamp, {{&kGood, 100.0, 1e6}}, kMaxAge, next, -1, at(when));
  };
  // No clock yet (the graph's start, a respawn): the first good sample sets it.
  ASSERT_EQ(judge_at(500, 0, 0.0), Action::Compute);
  ASSERT_EQ(judge_at(501, 501, 0.1), Action::Compute);
  // 0.2 s later the clock says step ~503: seq 1000 and a stamp 100 s ahead are dropped.
  EXPECT_EQ(judge_at(1000, 502, 0.2, 50.2), Action::Drop);
  EXPECT_EQ(judge_at(502, 502, 0.2, 150.0), Action::Drop);
  EXPECT_EQ(judge_at(502, 502, 0.2), Action::Compute);
  // The window follows the wall clock: 0.25 s after step 502, step 512 is within it.
  EXPECT_EQ(judge_at(512, 503, 0.25 + 0.2), Action::Compute);
  // After a silence longer than reanchor_after there is no clock: a sample far ahead is
  // computed once (it holds the receiver at most until the next silence).
  EXPECT_EQ(judge_at(3000, 513, 1.0), Action::Compute);
}

TEST(RuntimeInputAge, LateInputsAndTheAgeDistribution) {
  InputAge ages(0.2);  // a 0.2 s control period
  EXPECT_EQ(ages.percentile(0.5), 0.0);
  for (int i = 1; i <= 100; ++i) ages.add(0.004 * i);  // 4 ms .. 400 ms
  EXPECT_EQ(ages.count(), 100u);
  EXPECT_EQ(ages.late(), 50u);  // 204 .. 400 ms are older than the period; 200 ms is not
  EXPECT_DOUBLE_EQ(ages.max(), 0.4);
  EXPECT_NEAR(ages.percentile(0.5), 0.2, 0.2 * 0.021);   // within one 2 % bin, never below
  EXPECT_GE(ages.percentile(0.5), 0.2);
  EXPECT_NEAR(ages.percentile(0.99), 0.396, 0.396 * 0.021);
  EXPECT_DOUBLE_EQ(ages.percentile(1.0), 0.4);           // capped at the exact maximum
  EXPECT_FALSE(ages.add(-0.01)) << "a stamp after the step's time is age 0, never late";
  EXPECT_FALSE(ages.add(0.0));
  EXPECT_TRUE(ages.add(1e6)) << "beyond the last bin: still counted";
  EXPECT_EQ(ages.count(), 103u);
  EXPECT_NE(ages.summary("poses used").find("103 poses used, age p50"), std::string::npos) << ages.summary("poses used");
  InputAge off;  // no period: nothing is late
  EXPECT_FALSE(off.add(5.0));
  EXPECT_EQ(off.late(), 0u);
}
