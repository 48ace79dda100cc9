// OMNI_LAUNCH_BARRIER: the processes of one `omni launch` create their endpoints only once
// every one of them knows every other's participant.
//
// Why: when processes start together, participant discovery is not symmetric for a while.
// Process A may know B (B's announcement reached A) before B knows A. An endpoint A
// creates in that window is announced to B at once (SEDP), and B drops the announcement:
// it comes from a participant B does not know yet. Fast DDS 2.9 repairs it only when B's
// discovery reader sends its first ACKNACK to A, ~65 ms later (a capture on lo shows it,
// README "Scaling study"). Step 0 of a lockstep graph waits for every link, so that one
// link decided the start-up of four processes in 5 of 6 runs: `omni_bench_discovery` shows
// the same in raw Fast DDS, and none of it with `--barrier`, which does what this file does.
//
// How: `omni launch` (bringup/src/launch.cpp) gives each process that shares a namespace
// with other processes of the launch
//   OMNI_LAUNCH_BARRIER=TOKEN:INDEX:PEERS:READY_FD:GO_FD
// PEERS is the comma-separated list of those processes' indices. The first Context of the
// process puts "TOKEN:INDEX" into its participant's discovery data (the propagated property
// omni.launch), waits until it has discovered the participants of all its PEERS, writes
// one byte on READY_FD and closes it, then waits until
// the launcher closes GO_FD's other end: the launcher does so once every process has
// closed READY_FD (written its byte, or exited), or at once when one of them has exited
// (its peers would wait for it in vain). Only then does the Context return and its
// components create their endpoints. Each wait is bounded (a warning, then on). With a
// discovery server there is no peer wait (see launch_barrier_from_env).
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "transport_impl.hpp"

namespace omni::core {
namespace detail {

namespace {
constexpr const char* kEnv = "OMNI_LAUNCH_BARRIER";

// One byte on the ready pipe. The launcher may have stopped reading it already: it released
// the barrier because another of its processes ended, or it died. The write then fails with
// EPIPE; the SIGPIPE it raises is blocked on this thread and taken back, so that it cannot
// kill a process that was starting normally.
void say_ready(int fd) {
  sigset_t pipe_only, before;
  sigemptyset(&pipe_only);
  sigaddset(&pipe_only, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_only, &before);
  sigset_t pending_before;
  sigpending(&pending_before);
  const char byte = 'r';
  ssize_t n;
  while ((n = ::write(fd, &byte, 1)) < 0 && errno == EINTR) {
  }
  if (n < 0 && errno == EPIPE && !sigismember(&pending_before, SIGPIPE)) {
    const timespec now{0, 0};
    while (sigtimedwait(&pipe_only, nullptr, &now) < 0 && errno == EINTR) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
}
constexpr const char* kProperty = "omni.launch";
// A process that has not seen all its peers by then goes on (discovery takes ~50 ms here,
// a few hundred under AddressSanitizer); the launcher's own bound is launch.cpp's.
constexpr auto kPeerTimeout = std::chrono::seconds(3);
constexpr int kGoTimeoutMs = 15000;

// A process index or file descriptor of OMNI_LAUNCH_BARRIER: decimal, 0-99999.
bool parse_number(const std::string& t, long& out) {
  char* end = nullptr;
  out = std::strtol(t.c_str(), &end, 10);
  return !t.empty() && *end == '\0' && out >= 0 && out <= 99999;
}

class LaunchBarrier : public dds::DomainParticipantListener {
 public:
  // `wait_for_peers` false: ready at once (a discovery-server client, below).
  LaunchBarrier(std::string token, long index, std::set<long> wanted, int ready_fd, int go_fd, bool wait_for_peers)
      : token_(std::move(token)), index_(index), wanted_(std::move(wanted)), ready_fd_(ready_fd), go_fd_(go_fd),
        wait_for_peers_(wait_for_peers) {}

  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    for (auto it = info.info.m_properties.begin(); it != info.info.m_properties.end(); ++it) {
      if (it->first() != kProperty) continue;
      const std::string v = it->second();
      const auto colon = v.rfind(':');
      if (colon == std::string::npos || v.compare(0, colon, token_) != 0) return;  // another launch's
      long peer = -1;
      if (!parse_number(v.substr(colon + 1), peer) || wanted_.count(peer) == 0) return;
      std::lock_guard<std::mutex> lk(mutex_);
      peers_.insert(peer);
      cv_.notify_all();
      return;
    }
  }

  std::string property_value() const { return token_ + ":" + std::to_string(index_); }

  void pass() {
    const auto t0 = std::chrono::steady_clock::now();
    bool all = false;
    size_t seen = 0;
    bool released = false;  // the launcher let everyone go early (a process of the launch exited)
    {
      std::unique_lock<std::mutex> lk(mutex_);
      const auto deadline = t0 + kPeerTimeout;
      while (wait_for_peers_ && !(all = peers_.size() == wanted_.size()) && std::chrono::steady_clock::now() < deadline) {
        // The peers wake it at once; the launcher's early release is looked at every 2 ms.
        cv_.wait_for(lk, std::chrono::milliseconds(2));
        pollfd pfd{go_fd_, POLLIN, 0};
        if (::poll(&pfd, 1, 0) == 1) {
          released = true;
          break;
        }
      }
      seen = peers_.size();
    }
    if (wait_for_peers_ && !all && !released)
      std::fprintf(stderr, "omni: launch process %ld knows %zu of its %zu peers after %lld s (%s); starting anyway\n",
                   index_, seen, wanted_.size(), static_cast<long long>(kPeerTimeout.count()), kEnv);
    say_ready(ready_fd_);
    ::close(ready_fd_);
    // The launcher closes the write end once every process is ready (EOF), or dies.
    const auto deadline = t0 + kPeerTimeout + std::chrono::milliseconds(kGoTimeoutMs);
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) {
        std::fprintf(stderr, "omni: the launcher did not release the start barrier (%s); starting anyway\n", kEnv);
        break;
      }
      pollfd pfd{go_fd_, POLLIN, 0};
      const int r = ::poll(&pfd, 1, static_cast<int>(left));
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) break;
      if (r == 0) continue;
      char c;
      const ssize_t got = ::read(go_fd_, &c, 1);
      if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN)) break;  // EOF: go
    }
    ::close(go_fd_);
  }

 private:
  const std::string token_;
  const long index_;
  const std::set<long> wanted_;  // the indices of its peers
  const int ready_fd_, go_fd_;
  const bool wait_for_peers_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::set<long> peers_;
};

bool open_fd(long fd) { return fd >= 0 && fd <= 1 << 20 && ::fcntl(static_cast<int>(fd), F_GETFD) != -1; }
}  // namespace

dds::DomainParticipantListener* launch_barrier_from_env(dds::DomainParticipantQos& pqos) {
  // Kept for the life of the process, as the reader gate: the participant may call it from a
  // Fast DDS thread until it is deleted.
  static std::mutex m;
  static std::vector<std::unique_ptr<LaunchBarrier>> barriers;
  std::lock_guard<std::mutex> lk(m);
  const char* env = std::getenv(kEnv);
  if (env == nullptr || *env == '\0') return nullptr;
  const std::string v = env;
  ::unsetenv(kEnv);  // the process's first Context only; nothing it starts inherits it
  std::vector<std::string> parts;
  for (size_t pos = 0;;) {
    const size_t c = v.find(':', pos);
    parts.push_back(v.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  const std::string shape = "' is not TOKEN:INDEX:PEERS:READY_FD:GO_FD (PEERS: the other processes' indices, "
                            "comma-separated, 0-99999, not INDEX)";
  long index = -1, ready = -1, go = -1;
  std::set<long> peers;
  bool ok = parts.size() == 5 && !parts[0].empty() && parse_number(parts[1], index) && !parts[2].empty();
  for (size_t pos = 0; ok && pos <= parts[2].size();) {
    const size_t c = std::min(parts[2].find(',', pos), parts[2].size());
    long peer = -1;
    ok = parse_number(parts[2].substr(pos, c - pos), peer) && peer != index && peers.insert(peer).second;
    pos = c + 1;
  }
  ok = ok && parse_number(parts[3], ready) && parse_number(parts[4], go);
  if (!ok) throw std::invalid_argument(std::string(kEnv) + "='" + v + shape);
  if (!open_fd(ready) || !open_fd(go))
    throw std::invalid_argument(std::string(kEnv) + "='" + v + "': READY_FD or GO_FD is not an open file descriptor");
  // A discovery-server client (ROS_DISCOVERY_SERVER turns Fast DDS's SIMPLE discovery into
  // CLIENT at creation, or a profile's protocol) is told of another client only once they
  // share a topic (Fast DDS's discovery server v2): with the servers up, no process of the
  // three-host test (test/hosts) knew any peer before its endpoints existed, and each waited
  // out its 3 s. It says ready at once and only waits for the launcher.
  const char* server = std::getenv("ROS_DISCOVERY_SERVER");
  const bool simple = pqos.wire_protocol().builtin.discovery_config.discoveryProtocol ==
                          rtps::DiscoveryProtocol_t::SIMPLE &&
                      (server == nullptr || *server == '\0');
  barriers.push_back(std::make_unique<LaunchBarrier>(parts[0], index, std::move(peers), static_cast<int>(ready),
                                                     static_cast<int>(go), simple));
  pqos.properties().properties().emplace_back(kProperty, barriers.back()->property_value(), true);  // propagated
  return barriers.back().get();
}

void pass_launch_barrier(dds::DomainParticipantListener* listener) { static_cast<LaunchBarrier*>(listener)->pass(); }

}  // namespace detail
}  // namespace omni::core
