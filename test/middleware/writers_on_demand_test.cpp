// DDS writers on demand (ContextOptions::writers_on_demand): a publisher gets its DDS
// writer only once a reader of its topic in another participant is known; until then it
// serves its local subscriptions intra-process. Every cross-participant test of this
// suite also runs with OMNI_DDS_WRITERS=on_demand (prefix middleware.on_demand.).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <vector>

#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::Gid;
using omni::core::MessageInfo;
using omni::core::QosProfile;
using omni_msgs::msg::Reference;
using omni::test::Sample;

using omni::test::iota;
using omni::test::Received;

namespace {
omni::core::ContextOptions on_demand(const std::string& name) {
  auto o = omni::test::test_options(name);
  o.writers_on_demand = 1;
  return o;
}
bool has_writer(const Gid& gid) { return gid != Gid{}; }  // a publisher's gid is its DDS writer's GUID
}  // namespace

// No DDS writer while only local subscriptions listen; a reader in another participant
// brings one, and receives every sample published after it matched, in order, while the
// local subscription keeps receiving each sample once.
TEST(WritersOnDemand, NoWriterUntilARemoteReaderAppearsThenEverySampleArrives) {
  Context ctx(on_demand("on_demand_pub"));
  const std::string topic = omni::test::unique_topic("on_demand");
  Received local;
  auto sub = ctx.create_subscription<Reference>(topic, local.callback());
  auto pub = ctx.create_publisher<Reference>(topic);
  for (uint64_t i = 0; i < 10; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return local.msgs.size() >= 10; }));
  EXPECT_FALSE(has_writer(pub->gid()));
  EXPECT_EQ(pub->matched_subscriptions(), 1u);                 // the local one
  EXPECT_TRUE(pub->wait_for_acknowledgments(100ms));           // nothing to acknowledge

  Context other(omni::test::test_options("on_demand_sub"));  // eager: its reader is what counts
  Received remote;
  auto remote_sub = other.create_subscription<Reference>(topic, remote.callback());
  ASSERT_TRUE(pub->wait_for_subscriptions(2, 5s));
  EXPECT_TRUE(has_writer(pub->gid()));
  ASSERT_TRUE(remote_sub->wait_for_publishers(1, 5s));
  for (uint64_t i = 10; i < 40; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(other, [&] { return remote.msgs.size() >= 30; }));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return local.msgs.size() >= 40; }));
  omni::test::spin_for(ctx, 100ms);
  omni::test::spin_for(other, 100ms);
  EXPECT_EQ(remote.seqs(), iota(10, 40));
  EXPECT_EQ(local.seqs(), iota(0, 40));
  EXPECT_TRUE(pub->wait_for_acknowledgments(5s));
  // The placeholder identity before the writer, the writer's identity after it, on both paths.
  EXPECT_NE(local.infos[0].publisher_id, 0u);
  EXPECT_EQ(remote.infos.front().publisher_id, local.infos[10].publisher_id);
  EXPECT_EQ(local.infos[39].publisher_id, local.infos[10].publisher_id);
}

// A publisher created when a remote reader of its topic is already known gets its writer
// in its constructor.
TEST(WritersOnDemand, ReaderAlreadyKnownGivesAWriterAtOnce) {
  Context ctx(on_demand("on_demand_pub2"));
  Context other(omni::test::test_options("on_demand_sub2"));
  const std::string topic = omni::test::unique_topic("on_demand_known");
  Received remote;
  auto remote_sub = other.create_subscription<Reference>(topic, remote.callback());
  auto first = ctx.create_publisher<Reference>(topic);
  ASSERT_TRUE(first->wait_for_subscriptions(1, 5s));  // discovered: `first` got its writer
  EXPECT_TRUE(has_writer(first->gid()));
  auto second = ctx.create_publisher<Reference>(topic);
  EXPECT_TRUE(has_writer(second->gid()));
}

// TRANSIENT_LOCAL keeps samples for late joiners: its writer cannot wait for them.
TEST(WritersOnDemand, TransientLocalWritersAreEager) {
  Context ctx(on_demand("on_demand_tl"));
  QosProfile qos = omni::core::control_path_qos();
  qos.durability = QosProfile::Durability::TransientLocal;
  auto pub = ctx.create_publisher<Reference>(omni::test::unique_topic("on_demand_tl"), qos);
  EXPECT_TRUE(has_writer(pub->gid()));
  auto volatile_pub = ctx.create_publisher<Reference>(omni::test::unique_topic("on_demand_vol"));
  EXPECT_FALSE(has_writer(volatile_pub->gid()));
}

// Without intra-process delivery the local subscriptions need the DDS writer: eager.
TEST(WritersOnDemand, WithoutIntraProcessWritersAreEager) {
  auto o = on_demand("on_demand_nointra");
  o.intra_process = false;
  Context ctx(o);
  auto pub = ctx.create_publisher<Reference>(omni::test::unique_topic("on_demand_nointra"));
  EXPECT_TRUE(has_writer(pub->gid()));
}

// A publisher destroyed before any reader appears, and a Context torn down with writers
// still waiting, leave nothing behind (the demand thread stops first).
TEST(WritersOnDemand, WaitingWritersGoAwayCleanly) {
  const std::string topic = omni::test::unique_topic("on_demand_gone");
  // 8 rounds, 16 participants: the loopback profile's initial peers cover participant ids
  // 0..31 of a process (maxInitialPeersRange), and Fast DDS does not reuse them at once.
  for (int round = 0; round < 8; ++round) {
    Context ctx(on_demand("on_demand_gone"));
    auto a = ctx.create_publisher<Reference>(topic);
    auto b = ctx.create_publisher<Reference>(topic);
    a.reset();  // taken off the waiting list
    Context other(omni::test::test_options("on_demand_gone_sub"));
    auto remote_sub = other.create_subscription<Reference>(topic, [](const Reference&, const MessageInfo&) {});
    if (round % 2 == 0) {
      ASSERT_TRUE(b->wait_for_subscriptions(1, 5s)) << "round " << round;
    }  // round % 2 == 1: torn down while the writer may be being created
  }
}

TEST(WritersOnDemand, EnvironmentChoosesAndBadValuesAreRefused) {
  ::setenv("OMNI_DDS_WRITERS", "on_demand", 1);
  {
    Context ctx(omni::test::test_options("on_demand_env"));
    auto pub = ctx.create_publisher<Reference>(omni::test::unique_topic("on_demand_env"));
    EXPECT_FALSE(has_writer(pub->gid()));
  }
  ::setenv("OMNI_DDS_WRITERS", "eager", 1);
  {
    Context ctx(omni::test::test_options("on_demand_env"));
    auto pub = ctx.create_publisher<Reference>(omni::test::unique_topic("on_demand_env"));
    EXPECT_TRUE(has_writer(pub->gid()));
  }
  omni::test::expect_context_refuses_env("OMNI_DDS_WRITERS", "lazy", "OMNI_DDS_WRITERS='lazy' is not 'eager' or 'on_demand'");
  ::unsetenv("OMNI_DDS_WRITERS");
}
