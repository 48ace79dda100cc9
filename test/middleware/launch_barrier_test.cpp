// OMNI_LAUNCH_BARRIER (components/core/src/launch_barrier.cpp), as `omni launch` gives it to
// each process: the Context announces its launch and index in its participant's discovery
// data, says "ready" only once it knows each of its peers in the launch (not a participant
// of another launch, not one without the property, not one of its launch that is not its
// peer), and returns only once the launcher lets it go. Real participants on loopback; the launcher's pipes are the test's.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

#include "mw_spin.hpp"
#include "mw_test_util.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
namespace fdds = eprosima::fastdds::dds;

namespace {
// A participant standing for another process of a launch: `property` is its omni.launch
// value ("" for none). It records the omni.launch value it sees on the participant `watch`.
class FakePeer : public fdds::DomainParticipantListener {
 public:
  FakePeer(int domain, const std::string& name, const std::string& property, std::string watch) : watch_(std::move(watch)) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos q;
    f->get_default_participant_qos(q);
    q.name(name);
    if (!property.empty()) q.properties().properties().emplace_back("omni.launch", property, true);
    p_ = f->create_participant(static_cast<fdds::DomainId_t>(domain), q, this, fdds::StatusMask::none());
  }
  ~FakePeer() override {
    if (p_ == nullptr) return;
    p_->set_listener(nullptr);
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT ||
        info.info.m_participantName.to_string() != watch_)
      return;
    std::lock_guard<std::mutex> lk(mutex_);
    seen_ = true;
    for (auto it = info.info.m_properties.begin(); it != info.info.m_properties.end(); ++it)
      if (it->first() == "omni.launch") property_seen_ = it->second();
  }
  bool ok() const { return p_ != nullptr; }
  bool seen() {
    std::lock_guard<std::mutex> lk(mutex_);
    return seen_;
  }
  std::string property_seen() {
    std::lock_guard<std::mutex> lk(mutex_);
    return property_seen_;
  }

 private:
  const std::string watch_;
  fdds::DomainParticipant* p_ = nullptr;
  std::mutex mutex_;
  bool seen_ = false;
  std::string property_seen_;
};

// Bytes readable on `fd` within `timeout`: -1 nothing, 0 EOF, else the count read.
int read_within(int fd, std::chrono::milliseconds timeout) {
  pollfd pfd{fd, POLLIN, 0};
  if (::poll(&pfd, 1, static_cast<int>(timeout.count())) <= 0) return -1;
  char buf[16];
  return static_cast<int>(::read(fd, buf, sizeof buf));
}

// A process of a launch as `omni launch` starts it: OMNI_LAUNCH_BARRIER makes it index 0 of
// launch `token`, with peers 1 and 2 and this test's pipes, and its Context (participant
// `name`) is built on a thread of its own. The Context closes its ends of the pipes (the
// write end of `ready`, the read end of `go`); the test holds the others.
class BarrierMember {
 public:
  BarrierMember(const std::string& token, const std::string& name, int domain) {
    if (::pipe(ready_) != 0 || ::pipe(go_) != 0) throw std::runtime_error("pipe failed");
    const std::string env = token + ":0:1,2:" + std::to_string(ready_[1]) + ":" + std::to_string(go_[0]);
    ::setenv("OMNI_LAUNCH_BARRIER", env.c_str(), 1);
    thread_ = std::thread([this, name, domain] {
      try {
        Context ctx(omni::test::test_options(name, domain));
        constructed_ = true;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lk(mutex_);
        error_ = e.what();
      }
    });
  }
  ~BarrierMember() {
    if (go_[1] >= 0) release();
    if (thread_.joinable()) thread_.join();
    if (ready_[0] >= 0) ::close(ready_[0]);
  }
  // Bytes on the ready pipe within `timeout` (read_within).
  int ready_within(std::chrono::milliseconds timeout) { return read_within(ready_[0], timeout); }
  // The launcher stops reading the ready pipe (closes its read end), as it does once it has
  // released the barrier.
  void stop_reading() {
    ::close(ready_[0]);
    ready_[0] = -1;
  }
  // The launcher lets it go (closes the write end of `go`).
  void release() {
    ::close(go_[1]);
    go_[1] = -1;
  }
  bool constructed_within(std::chrono::milliseconds timeout) {
    return omni::test::wait_until([&] { return constructed_.load(); }, timeout);
  }
  // Joins the thread; what its Context threw ("" for nothing).
  std::string join() {
    thread_.join();
    std::lock_guard<std::mutex> lk(mutex_);
    return error_;
  }

 private:
  int ready_[2] = {-1, -1}, go_[2] = {-1, -1};
  std::atomic<bool> constructed_{false};
  std::mutex mutex_;
  std::string error_;
  std::thread thread_;
};
}  // namespace

TEST(LaunchBarrier, AContextWaitsForItsLaunchPeersThenForTheLauncher) {
  const int domain = omni::test::test_domain_id();
  { Context loader(omni::test::test_options("barrier_loader", domain)); }  // loads the profile into the factory
  const std::string token = "t" + std::to_string(::getpid());

  // Participants that are not its launch peers: no property, another launch's, itself.
  FakePeer plain(domain, "barrier_plain", "", "barrier_member");
  FakePeer stranger(domain, "barrier_stranger", "other" + std::to_string(::getpid()) + ":1", "barrier_member");
  FakePeer twin(domain, "barrier_twin", token + ":0", "barrier_member");
  FakePeer other_robot(domain, "barrier_other_robot", token + ":3", "barrier_member");  // of its launch, not its peer
  ASSERT_TRUE(plain.ok() && stranger.ok() && twin.ok() && other_robot.ok());

  BarrierMember member(token, "barrier_member", domain);
  EXPECT_TRUE(omni::test::wait_until([&] { return stranger.seen(); }, 10s)) << "the member's participant never appeared";
  EXPECT_EQ(stranger.property_seen(), token + ":0") << "its discovery data must name its launch and index";
  EXPECT_EQ(std::getenv("OMNI_LAUNCH_BARRIER"), nullptr) << "only the process's first Context takes part";
  // It knows four participants, none a peer: not ready.
  EXPECT_EQ(member.ready_within(500ms), -1) << "ready without any launch peer";
  {
    FakePeer peer1(domain, "barrier_peer1", token + ":1", "barrier_member");
    ASSERT_TRUE(peer1.ok());
    EXPECT_EQ(member.ready_within(500ms), -1) << "ready with one of its two launch peers";
    FakePeer peer2(domain, "barrier_peer2", token + ":2", "barrier_member");
    ASSERT_TRUE(peer2.ok());
    EXPECT_EQ(member.ready_within(10s), 1) << "one byte once it knows both peers";
    EXPECT_EQ(member.ready_within(5s), 0) << "and its end of the ready pipe closed";
  }
  EXPECT_FALSE(member.constructed_within(300ms)) << "it must wait for the launcher";
  member.release();  // the launcher lets every process go
  EXPECT_TRUE(member.constructed_within(10s));
  EXPECT_EQ(member.join(), "");
}

TEST(LaunchBarrier, ABadValueIsRefusedNamingTheVariable) {
  const int domain = omni::test::test_domain_id();
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const std::string r = std::to_string(fds[0]), w = std::to_string(fds[1]);
  struct Case {
    std::string value, message;
  };
  const std::string shape = "is not TOKEN:INDEX:PEERS:READY_FD:GO_FD";
  for (const Case& c : {Case{"garbage", shape},
                        Case{"t:0::" + w + ":" + r, shape},        // no peers
                        Case{"t:0:0:" + w + ":" + r, shape},       // itself
                        Case{"t:0:1,1:" + w + ":" + r, shape},     // twice
                        Case{"t:0:1,:" + w + ":" + r, shape},      // an empty index
                        Case{"t:x:1:" + w + ":" + r, shape},
                        Case{"t:0:-1:" + w + ":" + r, shape},
                        Case{":0:1:" + w + ":" + r, shape},        // no token
                        Case{"t:0:1:" + w, shape},                 // no GO_FD
                        Case{"t:0:1:99990:" + r, "READY_FD or GO_FD is not an open file descriptor"}}) {
    ASSERT_EQ(::setenv("OMNI_LAUNCH_BARRIER", c.value.c_str(), 1), 0);
    try {
      Context ctx(omni::test::test_options("barrier_bad", domain));
      ADD_FAILURE() << "'" << c.value << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("OMNI_LAUNCH_BARRIER='" + c.value + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  ::unsetenv("OMNI_LAUNCH_BARRIER");
  ::close(fds[0]);
  ::close(fds[1]);
}

// The launcher lets every process go early when one of them has exited: a process still
// waiting for that peer stops waiting at once, instead of after its 3 s bound.
TEST(LaunchBarrier, TheLaunchersEarlyReleaseEndsTheWaitForPeers) {
  BarrierMember member("early" + std::to_string(::getpid()), "barrier_early", omni::test::test_domain_id());
  EXPECT_FALSE(member.constructed_within(300ms)) << "no peer known, not released";
  const auto released = std::chrono::steady_clock::now();
  member.release();
  EXPECT_EQ(member.ready_within(2s), 1) << "it still says ready";
  EXPECT_TRUE(member.constructed_within(2s));
  EXPECT_EQ(member.join(), "");
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - released).count();
  EXPECT_LT(after, 2.0) << "it waited " << after << " s after the release (its own bound is 3 s from its start)";
}

// The launcher releases the barrier early when one of its processes ends, and then closes the
// ready pipe; a process still looking for its peers writes "ready" into a pipe nobody reads.
// That write must not raise SIGPIPE: it killed healthy processes beside one that had failed at
// start (SIGPIPE's default action ends this whole test binary).
TEST(LaunchBarrier, AProcessThatSaysReadyAfterTheLauncherStoppedReadingLives) {
  BarrierMember member("late" + std::to_string(::getpid()), "barrier_late", omni::test::test_domain_id());
  EXPECT_FALSE(member.constructed_within(200ms)) << "no peer known, not released";
  member.stop_reading();
  member.release();
  EXPECT_TRUE(member.constructed_within(3s));
  EXPECT_EQ(member.join(), "");
}

// A discovery-server client is told of other clients only once they share a topic: before
// its endpoints exist it could not know its peers, so it says ready at once (no server runs
// at the address: the client only pings it, on loopback).
TEST(LaunchBarrier, ADiscoveryServerClientIsReadyAtOnce) {
  const int domain = omni::test::test_domain_id();
  const std::string server = "127.0.0.1:" + std::to_string(21000 + domain);
  ASSERT_EQ(::setenv("ROS_DISCOVERY_SERVER", server.c_str(), 1), 0);
  {
    BarrierMember member("ds" + std::to_string(::getpid()), "barrier_ds_client", domain);
    EXPECT_EQ(member.ready_within(2s), 1) << "a client must not wait for peers it cannot know yet";
    EXPECT_FALSE(member.constructed_within(200ms)) << "it still waits for the launcher";
    member.release();
    EXPECT_TRUE(member.constructed_within(10s));
    EXPECT_EQ(member.join(), "");
  }
  ::unsetenv("ROS_DISCOVERY_SERVER");
}
