// One side of the message-hop allocation test (test_hop_allocation.cpp): a process
// whose every heap allocation is counted (alloc_trace.cpp), publishing or receiving the
// control path's WheelCommand at 1 kHz through omni::core.
//
//   alloc_hop_peer pub   <topic> <domain> <warmup> <window> <qos>
//   alloc_hop_peer sub   <topic> <domain> <warmup> <window> <qos>
//   alloc_hop_peer intra <topic> <domain> <warmup> <window> <qos>
//   alloc_hop_peer selftest
//
// pub: waits for a reader, publishes seq 0, 1, ... every 1 ms; the samples
//   [warmup, warmup + window) are the window: every allocation of the process during it is
//   counted, those on the publishing thread inside Publisher::publish() separately.
//   Then 300 more (so the reader's window closes in steady state too) and waits for
//   their acknowledgment.
// sub: subscribes, spins the executor on this thread; the window opens in the callback of
//   seq warmup and closes in the callback of seq warmup + window: every allocation of the
//   process in between (Fast DDS's receive and event threads, our listener, the executor,
//   the callback) for `window` messages. Checks the sequence (RELIABLE: no gap, no duplicate;
//   BEST_EFFORT: gaps allowed, as that QoS permits, no reordering or duplicate).
// intra: publisher and subscription in one Context (the intra-process hop of a
//   container); the executor spins on a second thread.
// selftest: the counter's premise: in a window, one malloc, one calloc, one realloc,
//   one operator new (inside a Scope) and a std::vector growth on another thread are
//   counted, with stacks naming this file's functions; prints the report.
//
// <qos>: "control" (control_path_qos()) or "realtime" (realtime_qos(100 ms, 100 ms), as the
// realtime graph sets wheel_command) or "sensor" (sensor_qos(): BEST_EFFORT, for comparison).
//
// Prints "alloc-report side=<publish|process> messages=<window> total=<n> scoped=<n>"
// followed by one "alloc-site count=<n> scope=<0|1>" line per distinct call stack with its
// frames ("  at <function> [<object>+<offset>]"), and "alloc-end". Exit 0 unless the run
// itself failed (no match, lost or reordered samples, timeout).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "alloc_trace.hpp"
#include "omni/core/transport.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni_msgs::msg::WheelCommand;
namespace alloc = omni::test::alloc;

// For the selftest: exported (the executable is linked with -rdynamic) so that the
// backtraces name them, and the allocations escape (the compiler may not elide them).
void* volatile g_sink[5];
extern "C" __attribute__((noinline, used)) void* omni_selftest_allocate(std::size_t n) {
  void* p = std::malloc(n);
  g_sink[0] = p;  // not a tail call: this frame is on the stack at the malloc
  return p;
}
extern "C" __attribute__((noinline, used)) void* omni_selftest_thread_allocate() {
  auto* v = new std::vector<int>(3);
  g_sink[4] = v;
  return v;
}

namespace {

constexpr uint64_t kTail = 300;
constexpr auto kPeriod = 1ms;

int fail(const std::string& what) {
  std::fprintf(stderr, "alloc_hop_peer: %s\n", what.c_str());
  return 2;
}

omni::core::QosProfile qos_named(const std::string& name) {
  if (name == "control") return omni::core::control_path_qos();
  if (name == "realtime") return omni::core::realtime_qos(100ms, omni::core::kCommandLivelinessLease);
  if (name == "sensor") return omni::core::sensor_qos();
  std::fprintf(stderr, "alloc_hop_peer: qos '%s' is not control, realtime or sensor\n", name.c_str());
  std::exit(2);
}

omni::core::ContextOptions options(const std::string& name, int domain) {
  omni::core::ContextOptions o;
  o.domain_id = domain;
  o.participant_name = name;
  o.ros_distro = "off";  // no ros_discovery_info writer: nothing but the hop in the process
  return o;  // profile: OMNI_FASTDDS_PROFILE
}

void report(const char* side, uint64_t messages) {
  std::printf("alloc-report side=%s messages=%llu total=%llu scoped=%llu recorded=%llu\n", side,
              static_cast<unsigned long long>(messages), static_cast<unsigned long long>(alloc::total()),
              static_cast<unsigned long long>(alloc::in_scope()), static_cast<unsigned long long>(alloc::recorded()));
  for (const auto& site : alloc::sites()) {
    std::printf("alloc-site count=%llu scope=%d\n", static_cast<unsigned long long>(site.count), site.in_scope ? 1 : 0);
    for (const auto& f : site.frames) std::printf("  at %s\n", f.c_str());
  }
  std::printf("alloc-end\n");
  std::fflush(stdout);
}

WheelCommand command(uint64_t seq) {
  WheelCommand m;
  m.seq(seq);
  m.stamp().sec(static_cast<int32_t>(seq / 1000));
  m.stamp().nanosec(static_cast<uint32_t>(seq % 1000) * 1000000u);
  for (int i = 0; i < 3; ++i) {
    m.torque()[static_cast<size_t>(i)] = 0.001 * static_cast<double>(seq) + i;
    m.wheel_speed_rpm()[static_cast<size_t>(i)] = -0.5 * static_cast<double>(seq) - i;
  }
  return m;
}

// Publishes seq 0 .. warmup + window + kTail - 1 at 1 kHz; the window around
// [warmup, warmup + window).
template <class Pub>
void publish_run(Pub& pub, uint64_t warmup, uint64_t window) {
  const auto t0 = std::chrono::steady_clock::now();
  for (uint64_t seq = 0; seq < warmup + window + kTail; ++seq) {
    std::this_thread::sleep_until(t0 + seq * kPeriod);
    const WheelCommand msg = command(seq);
    if (seq == warmup) alloc::start();
    {
      alloc::Scope in_publish;
      pub.publish(msg);
    }
    if (seq + 1 == warmup + window) alloc::stop();
  }
}

int run_pub(const std::string& topic, int domain, uint64_t warmup, uint64_t window, const std::string& qos) {
  Context ctx(options("alloc_hop_pub", domain));
  auto pub = ctx.create_publisher<WheelCommand>(topic, qos_named(qos));
  if (!pub->wait_for_subscriptions(1, 10s)) return fail("no subscription matched");
  std::this_thread::sleep_for(300ms);  // the reader's side of the match, too
  publish_run(*pub, warmup, window);
  if (!pub->wait_for_acknowledgments(5s)) return fail("samples not acknowledged");
  if (pub->loaned() != pub->published())
    return fail("DDS writes did not all use loaned samples: " + omni::core::debug::format_counters());
  report("publish", window);
  return 0;
}

int run_sub(const std::string& topic, int domain, uint64_t warmup, uint64_t window, const std::string& qos) {
  Context ctx(options("alloc_hop_sub", domain));
  // RELIABLE: every sample, in order. BEST_EFFORT may lose samples on a loaded machine (a
  // socket buffer or the KEEP_LAST history overflowing while this process is not scheduled):
  // gaps are allowed, reordering and duplicates are not, and the window is delimited by the
  // first samples at or past its bounds; the report counts the messages it really handled.
  const bool best_effort = qos == "sensor";
  uint64_t expected = 0, in_window = 0, received = 0;
  bool open = false, closed = false;
  std::string error;
  const uint64_t end = warmup + window;
  auto sub = ctx.create_subscription<WheelCommand>(
      topic,
      [&](const WheelCommand& msg, const MessageInfo& info) {
        const bool in_order = best_effort ? msg.seq() >= expected : msg.seq() == expected;
        if (error.empty() && (info.intra_process || !in_order ||
                              msg.torque()[1] != 0.001 * static_cast<double>(msg.seq()) + 1))
          error = "expected seq " + std::string(best_effort ? ">= " : "") + std::to_string(expected) + ", got " +
                  std::to_string(msg.seq());
        ++received;
        if (open && !closed) ++in_window;  // the callbacks of (warmup, end]: `window` when none was lost
        if (!open && msg.seq() >= warmup) {
          open = true;
          alloc::start();
        }
        if (open && !closed && msg.seq() >= end) {
          closed = true;
          alloc::stop();
        }
        expected = msg.seq() + 1;
      },
      qos_named(qos));
  if (!sub->wait_for_publishers(1, 10s)) return fail("no publisher matched");
  std::printf("ready\n");
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  // Every sample the publisher sends (its last kTail after the window too: it waits for
  // their acknowledgment, so the reader must stay). BEST_EFFORT: until the writer is gone
  // once the window has closed (its last samples may be among the lost).
  const uint64_t all = warmup + window + kTail;
  while (expected < all && std::chrono::steady_clock::now() < deadline) {
    ctx.spin_once(100ms);
    if (best_effort && closed && sub->matched_publishers() == 0) break;
  }
  alloc::stop();
  if (!error.empty()) return fail(error);
  if (!closed) return fail("the window never closed: received " + std::to_string(received) + " samples");
  if (!best_effort && expected < all)
    return fail("received " + std::to_string(expected) + " of " + std::to_string(all) + " samples");
  if (!best_effort && sub->dropped() != 0) return fail(std::to_string(sub->dropped()) + " samples dropped");
  if (best_effort && received < all)
    std::printf("best effort: %llu of %llu samples arrived\n", static_cast<unsigned long long>(received),
                static_cast<unsigned long long>(all));
  report("process", in_window);
  return 0;
}

int run_intra(const std::string& topic, int domain, uint64_t warmup, uint64_t window, const std::string& qos) {
  Context ctx(options("alloc_hop_intra", domain));
  std::atomic<uint64_t> expected{0};
  std::atomic<bool> bad{false};
  auto sub = ctx.create_subscription<WheelCommand>(
      topic,
      [&](const WheelCommand& msg, const MessageInfo& info) {
        if (!info.intra_process || msg.seq() != expected.load()) bad = true;
        expected = msg.seq() + 1;
      },
      qos_named(qos));
  auto pub = ctx.create_publisher<WheelCommand>(topic, qos_named(qos));
  std::thread executor([&] { ctx.spin(); });
  publish_run(*pub, warmup, window);
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (expected.load() < warmup + window + kTail && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(1ms);
  ctx.shutdown();
  executor.join();
  if (bad) return fail("intra-process samples out of order or not flagged intra_process");
  if (expected.load() != warmup + window + kTail) return fail("received " + std::to_string(expected.load()));
  if (pub->loaned() != 0) return fail("an intra-only publish wrote to DDS");
  report("process", window);
  return 0;
}

int run_selftest() {
  alloc::start();
  g_sink[0] = omni_selftest_allocate(24);
  g_sink[1] = std::calloc(2, 16);
  g_sink[2] = std::realloc(nullptr, 40);
  {
    alloc::Scope scope;
    g_sink[3] = new int(7);
  }
  std::thread other([] { g_sink[4] = omni_selftest_thread_allocate(); });
  other.join();
  alloc::stop();
  std::free(g_sink[0]);
  std::free(g_sink[1]);
  std::free(g_sink[2]);
  delete static_cast<int*>(g_sink[3]);
  delete static_cast<std::vector<int>*>(g_sink[4]);
  report("selftest", 1);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "selftest") {
    alloc::warm_up();
    return run_selftest();
  }
  if (argc != 7) {
    std::fprintf(stderr, "usage: alloc_hop_peer pub|sub|intra <topic> <domain> <warmup> <window> control|realtime\n");
    return 2;
  }
  alloc::warm_up();
  const std::string mode = argv[1], topic = argv[2], qos = argv[6];
  const int domain = std::atoi(argv[3]);
  const uint64_t warmup = std::strtoull(argv[4], nullptr, 10), window = std::strtoull(argv[5], nullptr, 10);
  if (window == 0) return fail("window must be > 0");
  try {
    if (mode == "pub") return run_pub(topic, domain, warmup, window, qos);
    if (mode == "sub") return run_sub(topic, domain, warmup, window, qos);
    if (mode == "intra") return run_intra(topic, domain, warmup, window, qos);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return fail("unknown mode " + mode);
}
