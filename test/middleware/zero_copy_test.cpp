// Zero copy (DESIGN.md "Zero copy"): between processes every control-path
// topic is written from a loaned sample (plain types, DataWriter::loan_sample),
// and inside one Context the hop to a co-located subscription never
// serialises while a subscriber in another process still gets every sample.
//
// The suite runs once per Fast DDS profile (CMakeLists.txt): the default
// loopback profile (SHM transport), fastdds_datasharing.xml (data sharing) and
// fastdds_udp_loopback.xml (UDP only); the loan path is the same in all three.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <map>
#include <set>
#include <vector>

#include "child_process.hpp"
#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni::test::Sample;

namespace {

std::map<std::string, omni::core::debug::TopicWriteCounters> counters_by_topic() {
  std::map<std::string, omni::core::debug::TopicWriteCounters> m;
  for (auto& c : omni::core::debug::topic_write_counters()) m[c.topic] = c;
  return m;
}

template <class T>
struct Ros;
#define OMNI_TEST_ROS_NAME(pkg, Type) \
  template <>                         \
  struct Ros<pkg::msg::Type> {        \
    static constexpr const char* name = #pkg "/msg/" #Type; \
  };
OMNI_CORE_MESSAGE_TYPES(OMNI_TEST_ROS_NAME)
#undef OMNI_TEST_ROS_NAME

}  // namespace

template <class T>
class LoanedWire : public ::testing::Test {};
using AllTypes = ::testing::Types<omni_msgs::msg::Reference, omni_msgs::msg::MeasuredPose,
                                  omni_msgs::msg::StateEstimate, omni_msgs::msg::WheelCommand,
                                  omni_msgs::msg::ControllerStatus, omni_msgs::msg::GroundTruth,
                                  rosgraph_msgs::msg::Clock, builtin_interfaces::msg::Time>;
TYPED_TEST_SUITE(LoanedWire, AllTypes);

// What a loaned write puts on the wire is byte for byte the CDR encoding the
// generated serialize() produces (the proof that declaring the type plain is
// right), followed by zero padding up to the type's bound. A raw reader in a
// third participant sees the bytes as they arrive.
TYPED_TEST(LoanedWire, BytesEqualTheGeneratedCdrEncoding) {
  using T = TypeParam;
  Context a(omni::test::test_options("loan_wire_a"));
  Context c(omni::test::test_options("loan_wire_c"));
  const std::string topic = omni::test::unique_topic("loan_wire");
  std::vector<std::vector<uint8_t>> got;
  std::mutex got_mutex;
  auto raw = c.create_raw_subscription(topic, Ros<T>::name, [&](const std::vector<uint8_t>& cdr, const MessageInfo&) {
    std::lock_guard<std::mutex> lk(got_mutex);
    got.push_back(cdr);
  });
  auto pub = a.create_publisher<T>(topic);
  ASSERT_TRUE(pub->loans_samples());
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  ASSERT_TRUE(raw->wait_for_publishers(1, 5s));
  constexpr uint64_t kCount = 6;
  for (uint64_t i = 0; i < kCount; ++i) pub->publish(Sample<T>::make(i));
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  for (;;) {
    {
      std::lock_guard<std::mutex> lk(got_mutex);
      if (got.size() >= kCount || std::chrono::steady_clock::now() > deadline) break;
    }
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(pub->loaned(), kCount);
  std::lock_guard<std::mutex> lk(got_mutex);
  ASSERT_EQ(got.size(), kCount);
  const omni::core::WireType* wire = omni::core::find_wire_type(Ros<T>::name);
  ASSERT_NE(wire, nullptr);
  for (uint64_t i = 0; i < kCount; ++i) {
    SCOPED_TRACE("sample " + std::to_string(i));
    const std::vector<uint8_t> cdr = omni::core::to_cdr(Sample<T>::make(i));
    ASSERT_GE(got[i].size(), cdr.size());
    EXPECT_LE(got[i].size(), wire->max_cdr_size);
    EXPECT_EQ(std::vector<uint8_t>(got[i].begin(), got[i].begin() + static_cast<long>(cdr.size())), cdr);
    for (size_t b = cdr.size(); b < got[i].size(); ++b) EXPECT_EQ(got[i][b], 0u) << "trailing byte " << b;
    // And it decodes to the published message.
    Sample<T>::expect_eq(omni::core::from_cdr<T>(got[i].data(), got[i].size()), Sample<T>::make(i));
  }
}

// The co-located hop inside one Context does not serialise, while a monitor in
// another process receives every sample: topic A has two local subscriptions
// and the child's reader, topic B local subscriptions only.
//  * both local subscriptions of A get every sample intra-process (no DDS round
//    trip: each local subscription holds its own copy of the message in its ring of
//    pending samples, which allocates nothing per message: test/alloc);
//  * A is written to DDS exactly once per sample, from a loan, and B never;
//  * no TopicDataType::serialize or deserialize call happens in this process.
TEST(ZeroCopy, LocalHopDoesNotSerialiseWhileOtherProcessGetsEverySample) {
  using omni_msgs::msg::Reference;
  Context ctx(omni::test::test_options("zc_local"));
  const std::string topic_a = omni::test::unique_topic("zc_with_remote");
  const std::string topic_b = omni::test::unique_topic("zc_local_only");
  constexpr int kCount = 300;
  std::vector<uint64_t> seq_a1, seq_a2, seq_b;
  bool all_intra = true;
  auto a1 = ctx.create_subscription<Reference>(topic_a, [&](const Reference& m, const MessageInfo& i) {
    seq_a1.push_back(m.seq());
    all_intra &= i.intra_process;
  });
  auto a2 = ctx.create_subscription<Reference>(topic_a, [&](const Reference& m, const MessageInfo& i) {
    seq_a2.push_back(m.seq());
    all_intra &= i.intra_process;
  });
  auto b1 = ctx.create_subscription<Reference>(topic_b, [&](const Reference& m, const MessageInfo& i) {
    seq_b.push_back(m.seq());
    all_intra &= i.intra_process;
  });
  auto pub_a = ctx.create_publisher<Reference>(topic_a);
  auto pub_b = ctx.create_publisher<Reference>(topic_b);

  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "sub", topic_a, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("ready"));
  ASSERT_TRUE(pub_a->wait_for_subscriptions(3, 5s));  // two local + the child's reader

  const auto before = counters_by_topic();
  const uint64_t ser = omni::core::debug::serialize_calls();
  const uint64_t deser = omni::core::debug::deserialize_calls();
  const uint64_t loaned = omni::core::debug::loaned_writes();
  for (int i = 0; i < kCount; ++i) {
    Reference m;
    omni::test::fill_header(m.stamp(), m.seq(), static_cast<uint64_t>(i));
    m.t(static_cast<double>(i) * 0.0025);  // what mw_peer checks
    pub_a->publish(m);
    pub_b->publish(m);
    // Deliver as we go (like a component graph).
    while (ctx.spin_once(0ms)) {
    }
  }
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] {
    return seq_a1.size() >= kCount && seq_a2.size() >= kCount && seq_b.size() >= kCount;
  }));
  if (!omni::test::data_sharing_profile()) {
    EXPECT_TRUE(pub_a->wait_for_acknowledgments(10s));
  }
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("ok " + std::to_string(kCount)));
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  omni::test::spin_for(ctx, 100ms);

  ASSERT_EQ(seq_a1.size(), static_cast<size_t>(kCount));
  ASSERT_EQ(seq_a2.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    ASSERT_EQ(seq_a1[static_cast<size_t>(i)], static_cast<uint64_t>(i));
    ASSERT_EQ(seq_a2[static_cast<size_t>(i)], static_cast<uint64_t>(i));
    ASSERT_EQ(seq_b[static_cast<size_t>(i)], static_cast<uint64_t>(i));
  }
  EXPECT_TRUE(all_intra);
  EXPECT_EQ(omni::core::debug::serialize_calls(), ser);
  EXPECT_EQ(omni::core::debug::deserialize_calls(), deser);
  EXPECT_EQ(omni::core::debug::loaned_writes() - loaned, static_cast<uint64_t>(kCount));  // A only, once each
  EXPECT_EQ(pub_a->loaned(), static_cast<uint64_t>(kCount));
  EXPECT_EQ(pub_b->loaned(), 0u);
  const auto after = counters_by_topic();
  const auto delta = [&](const std::string& t, uint64_t omni::core::debug::TopicWriteCounters::*f) {
    const uint64_t b = before.count(t) ? before.at(t).*f : 0;
    return after.at(t).*f - b;
  };
  using C = omni::core::debug::TopicWriteCounters;
  EXPECT_EQ(delta(topic_a, &C::published), static_cast<uint64_t>(kCount));
  EXPECT_EQ(delta(topic_a, &C::dds_loaned), static_cast<uint64_t>(kCount));
  EXPECT_EQ(delta(topic_a, &C::dds_serialized), 0u);
  EXPECT_EQ(delta(topic_a, &C::intra_only), 0u);
  EXPECT_EQ(delta(topic_b, &C::published), static_cast<uint64_t>(kCount));
  EXPECT_EQ(delta(topic_b, &C::intra_only), static_cast<uint64_t>(kCount));
  EXPECT_EQ(delta(topic_b, &C::dds_loaned), 0u);
  EXPECT_EQ(delta(topic_b, &C::dds_serialized), 0u);
}

// Every control-path topic, written by another process, arrives complete and
// in order, and the writer took the loan path for every sample of each topic.
TEST(ZeroCopy, EveryControlPathTopicBetweenProcessesUsesLoanedSamples) {
  Context ctx(omni::test::test_options("zc_all"));
  const std::string prefix = omni::test::unique_topic("zc_all");
  constexpr uint64_t kCount = 200;
  std::map<std::string, std::vector<uint64_t>> seqs;
  std::vector<std::shared_ptr<void>> subs;
  std::vector<std::function<size_t()>> matched;
  auto add = [&](auto tag, const std::string& name) {
    using T = decltype(tag);
    const std::string topic = prefix + "/" + name;
    seqs[topic];
    auto sub = ctx.create_subscription<T>(topic, [&seqs, topic](const T& m, const MessageInfo& i) {
      EXPECT_FALSE(i.intra_process);
      if constexpr (std::is_same_v<T, rosgraph_msgs::msg::Clock>) {
        seqs[topic].push_back(m.clock().nanosec());
      } else {
        seqs[topic].push_back(m.seq());
      }
    });
    matched.push_back([s = sub.get()] { return s->matched_publishers(); });
    subs.push_back(sub);
  };
  add(omni_msgs::msg::Reference{}, "reference");
  add(omni_msgs::msg::MeasuredPose{}, "measured_pose");
  add(omni_msgs::msg::StateEstimate{}, "state_estimate");
  add(omni_msgs::msg::WheelCommand{}, "wheel_command");
  add(omni_msgs::msg::ControllerStatus{}, "controller_status");
  add(omni_msgs::msg::GroundTruth{}, "ground_truth");
  add(rosgraph_msgs::msg::Clock{}, "clock");

  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub-all", prefix, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("matched"));
  // Both directions matched before the child publishes (VOLATILE readers).
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] {
    for (auto& m : matched)
      if (m() < 1) return false;
    return true;
  }));
  ASSERT_TRUE(peer.write_line("go"));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] {
    for (auto& [t, v] : seqs)
      if (v.size() < kCount) return false;
    return true;
  }, 10s));
  ASSERT_TRUE(peer.write_line("received"));
  std::map<std::string, uint64_t> loaned;
  for (size_t i = 0; i < seqs.size(); ++i) {
    auto line = peer.read_line(10s);
    ASSERT_TRUE(line.has_value());
    char topic[512];
    unsigned long long n = 0;
    ASSERT_EQ(std::sscanf(line->c_str(), "loaned %511s %llu", topic, &n), 2) << *line;
    loaned[topic] = n;
  }
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("published " + std::to_string(kCount)));
  const auto acked = peer.read_line(10s);
  // Over the SHM and UDP transports every reliable sample is acknowledged. With
  // data sharing, Fast DDS 2.9.1 can lose a data-sharing reader's
  // acknowledgment for good (docs/design.md, "Zero copy and intra-process delivery"): not asserted.
  if (!omni::test::data_sharing_profile()) {
    EXPECT_EQ(acked, std::optional<std::string>("acked 1"));
  }
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  omni::test::spin_for(ctx, 100ms);
  for (auto& [topic, v] : seqs) {
    SCOPED_TRACE(topic);
    ASSERT_EQ(v.size(), kCount);
    for (uint64_t i = 0; i < kCount; ++i) ASSERT_EQ(v[i], i) << "gap or reorder";
    EXPECT_EQ(loaned[topic], kCount) << "the writer did not take the loan path for every sample";
  }
}
