// Real processes: mw_peer (a child) and this test talk over loopback DDS.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <initializer_list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "child_process.hpp"
#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni_msgs::msg::Reference;

namespace {
constexpr int kCount = 500;

// The peer (mw_peer pub or pub-two) says "matched"; once `subs` see its writers too, it
// may publish ("go").
void let_peer_publish(omni::test::ChildProcess& peer, std::initializer_list<const omni::core::Subscription<Reference>*> subs) {
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("matched"));
  for (const auto* sub : subs) EXPECT_TRUE(sub->wait_for_publishers(1, 5s));
  EXPECT_TRUE(peer.write_line("go"));
}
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

// The SHM locator that unique_shm_user_port gives a participant must be one its peers use.
// Fast DDS keeps a remote participant's SHM locators only when their address says "this
// host" ('U' and the host id), and then drops its other transports' locators; the first
// version of that function left the address zero, so peers dropped the SHM locator and sent
// every sample (and every data-sharing ACKNACK) over UDP on 127.0.0.1. A raw Fast DDS
// participant here sees the peer process's user-data locators as Fast DDS will use them.
namespace {
class LocatorProbe : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.info.m_participantName.to_string() != name)
      return;
    std::lock_guard<std::mutex> lk(mutex);
    kinds.clear();
    for (const auto& l : info.info.default_locators.unicast) kinds.push_back(l.kind);
    seen = true;
  }
  std::string name;
  std::mutex mutex;
  std::vector<int32_t> kinds;  // of the peer's user-data unicast locators, as kept by Fast DDS
  bool seen = false;
};
}  // namespace

TEST(MultiProcess, PeersReachAParticipantThroughItsSharedMemoryLocator) {
  namespace dds = eprosima::fastdds::dds;
  Context ctx(omni::test::test_options("mp_locators"));  // loads the run's profile into the factory
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pqos;
  factory->get_default_participant_qos(pqos);
  bool shm = pqos.transport().use_builtin_transports;
  for (const auto& t : pqos.transport().user_transports)
    shm |= std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t) != nullptr;
  LocatorProbe probe;
  probe.name = "mw_peer_listen";
  pqos.name("mp_locator_probe");
  dds::DomainParticipant* raw = factory->create_participant(static_cast<dds::DomainId_t>(ctx.domain_id()), pqos, &probe,
                                                             dds::StatusMask::none());
  ASSERT_NE(raw, nullptr);
  {
    const std::string topic = omni::test::unique_topic("locators");
    auto pub = ctx.create_publisher<Reference>(topic);  // mw_peer listen is ready once it matched one
    omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "listen", topic, "0", std::to_string(omni::test::test_domain_id())});
    ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("ready"));
    omni::test::wait_until(
        [&] {
          std::lock_guard<std::mutex> lk(probe.mutex);
          return probe.seen;
        },
        10s);
    // Deleted while the peer still runs. Deleted after the peer's exit, Fast DDS 2.9 could
    // segfault in SharedMemTransport::delete_input_channel (a timed lock on the shared-memory
    // port's mutex), about one run in 25 with the CPUs busy: a teardown race inside Fast DDS,
    // not what this test checks.
    raw->set_listener(nullptr);
    factory->delete_participant(raw);
  }
  std::lock_guard<std::mutex> lk(probe.mutex);
  ASSERT_TRUE(probe.seen) << "the peer's participant was not discovered";
  ASSERT_FALSE(probe.kinds.empty());
  for (int32_t kind : probe.kinds) {
    if (shm) {
      EXPECT_EQ(kind, LOCATOR_KIND_SHM) << "a profile with the SHM transport: the peer must be reached through its "
                                           "shared-memory locator alone (kind " << kind << " kept)";
    } else {
      EXPECT_EQ(kind, LOCATOR_KIND_UDPv4) << "a UDP-only profile";
    }
  }
}

// ContextOptions::dispatch_on_receive: a sample from another process runs its callback on
// Fast DDS's receive thread while spin() is idle (no hand-off to the executor thread),
// still one callback at a time and in order; an exception from it comes out of spin().
namespace {
struct DispatchRun {
  std::vector<uint64_t> seqs;
  size_t on_receive_thread = 0;
  bool overlapped = false;
};
DispatchRun receive_from_child(bool dispatch_on_receive, const std::string& name) {
  auto options = omni::test::test_options(name);
  options.dispatch_on_receive = dispatch_on_receive ? 1 : 0;
  Context ctx(options);
  const std::string topic = omni::test::unique_topic(name);
  DispatchRun run;
  std::atomic<int> inside{0};
  std::thread::id executor_thread;
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& m, const MessageInfo&) {
    if (inside.fetch_add(1) != 0) run.overlapped = true;
    run.seqs.push_back(m.seq());
    if (std::this_thread::get_id() != executor_thread) ++run.on_receive_thread;
    inside.fetch_sub(1);
  });
  // A timer-like task every millisecond on the executor: callbacks must never overlap it.
  std::atomic<bool> stop{false};
  std::function<void()> tick = [&] {
    if (inside.fetch_add(1) != 0) run.overlapped = true;
    inside.fetch_sub(1);
  };
  std::thread ticker([&] {
    while (!stop) {
      ctx.post(tick);
      std::this_thread::sleep_for(1ms);
    }
  });
  std::thread executor([&] {
    executor_thread = std::this_thread::get_id();
    ctx.spin();
  });
  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub", topic, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  let_peer_publish(peer, {sub.get()});
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("published " + std::to_string(kCount)));
  EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  std::this_thread::sleep_for(200ms);
  stop = true;
  ticker.join();
  ctx.shutdown();
  executor.join();
  return run;
}
}  // namespace

TEST(MultiProcess, DispatchOnReceiveRunsCallbacksOnTheReceiveThreadInOrder) {
  const DispatchRun on = receive_from_child(true, "dispatch_receive");
  ASSERT_EQ(on.seqs.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) ASSERT_EQ(on.seqs[static_cast<size_t>(i)], static_cast<uint64_t>(i)) << "gap or reorder";
  EXPECT_FALSE(on.overlapped) << "two callbacks ran at once";
  // A sample that finds the executor busy with the ticker's task is handed off; how many do
  // depends on the machine's load (230 of 500 ran on the receive thread once with a full
  // suite on the two cores, over 250 otherwise). Without dispatch on receive it is none.
  EXPECT_GT(on.on_receive_thread, static_cast<size_t>(kCount) / 4) << "few samples skip the executor hand-off";
  const DispatchRun off = receive_from_child(false, "dispatch_executor");
  ASSERT_EQ(off.seqs.size(), static_cast<size_t>(kCount));
  EXPECT_EQ(off.on_receive_thread, 0u) << "with dispatch_on_receive = 0 every callback runs in spin()";
  EXPECT_FALSE(off.overlapped);
  std::printf("dispatch on receive: %zu of %d callbacks on the receive thread\n", on.on_receive_thread, kCount);
}

TEST(MultiProcess, DispatchOnReceiveExceptionComesOutOfSpin) {
  auto options = omni::test::test_options("dispatch_throw");
  options.dispatch_on_receive = 1;
  Context ctx(options);
  const std::string topic = omni::test::unique_topic("dispatch_throw");
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& m, const MessageInfo&) {
    if (m.seq() == 3) throw std::runtime_error("callback failed at seq 3");
  });
  std::string caught;
  std::atomic<bool> spin_ended{false};
  std::thread executor([&] {
    try {
      ctx.spin();
    } catch (const std::runtime_error& e) {
      caught = e.what();
    }
    spin_ended = true;
  });
  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub", topic, "10", std::to_string(omni::test::test_domain_id())});
  let_peer_publish(peer, {sub.get()});
  EXPECT_EQ(peer.wait_exit(15s), std::optional<int>(0));
  omni::test::wait_until([&] { return spin_ended.load(); });
  ctx.shutdown();
  executor.join();
  EXPECT_EQ(caught, "callback failed at seq 3");
}

// The default is dispatch on receive; OMNI_DISPATCH chooses, and a wrong value is refused
// naming the variable and both values.
TEST(MultiProcess, DispatchOnReceiveIsTheDefaultAndOmniDispatchChooses) {
  const char* saved = std::getenv("OMNI_DISPATCH");
  const std::string before = saved ? saved : "";
  ::unsetenv("OMNI_DISPATCH");
  EXPECT_TRUE(Context(omni::test::test_options("dispatch_default")).dispatch_on_receive());
  ::setenv("OMNI_DISPATCH", "executor", 1);
  EXPECT_FALSE(Context(omni::test::test_options("dispatch_env")).dispatch_on_receive());
  ::setenv("OMNI_DISPATCH", "receive", 1);
  EXPECT_TRUE(Context(omni::test::test_options("dispatch_env")).dispatch_on_receive());
  omni::test::expect_context_refuses_env("OMNI_DISPATCH", "inline", "OMNI_DISPATCH='inline' is not 'executor' or 'receive'");
  if (saved) ::setenv("OMNI_DISPATCH", before.c_str(), 1); else ::unsetenv("OMNI_DISPATCH");
}

// Under dispatch on receive, what a receive-thread callback post()s runs right after it on
// that thread, but a post_blocking() task (an acknowledgement wait, a lifecycle transition)
// always on the thread in spin(), after what was posted before it.
TEST(MultiProcess, PostBlockingFromAReceiveThreadCallbackRunsOnTheExecutorThread) {
  auto options = omni::test::test_options("post_blocking");
  options.dispatch_on_receive = 1;
  Context ctx(options);
  const std::string topic = omni::test::unique_topic("post_blocking");
  std::mutex m;
  std::vector<std::pair<std::string, std::thread::id>> ran;  // what ran, on which thread
  size_t on_receive = 0;
  std::atomic<std::thread::id> executor_thread{};
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& msg, const MessageInfo&) {
    if (std::this_thread::get_id() == executor_thread.load()) return;  // only callbacks on a receive thread
    std::lock_guard<std::mutex> lk(m);
    if (on_receive++ >= 20) return;
    const std::string n = std::to_string(msg.seq());
    ctx.post([&, n] { std::lock_guard<std::mutex> l(m); ran.emplace_back("post " + n, std::this_thread::get_id()); });
    ctx.post_blocking([&, n] { std::lock_guard<std::mutex> l(m); ran.emplace_back("blocking " + n, std::this_thread::get_id()); });
  });
  std::thread executor([&] {
    executor_thread.store(std::this_thread::get_id());
    ctx.spin();
  });
  omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub", topic, std::to_string(kCount),
                                 std::to_string(omni::test::test_domain_id())});
  let_peer_publish(peer, {sub.get()});
  EXPECT_EQ(peer.wait_exit(15s), std::optional<int>(0));
  omni::test::wait_until([&] {
    std::lock_guard<std::mutex> lk(m);
    return ran.size() >= 2 * std::min<size_t>(on_receive, 20);
  });
  ctx.shutdown();
  executor.join();
  ASSERT_GT(on_receive, 0u) << "no callback ran on a receive thread";
  ASSERT_EQ(ran.size(), 2 * std::min<size_t>(on_receive, 20));
  size_t blocking = 0, posted_inline = 0;
  for (const auto& [what, thread] : ran) {
    if (what.rfind("blocking", 0) == 0) {
      ++blocking;
      EXPECT_EQ(thread, executor_thread.load()) << what << " ran on a receive thread";
    } else if (thread != executor_thread.load()) {
      ++posted_inline;
    }
  }
  EXPECT_EQ(blocking, std::min<size_t>(on_receive, 20));
  EXPECT_GT(posted_inline, 0u) << "a plain post() from a receive-thread callback runs there, right after it";
}

// Samples of two topics from one writer process, a0 b0 a1 b1 ... (paced: DDS orders
// samples per writer only, and a burst lost by a busy reader would be repaired out of
// order): their callbacks run in that order in both dispatch modes, also while the
// executor is kept busy by tasks (a sample that found it busy is queued, and a later
// sample of the other topic must not run on the receive thread before it).
TEST(MultiProcess, CallbacksKeepTheArrivalOrderAcrossTopicsWhileTheExecutorIsBusy) {
  for (const int dispatch : {1, 0}) {
    auto options = omni::test::test_options("order_two");
    options.dispatch_on_receive = dispatch;
    Context ctx(options);
    const std::string prefix = omni::test::unique_topic("order_two");
    std::mutex m;
    std::vector<std::pair<char, uint64_t>> seen;
    auto on = [&](char which) {
      return [&, which](const Reference& msg, const MessageInfo&) {
        std::lock_guard<std::mutex> lk(m);
        seen.emplace_back(which, msg.seq());
      };
    };
    auto sub_a = ctx.create_subscription<Reference>(prefix + "/a", on('a'));
    auto sub_b = ctx.create_subscription<Reference>(prefix + "/b", on('b'));
    std::atomic<bool> stop{false};
    // Keeps the executor busy part of the time: 40 us of work about every 100 us, so that
    // a often finds it busy (queued) and b, 30 us later, free.
    std::thread ticker([&] {
      while (!stop) {
        ctx.post([] {
          const auto until = std::chrono::steady_clock::now() + 40us;
          while (std::chrono::steady_clock::now() < until) {
          }
        });
        std::this_thread::sleep_for(60us);
      }
    });
    std::thread executor([&] { ctx.spin(); });
    omni::test::ChildProcess peer({OMNI_TEST_MW_PEER, "pub-two", prefix, std::to_string(kCount),
                                   std::to_string(omni::test::test_domain_id())});
    let_peer_publish(peer, {sub_a.get(), sub_b.get()});
    EXPECT_EQ(peer.read_line(15s), std::optional<std::string>("published " + std::to_string(2 * kCount)));
    EXPECT_EQ(peer.wait_exit(10s), std::optional<int>(0));
    omni::test::wait_until([&] {
      std::lock_guard<std::mutex> lk(m);
      return seen.size() >= 2u * kCount;
    });
    stop = true;
    ticker.join();
    ctx.shutdown();
    executor.join();
    std::lock_guard<std::mutex> lk(m);
    ASSERT_EQ(seen.size(), 2u * kCount) << "dispatch_on_receive=" << dispatch;
    for (size_t i = 0; i < seen.size(); ++i) {
      ASSERT_EQ(seen[i].first, i % 2 == 0 ? 'a' : 'b') << "dispatch_on_receive=" << dispatch << ", callback " << i;
      ASSERT_EQ(seen[i].second, i / 2) << "dispatch_on_receive=" << dispatch << ", callback " << i;
    }
  }
}
