// Two Contexts (two DomainParticipants) in one process: each is "remote" to
// the other, so samples go through DDS and CDR serialisation.
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni::core::QosProfile;
using omni::test::Sample;

template <class T>
class RemotePubSub : public ::testing::Test {};

using AllTypes = ::testing::Types<omni_msgs::msg::Reference, omni_msgs::msg::MeasuredPose,
                                  omni_msgs::msg::StateEstimate, omni_msgs::msg::WheelCommand,
                                  omni_msgs::msg::ControllerStatus, omni_msgs::msg::GroundTruth,
                                  rosgraph_msgs::msg::Clock, builtin_interfaces::msg::Time>;
TYPED_TEST_SUITE(RemotePubSub, AllTypes);

TYPED_TEST(RemotePubSub, EveryFieldArrivesBitExact) {
  using T = TypeParam;
  Context a(omni::test::test_options("remote_a"));
  Context b(omni::test::test_options("remote_b"));
  const std::string topic = omni::test::unique_topic("every_type");

  std::vector<T> got;
  std::vector<MessageInfo> infos;
  auto sub = b.create_subscription<T>(topic, [&](const T& m, const MessageInfo& i) {
    got.push_back(m);
    infos.push_back(i);
  });
  auto pub = a.create_publisher<T>(topic);
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));
  EXPECT_EQ(pub->matched_subscriptions(), 1u);
  EXPECT_EQ(sub->matched_publishers(), 1u);

  EXPECT_TRUE(pub->loans_samples()) << "every wire type is plain and must use the loan path";
  const uint64_t serialized_before = omni::core::debug::serialize_calls();
  const uint64_t loaned_before = omni::core::debug::loaned_writes();
  constexpr uint64_t kCount = 6;  // covers every tricky_double pattern on each field
  for (uint64_t i = 0; i < kCount; ++i) pub->publish(Sample<T>::make(i));
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return got.size() >= kCount; }));
  omni::test::spin_for(b, 100ms);

  ASSERT_EQ(got.size(), kCount);
  EXPECT_EQ(sub->received(), kCount);
  EXPECT_EQ(pub->published(), kCount);
  // A real DDS hop: one write per sample, from a loaned sample (plain type:
  // the memory layout is the CDR encoding), so no serialisation at all.
  EXPECT_EQ(omni::core::debug::loaned_writes() - loaned_before, kCount);
  EXPECT_EQ(pub->loaned(), kCount);
  EXPECT_EQ(omni::core::debug::serialize_calls() - serialized_before, 0u);
  for (uint64_t i = 0; i < kCount; ++i) {
    SCOPED_TRACE("sample " + std::to_string(i));
    Sample<T>::expect_eq(got[i], Sample<T>::make(i));
    EXPECT_FALSE(infos[i].intra_process);
    EXPECT_NE(infos[i].publisher_id, 0u);
    EXPECT_EQ(infos[i].publisher_id, infos[0].publisher_id);
    EXPECT_GT(infos[i].source_timestamp_ns, 0);
    EXPECT_GE(infos[i].reception_timestamp_ns, infos[i].source_timestamp_ns);
  }
}

// How `ros2 topic echo` subscribes (BEST_EFFORT) to our RELIABLE writers.
TEST(RemoteQos, ReliableWriterMatchesBestEffortReader) {
  Context a(omni::test::test_options("qos_a"));
  Context b(omni::test::test_options("qos_b"));
  const std::string topic = omni::test::unique_topic("reliable_to_best_effort");
  std::set<uint64_t> seen;
  auto sub = b.create_subscription<omni_msgs::msg::Reference>(
      topic, [&](const omni_msgs::msg::Reference& m, const MessageInfo&) { seen.insert(m.seq()); },
      omni::core::sensor_qos());
  auto pub = a.create_publisher<omni_msgs::msg::Reference>(topic, omni::core::control_path_qos());
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));
  // Best effort gives no delivery guarantee; on loopback keep publishing
  // until something arrives rather than asserting a count.
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  for (uint64_t i = 0; seen.empty() && std::chrono::steady_clock::now() < deadline; ++i) {
    pub->publish(Sample<omni_msgs::msg::Reference>::make(i));
    b.spin_once(10ms);
  }
  EXPECT_FALSE(seen.empty());
}

// The converse is incompatible in DDS (a reader asking for more than the
// writer offers); check that our QoS mapping really sets the kinds, and
// that a compatible reader on the same topic then does match.
TEST(RemoteQos, BestEffortWriterDoesNotMatchReliableReader) {
  Context a(omni::test::test_options("qos_c"));
  Context b(omni::test::test_options("qos_d"));
  const std::string topic = omni::test::unique_topic("best_effort_to_reliable");
  auto noop = [](const omni_msgs::msg::Reference&, const MessageInfo&) {};
  auto reliable_sub = b.create_subscription<omni_msgs::msg::Reference>(topic, noop, omni::core::control_path_qos());
  auto pub = a.create_publisher<omni_msgs::msg::Reference>(topic, omni::core::sensor_qos());
  // Positive control first: once this best-effort reader matched, discovery
  // between the two participants has certainly completed.
  auto be_sub = b.create_subscription<omni_msgs::msg::Reference>(topic + "_be", noop, omni::core::sensor_qos());
  auto be_pub = a.create_publisher<omni_msgs::msg::Reference>(topic + "_be", omni::core::sensor_qos());
  ASSERT_TRUE(be_pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(be_sub->wait_for_publishers(1, 5s));
  // Endpoint discovery of the first topic went out before the second one.
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(pub->matched_subscriptions(), 0u);
  EXPECT_EQ(reliable_sub->matched_publishers(), 0u);
}

TEST(RemoteQos, TransientLocalReaderGetsHistoryPublishedBeforeItJoined) {
  QosProfile latched = omni::core::control_path_qos();
  latched.durability = QosProfile::Durability::TransientLocal;
  latched.depth = 5;
  Context a(omni::test::test_options("latched_a"));
  const std::string topic = omni::test::unique_topic("latched");
  auto pub = a.create_publisher<omni_msgs::msg::Reference>(topic, latched);
  for (uint64_t i = 0; i < 8; ++i) pub->publish(Sample<omni_msgs::msg::Reference>::make(i));

  Context b(omni::test::test_options("latched_b"));
  std::vector<uint64_t> seqs;
  auto sub = b.create_subscription<omni_msgs::msg::Reference>(
      topic, [&](const omni_msgs::msg::Reference& m, const MessageInfo&) { seqs.push_back(m.seq()); }, latched);
  ASSERT_TRUE(omni::test::spin_until(b, [&] { return seqs.size() >= 5; }));
  omni::test::spin_for(b, 100ms);
  EXPECT_EQ(seqs, (std::vector<uint64_t>{3, 4, 5, 6, 7}));  // KEEP_LAST 5 of 0..7
}

TEST(ContextApi, OneTypePerTopic) {
  Context a(omni::test::test_options("types"));
  const std::string topic = omni::test::unique_topic("typed");
  auto pub = a.create_publisher<omni_msgs::msg::Reference>(topic);
  EXPECT_THROW(a.create_publisher<omni_msgs::msg::WheelCommand>(topic), std::invalid_argument);
  EXPECT_THROW(a.create_subscription<omni_msgs::msg::WheelCommand>(
                   topic, [](const omni_msgs::msg::WheelCommand&, const MessageInfo&) {}),
               std::invalid_argument);
  // Same type on the same topic is fine (shares the DDS Topic).
  EXPECT_NO_THROW(a.create_publisher<omni_msgs::msg::Reference>(topic));
}

TEST(ContextApi, EndpointsOutlivingTheContextAreInert) {
  std::shared_ptr<omni::core::Publisher<omni_msgs::msg::Reference>> pub;
  std::shared_ptr<omni::core::Subscription<omni_msgs::msg::Reference>> sub;
  {
    Context a(omni::test::test_options("outlive"));
    const std::string topic = omni::test::unique_topic("outlive");
    pub = a.create_publisher<omni_msgs::msg::Reference>(topic);
    sub = a.create_subscription<omni_msgs::msg::Reference>(
        topic, [](const omni_msgs::msg::Reference&, const MessageInfo&) { FAIL() << "no delivery after teardown"; });
    pub->publish(Sample<omni_msgs::msg::Reference>::make(0));  // queued, never run
  }
  pub->publish(Sample<omni_msgs::msg::Reference>::make(1));
  EXPECT_EQ(pub->published(), 1u);  // the post-teardown publish was a no-op
  EXPECT_EQ(sub->received(), 0u);
}
