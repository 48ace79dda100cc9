// A monitor in its own process: subscribes to every topic of one robot namespace, checks
// that each topic's samples arrive in order without a gap in `seq`, and prints a summary.
//
//   graph_monitor NS EXPECTED_STEPS [TIMEOUT_S]
//
// It subscribes to /clock last, once all its other subscriptions are matched, so a
// simulator started with lockstep.min_clock_subscribers: 2 waits for it and the monitor
// sees every topic from step 0. Exit 0 when every topic delivered seq 0..N-1 (plant topics
// 0..N) exactly once and in order.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "omni/core/transport.hpp"

using namespace omni::core;

namespace {
struct TopicStats {
  long expected_last = 0;
  long next = 0;
  long received = 0;
  long gaps = 0;
  long out_of_order = 0;
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: graph_monitor NS EXPECTED_STEPS [TIMEOUT_S]\n");
    return 2;
  }
  const std::string ns = argv[1];
  const long steps = std::atol(argv[2]);
  const double timeout_s = argc > 3 ? std::atof(argv[3]) : 60.0;
  ContextOptions options;
  options.participant_name = "graph_monitor";
  Context ctx(options);
  std::map<std::string, TopicStats> stats;
  auto on_seq = [&stats](const std::string& topic, uint64_t seq) {
    TopicStats& s = stats[topic];
    const long k = static_cast<long>(seq);
    ++s.received;
    if (k == s.next) ++s.next;
    else if (k > s.next) { ++s.gaps; s.next = k + 1; }
    else ++s.out_of_order;  // a repeat (lockstep retransmission) or reordering
  };
  // Control-path topics: the plant's carry steps 0..N, and so does the observer's (it passes
  // the final pose N on to tell the controller the run ended); the others 0..N-1.
  stats["measured_pose"].expected_last = steps;
  stats["ground_truth"].expected_last = steps;
  stats["reference"].expected_last = steps - 1;
  stats["state_estimate"].expected_last = steps;
  stats["wheel_command"].expected_last = steps - 1;
  stats["controller_status"].expected_last = steps - 1;
  auto s1 = ctx.create_subscription<omni_msgs::msg::MeasuredPose>(dds_topic_name(ns, "measured_pose"),
      [&](const omni_msgs::msg::MeasuredPose& m, const MessageInfo&) { on_seq("measured_pose", m.seq()); });
  auto s2 = ctx.create_subscription<omni_msgs::msg::GroundTruth>(dds_topic_name(ns, "ground_truth"),
      [&](const omni_msgs::msg::GroundTruth& m, const MessageInfo&) { on_seq("ground_truth", m.seq()); });
  auto s3 = ctx.create_subscription<omni_msgs::msg::Reference>(dds_topic_name(ns, "reference"),
      [&](const omni_msgs::msg::Reference& m, const MessageInfo&) { on_seq("reference", m.seq()); });
  auto s4 = ctx.create_subscription<omni_msgs::msg::StateEstimate>(dds_topic_name(ns, "state_estimate"),
      [&](const omni_msgs::msg::StateEstimate& m, const MessageInfo&) { on_seq("state_estimate", m.seq()); });
  auto s5 = ctx.create_subscription<omni_msgs::msg::WheelCommand>(dds_topic_name(ns, "wheel_command"),
      [&](const omni_msgs::msg::WheelCommand& m, const MessageInfo&) { on_seq("wheel_command", m.seq()); });
  auto s6 = ctx.create_subscription<omni_msgs::msg::ControllerStatus>(dds_topic_name(ns, "controller_status"),
      [&](const omni_msgs::msg::ControllerStatus& m, const MessageInfo&) { on_seq("controller_status", m.seq()); });
  std::printf("ready\n");
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  // Matched with every writer of the graph before we let the clock start it.
  while ((s1->matched_publishers() == 0 || s2->matched_publishers() == 0 || s3->matched_publishers() == 0 ||
          s4->matched_publishers() == 0 || s5->matched_publishers() == 0 || s6->matched_publishers() == 0) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  long clock_ticks = 0;
  auto s7 = ctx.create_subscription<rosgraph_msgs::msg::Clock>("rt/clock",
      [&](const rosgraph_msgs::msg::Clock&, const MessageInfo&) { ++clock_ticks; });
  auto done = [&] {
    for (const auto& [topic, s] : stats)
      if (s.next <= s.expected_last) return false;
    return true;
  };
  while (!done() && std::chrono::steady_clock::now() < deadline) ctx.spin_once(std::chrono::milliseconds(20));
  bool ok = done();
  for (const auto& [topic, s] : stats) {
    const bool topic_ok = s.gaps == 0 && s.next == s.expected_last + 1;
    ok = ok && topic_ok;
    std::printf("%-18s received %ld, in order up to seq %ld (expected %ld), gaps %ld, repeats %ld %s\n", topic.c_str(),
                s.received, s.next - 1, s.expected_last, s.gaps, s.out_of_order, topic_ok ? "ok" : "FAIL");
  }
  std::printf("clock ticks %ld\n%s\n", clock_ticks, ok ? "MONITOR OK" : "MONITOR FAILED");
  return ok ? 0 : 1;
}
