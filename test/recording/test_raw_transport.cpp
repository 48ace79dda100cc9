// Raw (CDR) endpoints of the middleware, as the recorder and the replayer use them:
// a raw reader gets exactly the bytes a typed writer put on the wire, a raw writer's
// bytes arrive as the typed message, and misuse fails loudly.
#include <gtest/gtest.h>
#include <unistd.h>

#include "../support/domain.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "omni/core/transport.hpp"

namespace core = omni::core;
using namespace std::chrono_literals;

namespace {

core::ContextOptions options(const std::string& name) {
  core::ContextOptions o;
  o.domain_id = omni::test::claim_domain();  // own domain: no cross-talk with other runs
  o.participant_name = name;
  const char* env = std::getenv("OMNI_FASTDDS_PROFILE");
  if (env == nullptr || *env == '\0') throw std::runtime_error("OMNI_FASTDDS_PROFILE must be set (loopback)");
  o.profile_file = env;
  return o;
}
std::string topic(const std::string& base) { return "rt/omni_raw_test_" + std::to_string(::getpid()) + "/" + base; }

omni_msgs::msg::WheelCommand command(uint64_t k) {
  omni_msgs::msg::WheelCommand c;
  c.stamp().sec(static_cast<int32_t>(k));
  c.stamp().nanosec(123u);
  c.seq(k);
  c.torque({0.1 * k, -0.0, 1.0 / 3.0});
  c.wheel_speed_rpm({-3600.0, 1e-300, static_cast<double>(k)});
  c.mode(static_cast<uint8_t>(k % 2));
  return c;
}

TEST(RawTransport, WireTypesKnowEveryMessageType) {
  const auto* w = core::find_wire_type("omni_msgs/msg/Reference");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->dds_name, "omni_msgs::msg::dds_::Reference_");
  EXPECT_GE(w->max_cdr_size, 4u + 8u + 8u + 8u + 9u * 8u);  // header, stamp, seq, t, q, q_dot, q_ddot
  ASSERT_NE(core::find_wire_type("rosgraph_msgs/msg/Clock"), nullptr);
  EXPECT_EQ(core::find_wire_type("omni_msgs/msg/Nope"), nullptr);
}

TEST(RawTransport, CdrRoundTripAndMalformedInput) {
  const auto msg = command(7);
  const auto cdr = core::to_cdr(msg);
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[0], 0x00);  // encapsulation header: plain CDR, little endian
  EXPECT_EQ(cdr[1], 0x01);
  EXPECT_EQ(core::from_cdr<omni_msgs::msg::WheelCommand>(cdr.data(), cdr.size()), msg);
  EXPECT_THROW(core::from_cdr<omni_msgs::msg::WheelCommand>(cdr.data(), cdr.size() / 2), std::runtime_error);
  EXPECT_THROW(core::from_cdr<omni_msgs::msg::WheelCommand>(cdr.data(), 2), std::runtime_error);
}

TEST(RawTransport, TypedWriterToRawReaderAndRawWriterToTypedReader) {
  core::Context graph(options("raw_test_graph"));
  core::ContextOptions ro = options("raw_test_recorder");
  ro.intra_process = false;
  core::Context recorder(ro);

  // typed -> raw
  std::mutex m;
  std::vector<std::vector<uint8_t>> got;
  std::vector<core::MessageInfo> infos;
  auto raw_sub = recorder.create_raw_subscription(
      topic("cmd"), "omni_msgs/msg/WheelCommand", [&](const std::vector<uint8_t>& cdr, const core::MessageInfo& i) {
        std::lock_guard<std::mutex> lk(m);
        got.push_back(cdr);
        infos.push_back(i);
      });
  auto typed_pub = graph.create_publisher<omni_msgs::msg::WheelCommand>(topic("cmd"));
  ASSERT_TRUE(typed_pub->wait_for_subscriptions(1, 10s));
  ASSERT_TRUE(raw_sub->wait_for_publishers(1, 10s));
  constexpr int kCount = 200;
  for (int k = 0; k < kCount; ++k) typed_pub->publish(command(k));
  ASSERT_TRUE(typed_pub->wait_for_acknowledgments(10s));
  raw_sub->drain();
  {
    std::lock_guard<std::mutex> lk(m);
    ASSERT_EQ(got.size(), static_cast<size_t>(kCount));
    for (int k = 0; k < kCount; ++k) {
      // The wire sample is our serialisation, possibly followed by up to 3 zero bytes of
      // padding to a 4-byte boundary (the writer's payload length); it decodes the same.
      const auto expected = core::to_cdr(command(k));
      ASSERT_GE(got[k].size(), expected.size()) << "sample " << k;
      ASSERT_LE(got[k].size(), (expected.size() + 3) / 4 * 4) << "sample " << k;
      for (size_t b = 0; b < got[k].size(); ++b)
        ASSERT_EQ(got[k][b], b < expected.size() ? expected[b] : 0) << "sample " << k << " byte " << b;
      EXPECT_EQ(core::from_cdr<omni_msgs::msg::WheelCommand>(got[k].data(), got[k].size()), command(k));
      EXPECT_GT(infos[k].source_timestamp_ns, 0);
      EXPECT_GE(infos[k].reception_timestamp_ns, infos[k].source_timestamp_ns - 1000000000LL);
    }
  }
  EXPECT_EQ(raw_sub->received(), static_cast<uint64_t>(kCount));

  // raw -> typed
  std::vector<omni_msgs::msg::WheelCommand> typed;
  auto typed_sub = graph.create_subscription<omni_msgs::msg::WheelCommand>(
      topic("replay"), [&](const omni_msgs::msg::WheelCommand& c, const core::MessageInfo&) { typed.push_back(c); });
  auto raw_pub = recorder.create_raw_publisher(topic("replay"), "omni_msgs/msg/WheelCommand");
  ASSERT_TRUE(raw_pub->wait_for_subscriptions(1, 10s));
  ASSERT_TRUE(typed_sub->wait_for_publishers(1, 10s));
  for (int k = 0; k < kCount; ++k) {
    const auto cdr = core::to_cdr(command(k));
    raw_pub->publish(cdr.data(), cdr.size());
  }
  ASSERT_TRUE(raw_pub->wait_for_acknowledgments(10s));
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (typed.size() < static_cast<size_t>(kCount) && std::chrono::steady_clock::now() < deadline)
    graph.spin_once(50ms);
  ASSERT_EQ(typed.size(), static_cast<size_t>(kCount));
  for (int k = 0; k < kCount; ++k) EXPECT_EQ(typed[k], command(k)) << "sample " << k;
  EXPECT_EQ(raw_pub->published(), static_cast<uint64_t>(kCount));
}

TEST(RawTransport, MisuseFailsLoudly) {
  core::Context ctx(options("raw_test_misuse"));
  EXPECT_THROW(ctx.create_raw_publisher(topic("x"), "omni_msgs/msg/Nope"), std::invalid_argument);
  auto pub = ctx.create_raw_publisher(topic("x"), "omni_msgs/msg/WheelCommand");
  std::vector<uint8_t> huge(core::find_wire_type("omni_msgs/msg/WheelCommand")->max_cdr_size + 1, 0);
  EXPECT_THROW(pub->publish(huge.data(), huge.size()), std::invalid_argument);
  EXPECT_THROW(pub->publish(huge.data(), 3), std::invalid_argument);
  // One TopicDataType per type name per participant: raw and typed cannot share it.
  EXPECT_THROW(ctx.create_publisher<omni_msgs::msg::WheelCommand>(topic("y")), std::invalid_argument);
  auto typed = ctx.create_publisher<omni_msgs::msg::Reference>(topic("z"));
  EXPECT_THROW(ctx.create_raw_subscription(
                   topic("z2"), "omni_msgs/msg/Reference", [](const std::vector<uint8_t>&, const core::MessageInfo&) {}),
               std::invalid_argument);
}

}  // namespace

// A raw subscription destroyed while samples pour in returns (omni record closes its
// readers this way on SIGTERM). Fast DDS calls on_data_available with the reader's mutex
// held, and deleting the reader takes it: holding the subscription's own take lock across
// the deletion deadlocked the two threads whenever a sample arrived during the close.
TEST(RawTransport, SubscriptionDestroyedWhileSamplesArriveReturns) {
  core::Context graph(options("raw_close_graph"));
  core::ContextOptions ro = options("raw_close_recorder");
  ro.intra_process = false;
  core::Context recorder(ro);
  auto typed_pub = graph.create_publisher<omni_msgs::msg::WheelCommand>(topic("close"));
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    for (uint64_t k = 0; !stop; ++k) {
      typed_pub->publish(command(k));
      std::this_thread::sleep_for(20us);
    }
  });
  std::atomic<int> rounds{0};
  std::atomic<long> received{0};
  std::thread closer([&] {
    for (int i = 0; i < 60; ++i) {
      auto sub = recorder.create_raw_subscription(topic("close"), "omni_msgs/msg/WheelCommand",
                                                  [&](const std::vector<uint8_t>&, const core::MessageInfo&) { ++received; });
      const auto until = std::chrono::steady_clock::now() + 2s;
      while (sub->received() < 20 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(1ms);
      sub->drain();
      sub.reset();  // while samples keep arriving
      ++rounds;
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (rounds < 60 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  if (rounds < 60) {
    std::fprintf(stderr, "raw subscription close hung in round %d of 60\n", rounds.load());
    std::_Exit(1);  // the hung threads cannot be joined
  }
  stop = true;
  publisher.join();
  closer.join();
  EXPECT_GT(received.load(), 60 * 20 - 1);
  std::printf("60 raw subscriptions closed under a stream of samples; %ld received\n", received.load());
}
