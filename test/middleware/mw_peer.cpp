// Child process for the multi-process middleware tests: a real second
// participant in another process.
//
//   mw_peer pub <dds_topic> <n> <domain>   wait for a reader, then for "go" on
//                                          stdin, publish Reference seq 0..n-1,
//                                          wait for acknowledgments, exit 0.
//   mw_peer pub-all <prefix> <n> <domain>  like pub, for every control-path type at once
//                                          (topics <prefix>/<type>); then waits for
//                                          "received" on stdin, prints one line per
//                                          topic, "loaned <topic> <loaned writes>",
//                                          "published <n>", and after waiting (2 s at
//                                          most) for the acknowledgments "acked 1|0".
//   mw_peer sub <dds_topic> <n> <domain>   print "ready" once a writer matched,
//                                          receive n samples, exit 0 iff they
//                                          are seq 0..n-1 in order, no gap,
//                                          no duplicate; print "ok <n>".
//   mw_peer pub-two <prefix> <n> <domain>  like pub, on <prefix>/a and <prefix>/b in turn:
//                                          a seq 0, b seq 0, a seq 1, b seq 1, ..., b 30 us
//                                          after a, a pair every ~250 us (no burst that a
//                                          slow reader could lose and have repaired out
//                                          of order)
//   mw_peer listen <dds_topic> 0 <domain>  print "ready" once a writer matched and
//                                          "received <seq>" at the first sample, then
//                                          keep receiving until killed (the parent
//                                          SIGKILLs it, as a crashed process).
//
// Every failure path exits non-zero with a message on stderr; the parent test
// asserts on the exit code and the printed lines.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <functional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "mw_test_util.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::MessageInfo;
using omni_msgs::msg::Reference;

namespace {

int fail(const std::string& what) {
  std::cerr << "mw_peer: " << what << std::endl;
  return 2;
}

// Says "matched" and waits for the parent's "go" on stdin: "" or what went wrong.
std::string announce_matched_and_await_go() {
  std::cout << "matched" << std::endl;
  std::string line;
  if (!std::getline(std::cin, line) || line != "go") return "expected 'go' on stdin, got '" + line + "'";
  return "";
}

int run_pub(const std::string& topic, uint64_t n, int domain) {
  Context ctx(omni::test::test_options("mw_peer_pub", domain));
  auto pub = ctx.create_publisher<Reference>(topic);
  if (!pub->wait_for_subscriptions(1, 10s)) return fail("no subscription matched");
  if (const std::string e = announce_matched_and_await_go(); !e.empty()) return fail(e);
  for (uint64_t seq = 0; seq < n; ++seq) {
    Reference msg;
    omni::test::fill_header(msg.stamp(), msg.seq(), seq);
    msg.t(static_cast<double>(seq) * 0.0025);
    omni::test::fill3(msg.q(), seq, 0);
    pub->publish(msg);
  }
  if (!pub->wait_for_acknowledgments(10s)) return fail("samples not acknowledged");
  std::cout << "published " << pub->published() << std::endl;
  return 0;
}

int run_pub_two(const std::string& prefix, uint64_t n, int domain) {
  Context ctx(omni::test::test_options("mw_peer_pub_two", domain));
  auto a = ctx.create_publisher<Reference>(prefix + "/a");
  auto b = ctx.create_publisher<Reference>(prefix + "/b");
  if (!a->wait_for_subscriptions(1, 10s) || !b->wait_for_subscriptions(1, 10s)) return fail("no subscription matched");
  if (const std::string e = announce_matched_and_await_go(); !e.empty()) return fail(e);
  for (uint64_t seq = 0; seq < n; ++seq) {
    Reference msg;
    omni::test::fill_header(msg.stamp(), msg.seq(), seq);
    a->publish(msg);
    std::this_thread::sleep_for(30us);
    b->publish(msg);
    std::this_thread::sleep_for(200us);
  }
  if (!a->wait_for_acknowledgments(10s) || !b->wait_for_acknowledgments(10s)) return fail("samples not acknowledged");
  std::cout << "published " << a->published() + b->published() << std::endl;
  return 0;
}

// Publishes seq 0..n-1 of every control-path type, interleaved like a
// control loop (one sample of each type per period).
struct AnyPub {
  std::function<void(uint64_t)> publish;
  std::function<bool(std::chrono::milliseconds)> matched;
  std::function<bool(std::chrono::milliseconds)> acked;
  std::function<uint64_t()> loaned;
  std::string topic;
};

template <class T>
AnyPub make_any_pub(Context& ctx, const std::string& topic) {
  auto pub = ctx.create_publisher<T>(topic);
  AnyPub a;
  a.topic = topic;
  a.publish = [pub](uint64_t seq) {
    T msg;
    if constexpr (std::is_same_v<T, rosgraph_msgs::msg::Clock>) {
      msg.clock().sec(1);  // Clock has no seq field: its nanosec carries the sequence
      msg.clock().nanosec(static_cast<uint32_t>(seq));
    } else {
      omni::test::fill_header(msg.stamp(), msg.seq(), seq);
    }
    pub->publish(msg);
  };
  a.matched = [pub](std::chrono::milliseconds t) { return pub->wait_for_subscriptions(1, t); };
  a.acked = [pub](std::chrono::milliseconds t) { return pub->wait_for_acknowledgments(t); };
  a.loaned = [pub] { return pub->loaned(); };
  return a;
}

int run_pub_all(const std::string& prefix, uint64_t n, int domain) {
  Context ctx(omni::test::test_options("mw_peer_pub_all", domain));
  std::vector<AnyPub> pubs;
  pubs.push_back(make_any_pub<omni_msgs::msg::Reference>(ctx, prefix + "/reference"));
  pubs.push_back(make_any_pub<omni_msgs::msg::MeasuredPose>(ctx, prefix + "/measured_pose"));
  pubs.push_back(make_any_pub<omni_msgs::msg::StateEstimate>(ctx, prefix + "/state_estimate"));
  pubs.push_back(make_any_pub<omni_msgs::msg::WheelCommand>(ctx, prefix + "/wheel_command"));
  pubs.push_back(make_any_pub<omni_msgs::msg::ControllerStatus>(ctx, prefix + "/controller_status"));
  pubs.push_back(make_any_pub<omni_msgs::msg::GroundTruth>(ctx, prefix + "/ground_truth"));
  pubs.push_back(make_any_pub<rosgraph_msgs::msg::Clock>(ctx, prefix + "/clock"));
  for (auto& p : pubs)
    if (!p.matched(10s)) return fail("no subscription matched on " + p.topic);
  if (const std::string e = announce_matched_and_await_go(); !e.empty()) return fail(e);
  for (uint64_t seq = 0; seq < n; ++seq)
    for (auto& p : pubs) p.publish(seq);
  std::string line;
  if (!std::getline(std::cin, line) || line != "received") return fail("expected 'received', got '" + line + "'");
  for (auto& p : pubs) std::cout << "loaned " << p.topic << " " << p.loaned() << "\n";
  std::cout << "published " << n << std::endl;
  // Reported, not required: with Fast DDS 2.9.1 data sharing the acknowledgment
  // of a data-sharing reader can be lost for good (docs/design.md, "Zero copy and intra-process delivery").
  bool acked = true;
  for (auto& p : pubs) acked = p.acked(2s) && acked;
  std::cout << "acked " << (acked ? 1 : 0) << std::endl;
  return 0;
}

int run_sub(const std::string& topic, uint64_t n, int domain) {
  Context ctx(omni::test::test_options("mw_peer_sub", domain));
  uint64_t expected = 0;
  std::string error;
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& msg, const MessageInfo& info) {
    if (!error.empty()) return;
    if (info.intra_process) error = "remote sample flagged intra_process";
    else if (msg.seq() != expected) error = "expected seq " + std::to_string(expected) + ", got " + std::to_string(msg.seq());
    else if (omni::test::bits(msg.t()) != omni::test::bits(static_cast<double>(msg.seq()) * 0.0025)) error = "payload corrupted";
    ++expected;
  });
  if (!sub->wait_for_publishers(1, 10s)) return fail("no publisher matched");
  std::cout << "ready" << std::endl;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (expected < n && std::chrono::steady_clock::now() < deadline) ctx.spin_once(100ms);
  // Anything beyond n (a duplicate) must also fail: drain briefly.
  const auto drain_until = std::chrono::steady_clock::now() + 200ms;
  while (std::chrono::steady_clock::now() < drain_until) ctx.spin_once(20ms);
  if (!error.empty()) return fail(error);
  if (expected != n) return fail("received " + std::to_string(expected) + " of " + std::to_string(n));
  std::cout << "ok " << expected << std::endl;
  return 0;
}

int run_listen(const std::string& topic, int domain) {
  Context ctx(omni::test::test_options("mw_peer_listen", domain));
  bool received = false;
  auto sub = ctx.create_subscription<Reference>(topic, [&](const Reference& msg, const MessageInfo&) {
    if (!received) std::cout << "received " << msg.seq() << std::endl;
    received = true;
  });
  if (!sub->wait_for_publishers(1, 10s)) return fail("no publisher matched");
  std::cout << "ready" << std::endl;
  for (;;) ctx.spin_once(100ms);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) return fail("usage: mw_peer pub|pub-all|pub-two|sub|listen <dds_topic> <n> <domain>");
  const std::string mode = argv[1];
  const std::string topic = argv[2];
  const uint64_t n = std::strtoull(argv[3], nullptr, 10);
  const int domain = std::atoi(argv[4]);
  try {
    if (mode == "pub") return run_pub(topic, n, domain);
    if (mode == "sub") return run_sub(topic, n, domain);
    if (mode == "listen") return run_listen(topic, domain);
    if (mode == "pub-all") return run_pub_all(topic, n, domain);
    if (mode == "pub-two") return run_pub_two(topic, n, domain);
  } catch (const std::exception& e) {
    return fail(std::string("exception: ") + e.what());
  }
  return fail("unknown mode " + mode);
}
