// The arbitration between a launch's commanders (runtime/origin.hpp CommandWriters), without
// DDS: tokens, priorities, holds, the foreign writer and OMNI_COMMANDERS as omni launch writes it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "omni/runtime/origin.hpp"

using omni::runtime::Commander;
using omni::runtime::CommandWriters;
using omni::runtime::InputGuard;

namespace {
omni::core::MessageInfo from(const std::string& token, uint8_t writer) {
  omni::core::MessageInfo m;
  m.sender_token = omni::runtime::command_token_of(token);
  m.publisher_gid[0] = writer;
  return m;
}
std::vector<Commander> two(long hold_periods) {
  return {Commander{"controller", omni::runtime::command_token_of("t/controller"), 0, 0},
          Commander{"safety", omni::runtime::command_token_of("t/safety"), 10, hold_periods}};
}
}  // namespace

TEST(CommanderTable, TheHigherPriorityPreemptsForItsHoldAndTheLowerComesBack) {
  CommandWriters w(two(2));
  InputGuard guard("wheel_command");
  const auto controller = from("t/controller", 1), safety = from("t/safety", 2);
  // The controller alone drives.
  for (uint64_t k = 0; k < 5; ++k) {
    const int c = w.admit(controller, k, guard, "plant");
    ASSERT_EQ(c, 0);
    w.drove(c, k, "plant");
  }
  EXPECT_EQ(w.active(), "controller");
  // The safety node's command of step 5 arrives after the controller's: it overrides it (the
  // receiver latches the newest); from step 6 on the controller's are preempted.
  ASSERT_EQ(w.admit(controller, 5, guard, "plant"), 0);
  w.drove(0, 5, "plant");
  ASSERT_EQ(w.admit(safety, 5, guard, "plant"), 1);
  w.drove(1, 5, "plant");
  EXPECT_EQ(w.active(), "safety");
  for (uint64_t k = 6; k < 10; ++k) {
    EXPECT_EQ(w.admit(controller, k, guard, "plant"), CommandWriters::kPreempted) << k;
    ASSERT_EQ(w.admit(safety, k, guard, "plant"), 1);
    w.drove(1, k, "plant");
  }
  // Its newest is step 9; hold 2 periods: the controller's 10 and 11 are preempted, 12 drives.
  EXPECT_EQ(w.admit(controller, 10, guard, "plant"), CommandWriters::kPreempted);
  EXPECT_EQ(w.admit(controller, 11, guard, "plant"), CommandWriters::kPreempted);
  ASSERT_EQ(w.admit(controller, 12, guard, "plant"), 0);
  w.drove(0, 12, "plant");
  EXPECT_EQ(w.active(), "controller");
  EXPECT_EQ(w.preempted(), 6u);
  EXPECT_EQ(w.takeovers(), 2u);
  EXPECT_EQ(guard.count(InputGuard::kForeignWriter), 0u);
  // The lower never preempts the higher.
  EXPECT_EQ(w.admit(safety, 12, guard, "plant"), 1);
  EXPECT_EQ(w.summary(), "commanders controller (0), safety (10): preempted 6, takeovers 2, driving: controller");
}

TEST(CommanderTable, WithoutAHoldTheHigherWinsOnlyTheStepsItSends) {
  CommandWriters w(two(0));
  InputGuard guard("wheel_command");
  const auto controller = from("t/controller", 1), safety = from("t/safety", 2);
  w.drove(w.admit(safety, 3, guard, "plant"), 3, "plant");
  EXPECT_EQ(w.admit(controller, 3, guard, "plant"), CommandWriters::kPreempted);
  EXPECT_EQ(w.admit(controller, 4, guard, "plant"), 0);
}

TEST(CommanderTable, AWriterWithoutACommandersTokenIsForeignAndNamed) {
  CommandWriters w(two(2));
  InputGuard guard("wheel_command");
  EXPECT_EQ(w.admit(from("t", 7), 0, guard, "plant"), CommandWriters::kForeign);  // the launch's bare token
  EXPECT_EQ(w.admit(from("", 8), 0, guard, "plant"), CommandWriters::kForeign);   // none at all
  EXPECT_EQ(w.admit(from("", 8), 1, guard, "plant"), CommandWriters::kForeign);
  EXPECT_EQ(guard.count(InputGuard::kForeignWriter), 3u);
  EXPECT_EQ(w.foreign().size(), 2u);
  EXPECT_EQ(w.writers_seen(), 2u);
  EXPECT_EQ(w.preempted(), 0u);
}

TEST(CommanderTable, OmniCommandersIsReadAsOmniLaunchWritesIt) {
  const auto c = omni::runtime::parse_commanders("controller=0,0,abc/controller;safety=10,0.45,abc/safety", 5.0);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].name, "controller");
  EXPECT_EQ(c[0].priority, 0);
  EXPECT_EQ(c[0].hold_periods, 0);
  EXPECT_EQ(c[1].priority, 10);
  EXPECT_EQ(c[1].hold_periods, 3);  // 0.45 s at 5 Hz: 2.25 periods, rounded up
  EXPECT_EQ(c[1].token, omni::runtime::command_token_of("abc/safety"));
  // The environment: OMNI_COMMANDERS wins over OMNI_COMMAND_TOKEN.
  ::setenv("OMNI_COMMANDERS", "a=1,0.2,x/a;b=2,0,x/b", 1);
  ::setenv("OMNI_COMMAND_TOKEN", "x/a", 1);
  CommandWriters w(10.0);
  EXPECT_EQ(w.commanders(), 2u);
  EXPECT_EQ(w.table(), "a (1), b (2)");
  ::setenv("OMNI_COMMANDERS", "", 1);
  CommandWriters one(10.0);
  EXPECT_EQ(one.commanders(), 1u);  // the launch's one token
  ::unsetenv("OMNI_COMMANDERS");
  ::unsetenv("OMNI_COMMAND_TOKEN");
  EXPECT_FALSE(CommandWriters(10.0).named());
}

TEST(CommanderTable, ABadTableIsRefusedNamingTheEntry) {
  for (const char* bad : {"controller", "controller=0,0", "c=x,0,t", "c=0,-1,t", "c=0,61,t",
                          "c=0,0,t;c=1,0,u", "c=0,0,t;d=1,0,t"}) {
    try {
      omni::runtime::parse_commanders(bad, 10.0);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("OMNI_COMMANDERS: '"), std::string::npos) << e.what();
    }
  }
}
