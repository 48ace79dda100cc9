// Intra-process delivery (DESIGN.md "Zero copy"): co-located endpoints hand
// messages over without serialisation; outside subscribers still get them.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni_msgs::msg::Reference;
using omni::test::Sample;

using omni::test::iota;
using omni::test::Received;

TEST(IntraProcess, DeliversWithoutSerialisationWhenNoRemoteReader) {
  Context ctx(omni::test::test_options("intra"));
  const std::string topic = omni::test::unique_topic("intra");
  Received rx;
  auto sub = ctx.create_subscription<Reference>(topic, rx.callback());
  auto pub = ctx.create_publisher<Reference>(topic);
  // The local pair counts as matched immediately (no discovery involved).
  EXPECT_EQ(pub->matched_subscriptions(), 1u);
  EXPECT_EQ(sub->matched_publishers(), 1u);

  const uint64_t ser = omni::core::debug::serialize_calls();
  const uint64_t deser = omni::core::debug::deserialize_calls();
  for (uint64_t i = 0; i < 50; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return rx.msgs.size() >= 50; }));
  omni::test::spin_for(ctx, 100ms);  // a DDS copy of our own samples would show up here

  EXPECT_EQ(rx.seqs(), iota(0, 50));
  for (size_t i = 0; i < rx.msgs.size(); ++i) {
    Sample<Reference>::expect_eq(rx.msgs[i], Sample<Reference>::make(i));
    EXPECT_TRUE(rx.infos[i].intra_process);
    EXPECT_NE(rx.infos[i].publisher_id, 0u);
  }
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);
  EXPECT_EQ(omni::core::debug::deserialize_calls(), deser);
}

// Control for the test above: the counter does move when DDS is used.
TEST(IntraProcess, DisabledGoesThroughDdsAndSerialises) {
  auto options = omni::test::test_options("intra_off");
  options.intra_process = false;
  Context ctx(options);
  const std::string topic = omni::test::unique_topic("intra_off");
  Received rx;
  auto sub = ctx.create_subscription<Reference>(topic, rx.callback());
  auto pub = ctx.create_publisher<Reference>(topic);
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  const uint64_t ser = omni::core::debug::serialize_calls();
  const uint64_t loaned = omni::core::debug::loaned_writes();
  for (uint64_t i = 0; i < 10; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return rx.msgs.size() >= 10; }));
  omni::test::spin_for(ctx, 100ms);
  EXPECT_EQ(rx.seqs(), iota(0, 10));
  for (const auto& i : rx.infos) EXPECT_FALSE(i.intra_process);
  // Every DDS write of a plain type goes through the writer's loan: one loan
  // per sample, no TopicDataType::serialize call.
  EXPECT_EQ(omni::core::debug::loaned_writes() - loaned, 10u);
  EXPECT_EQ(pub->loaned(), 10u);
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);
}

TEST(IntraProcess, EveryLocalSubscriptionGetsEachMessageOnce) {
  Context ctx(omni::test::test_options("intra_fanout"));
  const std::string topic = omni::test::unique_topic("fanout");
  Received a, b;
  auto sub_a = ctx.create_subscription<Reference>(topic, a.callback());
  auto sub_b = ctx.create_subscription<Reference>(topic, b.callback());
  auto pub = ctx.create_publisher<Reference>(topic);
  EXPECT_EQ(pub->matched_subscriptions(), 2u);
  for (uint64_t i = 0; i < 20; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return a.msgs.size() >= 20 && b.msgs.size() >= 20; }));
  omni::test::spin_for(ctx, 100ms);
  EXPECT_EQ(a.seqs(), iota(0, 20));
  EXPECT_EQ(b.seqs(), iota(0, 20));
  // Dropping one subscription stops its delivery and unmatches it.
  sub_b.reset();
  EXPECT_EQ(pub->matched_subscriptions(), 1u);
  pub->publish(Sample<Reference>::make(20));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return a.msgs.size() >= 21; }));
  EXPECT_EQ(b.msgs.size(), 20u);
}

// Executor contract: one FIFO for messages and posted tasks, in arrival order.
TEST(Executor, MessagesAndTasksRunInArrivalOrder) {
  Context ctx(omni::test::test_options("fifo"));
  const std::string t1 = omni::test::unique_topic("fifo_a");
  const std::string t2 = omni::test::unique_topic("fifo_b");
  std::vector<std::string> order;
  auto sub1 = ctx.create_subscription<Reference>(
      t1, [&](const Reference& m, const MessageInfo&) { order.push_back("a" + std::to_string(m.seq())); });
  auto sub2 = ctx.create_subscription<omni_msgs::msg::WheelCommand>(
      t2, [&](const omni_msgs::msg::WheelCommand& m, const MessageInfo&) { order.push_back("b" + std::to_string(m.seq())); });
  auto p1 = ctx.create_publisher<Reference>(t1);
  auto p2 = ctx.create_publisher<omni_msgs::msg::WheelCommand>(t2);
  p1->publish(Sample<Reference>::make(0));
  ctx.post([&] { order.push_back("task"); });
  p2->publish(Sample<omni_msgs::msg::WheelCommand>::make(0));
  p1->publish(Sample<Reference>::make(1));
  EXPECT_EQ(ctx.queued(), 4u);
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return order.size() >= 4; }));
  EXPECT_EQ(order, (std::vector<std::string>{"a0", "task", "b0", "a1"}));
  EXPECT_FALSE(ctx.spin_once(10ms));  // nothing left: timeout
}

TEST(Executor, ShutdownFromAnotherThreadEndsSpin) {
  Context ctx(omni::test::test_options("shutdown"));
  int ran = 0;
  ctx.post([&] { ++ran; });
  std::thread stopper([&] {
    std::this_thread::sleep_for(50ms);
    ctx.shutdown();
  });
  ctx.spin();  // returns only because of shutdown()
  stopper.join();
  EXPECT_EQ(ran, 1);
  EXPECT_FALSE(ctx.ok());
  ctx.post([&] { ++ran; });  // dropped after shutdown
  EXPECT_FALSE(ctx.spin_once(10ms));
  EXPECT_EQ(ran, 1);
}

TEST(Executor, KeepLastDepthBoundsTheWaitingMessages) {
  Context ctx(omni::test::test_options("overflow"));
  const std::string topic = omni::test::unique_topic("overflow");
  omni::core::QosProfile shallow = omni::core::control_path_qos();
  shallow.depth = 5;
  Received rx;
  auto sub = ctx.create_subscription<Reference>(topic, rx.callback(), shallow);
  auto pub = ctx.create_publisher<Reference>(topic);
  for (uint64_t i = 0; i < 20; ++i) pub->publish(Sample<Reference>::make(i));  // executor not running
  omni::test::spin_for(ctx, 100ms);
  EXPECT_EQ(rx.seqs(), iota(15, 20));  // the newest 5 survive
  EXPECT_EQ(sub->dropped(), 15u);
  EXPECT_EQ(sub->received(), 5u);
}

// A reader in another participant that appears after the publisher has been
// skipping DDS writes must receive everything published after it matched.
TEST(IntraProcess, LateRemoteReaderGetsSubsequentMessages) {
  Context ctx(omni::test::test_options("late_pub"));
  const std::string topic = omni::test::unique_topic("late");
  Received local;
  auto sub = ctx.create_subscription<Reference>(topic, local.callback());
  auto pub = ctx.create_publisher<Reference>(topic);
  const uint64_t ser = omni::core::debug::serialize_calls();
  const uint64_t loaned = omni::core::debug::loaned_writes();
  for (uint64_t i = 0; i < 10; ++i) pub->publish(Sample<Reference>::make(i));
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);  // no remote reader yet: no DDS write
  EXPECT_EQ(omni::core::debug::loaned_writes(), loaned);

  Context other(omni::test::test_options("late_sub"));
  Received remote;
  auto remote_sub = other.create_subscription<Reference>(topic, remote.callback());
  ASSERT_TRUE(pub->wait_for_subscriptions(2, 5s));
  ASSERT_TRUE(remote_sub->wait_for_publishers(1, 5s));
  for (uint64_t i = 10; i < 30; ++i) pub->publish(Sample<Reference>::make(i));
  ASSERT_TRUE(omni::test::spin_until(other, [&] { return remote.msgs.size() >= 20; }));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return local.msgs.size() >= 30; }));
  omni::test::spin_for(ctx, 100ms);
  omni::test::spin_for(other, 100ms);
  EXPECT_EQ(remote.seqs(), iota(10, 30));
  EXPECT_EQ(local.seqs(), iota(0, 30));  // never twice, although DDS now carries them too
  for (const auto& i : local.infos) EXPECT_TRUE(i.intra_process);
  for (const auto& i : remote.infos) EXPECT_FALSE(i.intra_process);
  // Same writer identity on both paths (compared at seq 10: with writers on demand the
  // DDS writer, and so its identity, exists only from the remote reader's arrival on).
  ASSERT_EQ(local.infos.size(), 30u);
  EXPECT_EQ(remote.infos.front().publisher_id, local.infos[10].publisher_id);
  // Eager writers (the default): one identity from the first sample on.
  const char* writers = std::getenv("OMNI_DDS_WRITERS");
  if (writers == nullptr || std::string(writers) != "on_demand") {
    EXPECT_EQ(local.infos.front().publisher_id, local.infos[10].publisher_id);
  }
  EXPECT_EQ(omni::core::debug::loaned_writes() - loaned, 20u);  // one DDS write (a loan) per sample
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);
}

// With a subscriber in a second process, both it and the local subscription
// get every message, and the local one never twice.
TEST(IntraProcess, LocalAndOtherProcessBothGetEveryMessage) {
  Context ctx(omni::test::test_options("intra_mp"));
  const std::string topic = omni::test::unique_topic("intra_mp");
  constexpr int kCount = 300;
  Received local;
  auto sub = ctx.create_subscription<Reference>(topic, local.callback());
  auto pub = ctx.create_publisher<Reference>(topic);

  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "sub", topic, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("ready"));
  ASSERT_TRUE(pub->wait_for_subscriptions(2, 5s));  // local + the child's reader

  const uint64_t ser = omni::core::debug::serialize_calls();
  const uint64_t loaned = omni::core::debug::loaned_writes();
  for (int i = 0; i < kCount; ++i) {
    Reference m;
    omni::test::fill_header(m.stamp(), m.seq(), static_cast<uint64_t>(i));
    m.t(static_cast<double>(i) * 0.0025);  // what mw_peer checks
    pub->publish(m);
  }
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return local.msgs.size() >= kCount; }));
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("ok " + std::to_string(kCount)));
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  omni::test::spin_for(ctx, 100ms);
  EXPECT_EQ(local.seqs(), iota(0, kCount));
  for (const auto& i : local.infos) EXPECT_TRUE(i.intra_process);
  // Once per sample for DDS (a loan), never for the local hop.
  EXPECT_EQ(omni::core::debug::loaned_writes() - loaned, static_cast<uint64_t>(kCount));
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);
}
