// DDS DEADLINE and LIVELINESS through the middleware (QosProfile::deadline, liveliness,
// liveliness_lease; SubscriptionEvents): the events reach the subscription's executor
// thread like data, and mismatched QoS does not match. Two Contexts in one process, so
// samples and liveliness go through DDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::LivelinessChangedStatus;
using omni::core::MessageInfo;
using omni::core::QosProfile;
using omni::core::SubscriptionEvents;
using omni::test::Sample;
using Msg = omni_msgs::msg::StateEstimate;

TEST(QosEvents, DeadlineMissedArrivesOnTheExecutorThreadOnlyAfterSamplesStop) {
  Context a(omni::test::test_options("deadline_a"));
  Context b(omni::test::test_options("deadline_b"));
  const std::string topic = omni::test::unique_topic("deadline");
  const QosProfile qos = omni::core::realtime_qos(200ms);
  std::vector<std::chrono::steady_clock::time_point> misses;
  std::vector<std::thread::id> threads;
  uint64_t last_total = 0;
  size_t received = 0;
  SubscriptionEvents events;
  events.deadline_missed = [&](const omni::core::DeadlineMissedStatus& st) {
    misses.push_back(std::chrono::steady_clock::now());
    threads.push_back(std::this_thread::get_id());
    last_total = st.total_count;
    EXPECT_NE(st.last_sample_steady_ns, 0);
  };
  auto sub = b.create_subscription<Msg>(topic, [&](const Msg&, const MessageInfo&) { ++received; }, qos, events);
  auto pub = a.create_publisher<Msg>(topic, qos);
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));  // both sides: a volatile reader drops what came before it matched
  // 40 samples 10 ms apart: never 200 ms without one.
  std::atomic<bool> writing{true};
  std::chrono::steady_clock::time_point stopped;
  std::chrono::steady_clock::duration longest_gap{};  // between two publishes (a starved writer misses for real)
  std::thread writer([&] {
    auto last = std::chrono::steady_clock::now();
    for (uint64_t i = 0; i < 40; ++i) {
      const auto now = std::chrono::steady_clock::now();
      if (i > 0) longest_gap = std::max(longest_gap, now - last);
      last = now;
      pub->publish(Sample<Msg>::make(i));
      std::this_thread::sleep_for(10ms);
    }
    stopped = std::chrono::steady_clock::now();
    writing = false;
  });
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return !writing && !misses.empty(); }, 5s));
  writer.join();
  EXPECT_EQ(received, 40u);
  ASSERT_FALSE(misses.empty());
  if (longest_gap < 150ms) {  // else the writer itself was descheduled past the deadline (seen under TSan)
    EXPECT_GE(misses.front(), stopped) << "deadline reported while samples were still coming";
  }
  EXPECT_EQ(threads.front(), std::this_thread::get_id()) << "not dispatched on the executor thread";
  EXPECT_EQ(last_total, misses.size());
  EXPECT_EQ(sub->deadline_misses(), misses.size());
  // It keeps being reported, once per deadline, while nothing comes.
  omni::test::spin_for(b, 500ms);
  EXPECT_GE(misses.size(), 2u);
}

TEST(QosEvents, LivelinessIsLostWhenAManualWriterStopsAndComesBackWhenItWrites) {
  Context a(omni::test::test_options("liveliness_a"));
  Context b(omni::test::test_options("liveliness_b"));
  const std::string topic = omni::test::unique_topic("liveliness");
  QosProfile writer_qos = omni::core::control_path_qos();
  writer_qos.liveliness = QosProfile::Liveliness::ManualByTopic;  // only writes assert it
  writer_qos.liveliness_lease = 200ms;
  QosProfile reader_qos = omni::core::control_path_qos();
  reader_qos.liveliness_lease = 200ms;
  std::vector<LivelinessChangedStatus> changes;
  std::vector<std::thread::id> threads;
  SubscriptionEvents events;
  events.liveliness_changed = [&](const LivelinessChangedStatus& st) {
    changes.push_back(st);
    threads.push_back(std::this_thread::get_id());
  };
  auto sub = b.create_subscription<Msg>(topic, [](const Msg&, const MessageInfo&) {}, reader_qos, events);
  auto pub = a.create_publisher<Msg>(topic, writer_qos);
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));  // both sides: a volatile reader drops what came before it matched
  pub->publish(Sample<Msg>::make(0));
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return !changes.empty() && changes.back().alive_count == 1; }));
  EXPECT_EQ(threads.back(), std::this_thread::get_id());
  // No write for longer than the lease: not alive (still matched).
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return changes.back().not_alive_count == 1; }, 3s));
  EXPECT_EQ(changes.back().alive_count, 0);
  EXPECT_EQ(changes.back().not_alive_count_change, 1);
  EXPECT_EQ(sub->matched_publishers(), 1u);
  // A write asserts it again.
  pub->publish(Sample<Msg>::make(1));
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return changes.back().alive_count == 1; }, 3s));
  EXPECT_EQ(changes.back().not_alive_count, 0);
  // A writer deleted while alive leaves: alive count down, nothing "not alive".
  pub.reset();
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return changes.back().alive_count == 0; }, 3s));
  EXPECT_EQ(changes.back().alive_count_change, -1);
  EXPECT_EQ(changes.back().not_alive_count, 0);
}

TEST(QosEvents, AutomaticLivelinessStaysWhileTheParticipantLivesWithoutWrites) {
  Context a(omni::test::test_options("automatic_a"));
  Context b(omni::test::test_options("automatic_b"));
  const std::string topic = omni::test::unique_topic("automatic");
  const QosProfile qos = omni::core::realtime_qos(0ms, 400ms);  // AUTOMATIC, as the wheel_command writer (lease 0.1 s there)
  std::vector<LivelinessChangedStatus> changes;
  SubscriptionEvents events;
  events.liveliness_changed = [&](const LivelinessChangedStatus& st) { changes.push_back(st); };
  auto sub = b.create_subscription<Msg>(topic, [](const Msg&, const MessageInfo&) {}, qos, events);
  auto pub = a.create_publisher<Msg>(topic, qos);
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));  // both sides: a volatile reader drops what came before it matched
  pub->publish(Sample<Msg>::make(0));
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return !changes.empty() && changes.back().alive_count == 1; }));
  // 2 s (five leases) without a write: Fast DDS asserts it for the writer every lease / 4.
  omni::test::spin_for(b, 2000ms);
  for (const auto& c : changes) EXPECT_EQ(c.not_alive_count, 0) << "lost liveliness without a write";
}

TEST(QosEvents, AReaderRequestingADeadlineDoesNotMatchAWriterOfferingNone) {
  Context a(omni::test::test_options("mismatch_a"));
  Context b(omni::test::test_options("mismatch_b"));
  const std::string topic = omni::test::unique_topic("mismatch");
  auto sub = b.create_subscription<Msg>(topic, [](const Msg&, const MessageInfo&) {}, omni::core::realtime_qos(100ms));
  auto pub = a.create_publisher<Msg>(topic, omni::core::control_path_qos());
  EXPECT_FALSE(sub->wait_for_publishers(1, 1s));
  // ... nor a reader with a liveliness lease a writer with an infinite one.
  QosProfile lease = omni::core::control_path_qos();
  lease.liveliness_lease = 100ms;
  const std::string topic2 = omni::test::unique_topic("mismatch_lease");
  auto sub2 = b.create_subscription<Msg>(topic2, [](const Msg&, const MessageInfo&) {}, lease);
  auto pub2 = a.create_publisher<Msg>(topic2, omni::core::control_path_qos());
  EXPECT_FALSE(sub2->wait_for_publishers(1, 1s));
  // Offering what is requested matches.
  auto pub3 = a.create_publisher<Msg>(topic2, lease);
  EXPECT_TRUE(sub2->wait_for_publishers(1, 5s));
}

TEST(QosEvents, BadQosIsRefused) {
  Context a(omni::test::test_options("badqos"));
  QosProfile q = omni::core::control_path_qos();
  q.deadline = -1ms;
  EXPECT_THROW(a.create_publisher<Msg>(omni::test::unique_topic("bad1"), q), std::invalid_argument);
  q = omni::core::control_path_qos();
  q.liveliness_lease = 10us;
  EXPECT_THROW(a.create_subscription<Msg>(omni::test::unique_topic("bad2"), [](const Msg&, const MessageInfo&) {}, q),
               std::invalid_argument);
}
