#include <gtest/gtest.h>

#include "omni/runtime/deadline.hpp"
#include "omni/runtime/input_guard.hpp"

using namespace omni::scenario;
using namespace omni::runtime;
using namespace std::chrono;

TEST(DeadlineMonitor, LatenessIsMeasuredAgainstTheSchedulesPhase) {

  DeadlineMonitor m("test", 0.1);
  const auto t0 = steady_clock::now();
  auto at = [&](double s) { return t0 + duration_cast<steady_clock::duration>(duration<double>(s)); };
  EXPECT_DOUBLE_EQ(m.arrived(0, at(0.05)), 0.0);   // the first sample came 50 ms late ...
  EXPECT_NEAR(m.arrived(1, at(0.10)), 0.0, 1e-9);  // ... which the schedule's phase then shows
  EXPECT_NEAR(m.arrived(2, at(0.20)), 0.0, 1e-9);
  EXPECT_NEAR(m.arrived(3, at(0.33)), 0.03, 1e-9);  // 30 ms late: within half a period
  EXPECT_EQ(m.misses(), 0u);
  EXPECT_NEAR(m.arrived(4, at(0.46)), 0.06, 1e-9);  // 60 ms late: a miss
  EXPECT_EQ(m.misses(), 1u);
  m.arrived(6, at(0.60));  // period 5 never came
  EXPECT_EQ(m.misses(), 2u);
  EXPECT_NE(m.summary().find("2 deadline misses"), std::string::npos) << m.summary();
  EXPECT_NE(m.summary().find("max 60.000 ms"), std::string::npos) << m.summary();
}

#include "omni/runtime/input_guard.hpp"

TEST(InputGuard, ClassifiesEveryBadKind) {
  InputGuard g("topic");
  const std::array<double, 3> ok{0.1, 0.2, 0.3}, nan{0.1, std::nan(""), 0.3}, big{1e9, 0.0, 0.0};
  auto check = [&](uint64_t seq, double stamp, const std::array<double, 3>& v) {
    return g.check(seq, stamp, {{&v, 100.0, 100.0}}, 1.0);
  };
  EXPECT_EQ(check(0, 0.0, ok), Verdict::Accept);
  EXPECT_EQ(check(1, 0.1, nan), Verdict::Drop);
  EXPECT_EQ(check(1, 0.1, big), Verdict::Drop);
  EXPECT_EQ(check(1, 0.1, ok), Verdict::Accept);
  EXPECT_EQ(check(1, 0.1, ok), Verdict::Repeat);
  EXPECT_EQ(check(0, 0.1, ok), Verdict::Drop);   // backwards
  EXPECT_EQ(check(2, -5.0, ok), Verdict::Drop);  // stale
  EXPECT_EQ(check(2, 0.2, ok), Verdict::Accept);
  EXPECT_EQ(g.count(InputGuard::kNonFinite), 1u);
  EXPECT_EQ(g.count(InputGuard::kOutOfBounds), 1u);
  EXPECT_EQ(g.count(InputGuard::kRepeated), 1u);
  EXPECT_EQ(g.count(InputGuard::kBackwards), 1u);
  EXPECT_EQ(g.count(InputGuard::kStale), 1u);
  EXPECT_EQ(g.dropped(), 4u);
  EXPECT_EQ(g.accepted(), 3u);
}
