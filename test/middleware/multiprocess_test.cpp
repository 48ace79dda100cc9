// Real processes: mw_peer (a child) and this test talk over loopback DDS.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni_msgs::msg::Reference;

namespace {
constexpr int kCount = 500;
}

TEST(MultiProcess, ChildPublishesParentReceivesAllInOrder) {
  Context ctx(omni::test::test_options("mp_sub"));
  const std::string topic = omni::test::unique_topic("child_to_parent");
  std::vector<uint64_t> seqs;
  bool flagged_intra = false;
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& m, const MessageInfo& i) {
    seqs.push_back(m.seq());
    flagged_intra |= i.intra_process;
  });
  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub", topic, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("matched"));
  // Both directions of the match must be complete before the child
  // publishes, or a VOLATILE reader may legitimately miss the first samples.
  ASSERT_TRUE(sub->wait_for_publishers(1, 5s));
  ASSERT_TRUE(peer.write_line("go"));
  ASSERT_TRUE(omni::test::spin_until(ctx, [&] { return seqs.size() >= kCount; }, 10s))
      << "received " << seqs.size();
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("published " + std::to_string(kCount)));
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  omni::test::spin_for(ctx, 100ms);
  ASSERT_EQ(seqs.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) ASSERT_EQ(seqs[static_cast<size_t>(i)], static_cast<uint64_t>(i)) << "gap or reorder";
  EXPECT_FALSE(flagged_intra);
}

TEST(MultiProcess, ParentPublishesChildReceivesAllInOrder) {
  Context ctx(omni::test::test_options("mp_pub"));
  const std::string topic = omni::test::unique_topic("parent_to_child");
  auto pub = ctx.create_publisher<Reference>(topic);
  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "sub", topic, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("ready"));
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 5s));
  for (int i = 0; i < kCount; ++i) {
    Reference m;
    omni::test::fill_header(m.stamp(), m.seq(), static_cast<uint64_t>(i));
    m.t(static_cast<double>(i) * 0.0025);
    pub->publish(m);
  }
  EXPECT_TRUE(pub->wait_for_acknowledgments(10s));
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("ok " + std::to_string(kCount)));
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
}

// A process SIGKILLed and started again (a respawned controller) gets data again. With
// Fast DDS 2.9's defaults the new process takes the dead one's participant id and with it
// its shared-memory port, which Fast DDS then recreates while this process keeps writing
// into the old segment: matched, nothing received (1 restart in 3 on this machine). The
// middleware gives each participant its own SHM port (transport.cpp, unique_shm_user_port).
TEST(MultiProcess, SubscriberKilledAndRestartedReceivesAgain) {
  Context ctx(omni::test::test_options("mp_restart_pub"));
  const std::string topic = omni::test::unique_topic("restarted_subscriber");
  auto pub = ctx.create_publisher<Reference>(topic);
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    for (uint64_t seq = 0; !stop; ++seq) {
      Reference m;
      omni::test::fill_header(m.stamp(), m.seq(), seq);
      pub->publish(m);
      std::this_thread::sleep_for(5ms);
    }
  });
  for (int round = 0; round < 6; ++round) {
    omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "listen", topic, "0", std::to_string(omni::test::test_domain_id())});
    const auto ready = peer.read_line(10s);
    ASSERT_EQ(ready, std::optional<std::string>("ready")) << "round " << round;
    const auto got = peer.read_line(5s);
    EXPECT_TRUE(got && got->rfind("received ", 0) == 0) << "round " << round << ": the subscriber started after "
                                                         << round << " SIGKILLed ones matched but received nothing";
    if (!got) break;
  }  // ~ChildProcess: SIGKILL
  stop = true;
  publisher.join();
}
