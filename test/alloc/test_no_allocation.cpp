// Nothing on the control path allocates after activation. This binary replaces the global
// operator new/delete with counting versions and checks that one controller, observer and
// plant step (every controller and observer, both plants) make no heap allocation once
// warmed up. One message hop (between processes and inside a container) is
// test_hop_allocation.cpp.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "omni/bringup/direct_runner.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/sim/steppers.hpp"
#include "omni/controller/controller.hpp"
#include "omni/trajectory/trajectory.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {
// Counts the heap allocations made while it is alive (any thread).
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};
}  // namespace

using namespace omni;

struct Case {
  const char* controller;
  const char* observer;
  const char* plant;
};

class NoAllocation : public ::testing::TestWithParam<Case> {};

TEST_P(NoAllocation, ControllerObserverAndPlantStepsDoNotAllocate) {
  const Case c = GetParam();
  const sim::Scenario s = scenario::load_scenario(
      {std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml"},
      {std::string("controller.type=") + c.controller, std::string("observer.type=") + c.observer,
       std::string("plant.model=") + c.plant});
  // Activation: everything is built and sized here.
  sim::PlantStepper plant(s.plant, s.run);
  sim::ObserverStepper observer(s.observer, s.run);
  const control::Controller controller(s.controller);
  control::ControllerState cstate;
  sim::PlantState state = sim::initial_state(s);
  const double dt = s.run.period();
  auto one_period = [&](long k) {
    const trajectory::ReferencePoint ref = trajectory::evaluate(s.trajectory, s.run.time_of(k));
    const observer::Estimate est = observer.step(state.q, state.q_dot);
    const control::ControllerOutput out = control::step(controller, cstate, ref, est, dt);
    plant.advance(state, out.torque, out.wheel_speed_rpm);
    return out;
  };
  one_period(0);  // warm up
  long allocations = 0;
  double sink = 0.0;
  {
    AllocationCounter counter;
    for (long k = 1; k < 300; ++k) sink += one_period(k).torque.sum();
    allocations = counter.count();
  }
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(allocations, 0) << c.controller << " / " << c.observer << " / " << c.plant << ": 299 periods";
}

INSTANTIATE_TEST_SUITE_P(
    Steps, NoAllocation,
    ::testing::Values(Case{"intelligent", "ideal", "torque"}, Case{"intelligent", "sliding_mode", "torque"},
                      Case{"conventional", "ideal", "torque"}, Case{"intelligent", "sliding_mode", "wheel_speed"},
                      Case{"pid", "ideal", "torque"}, Case{"smc", "ideal", "torque"}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return std::string(i.param.controller) + "_" + i.param.observer + "_" + i.param.plant;
    });

// A counter that counts is the premise of the test above.
TEST(AllocationCounter, CountsAnAllocation) {
  long n = 0;
  {
    AllocationCounter counter;
    auto* p = new std::vector<int>(100);
    n = counter.count();
    delete p;
  }
  EXPECT_GE(n, 2);
}
