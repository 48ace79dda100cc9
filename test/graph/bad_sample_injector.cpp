// Injects bad samples into a running graph: on every clock tick k it publishes, on each
// control-path topic of namespace NS, one sample of the next bad kind — NaN, Inf, out of
// bounds, stale stamp, repeated seq, backward seq — all of which the graph must drop,
// count and never use.
//
//   bad_sample_injector NS TIMEOUT_S
//
// Prints the counts it sent, the last dropped_samples the controller reported, and the last
// /diagnostics (diagnostic_msgs/msg/DiagnosticArray) status of every node, one line each:
//   diagnostics /omni/controller level 1 "input samples dropped": /omni/reference accepted=581; ...
// After the run's end it waits (at most 5 s) for a status of the controller, the observer and
// the plant published after the end (the final one at shutdown).
#include <chrono>
#include <map>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>

#include "omni/core/transport.hpp"

using namespace omni::core;

namespace {
enum Kind { kNaN, kInf, kOutOfBounds, kStale, kRepeated, kBackward, kKinds };
const char* kNames[kKinds] = {"nan", "inf", "out_of_bounds", "stale", "repeated", "backward"};

builtin_interfaces::msg::Time time_of(double t) {
  builtin_interfaces::msg::Time s;  // negative times are representable: sec is signed
  const double sec = std::floor(t);
  s.sec(static_cast<int32_t>(sec));
  s.nanosec(static_cast<uint32_t>((t - sec) * 1e9));
  return s;
}

// Fills seq/stamp/values of a message for one bad kind.
template <class M>
void spoil(M& m, Kind kind, long k, double t, std::array<double, 3>& values) {
  long seq = k;
  double stamp = t;
  values = {0.1, 0.2, 0.3};
  switch (kind) {
    case kNaN: values[1] = std::numeric_limits<double>::quiet_NaN(); break;
    case kInf: values[2] = -std::numeric_limits<double>::infinity(); break;
    case kOutOfBounds: values[0] = 1e7; break;
    case kStale: stamp = t - 10000.0; break;  // and a current seq
    case kRepeated: seq = k - 1; break;
    case kBackward: seq = k - 5; break;
    default: break;
  }
  m.seq(static_cast<uint64_t>(seq < 0 ? 0 : seq));
  m.stamp(time_of(stamp));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bad_sample_injector NS TIMEOUT_S\n");
    return 2;
  }
  const std::string ns = argv[1];
  const double timeout_s = std::atof(argv[2]);
  ContextOptions options;
  options.participant_name = "bad_sample_injector";
  Context ctx(options);
  auto pose = ctx.create_publisher<omni_msgs::msg::MeasuredPose>(dds_topic_name(ns, "measured_pose"));
  auto truth = ctx.create_publisher<omni_msgs::msg::GroundTruth>(dds_topic_name(ns, "ground_truth"));
  auto ref = ctx.create_publisher<omni_msgs::msg::Reference>(dds_topic_name(ns, "reference"));
  auto est = ctx.create_publisher<omni_msgs::msg::StateEstimate>(dds_topic_name(ns, "state_estimate"));
  auto cmd = ctx.create_publisher<omni_msgs::msg::WheelCommand>(dds_topic_name(ns, "wheel_command"));
  long sent[kKinds] = {0};
  uint32_t dropped_reported = 0;
  long statuses = 0;
  auto status = ctx.create_subscription<omni_msgs::msg::ControllerStatus>(
      dds_topic_name(ns, "controller_status"), [&](const omni_msgs::msg::ControllerStatus& s, const MessageInfo&) {
        dropped_reported = s.dropped_samples();
        ++statuses;
      });
  // /diagnostics: the newest status per node; which arrived after the run's end.
  std::map<std::string, std::string> diagnostics;
  std::map<std::string, bool> diagnostics_after_end;
  bool ended = false;
  QosProfile diag_qos = control_path_qos();
  diag_qos.depth = 4;
  auto diag = ctx.create_subscription<diagnostic_msgs::msg::DiagnosticArray>(
      "rt/diagnostics",
      [&](const diagnostic_msgs::msg::DiagnosticArray& a, const MessageInfo&) {
        for (const auto& st : a.status()) {
          std::string line = "level " + std::to_string(st.level()) + " \"" + st.message() + "\":";
          for (const auto& kv : st.values()) line += " " + kv.key() + "=" + kv.value() + ";";
          diagnostics[st.name()] = line;
          if (ended) diagnostics_after_end[st.name()] = true;
        }
      },
      diag_qos);
  std::printf("ready\n");
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  // No wait for our writers to match: the simulator waits for our clock reader
  // (lockstep.min_clock_subscribers: 2), and we start injecting at step 20, by when every
  // writer of ours has matched its readers.
  long ticks = 0;
  auto clock = ctx.create_subscription<rosgraph_msgs::msg::Clock>("rt/clock", [&](const rosgraph_msgs::msg::Clock& c, const MessageInfo&) {
    const double t = c.clock().sec() + 1e-9 * c.clock().nanosec();
    const long k = std::lround(t * 10.0);
    if (k >= 600) {
      ended = true;
      return;
    }
    // From 2 s on, once every reader has its newest sample. (A well-formed sample with the
    // current seq would be indistinguishable from the real one: keeping such publishers out
    // is DDS Security's job.)
    if (k < 20) return;
    const Kind kind = static_cast<Kind>(ticks++ % kKinds);
    ++sent[kind];
    std::array<double, 3> v;
    omni_msgs::msg::MeasuredPose p;
    spoil(p, kind, k, t, v);
    p.q(v);
    pose->publish(p);
    omni_msgs::msg::GroundTruth g;
    spoil(g, kind, k, t, v);
    g.q(v);
    g.q_dot(v);
    truth->publish(g);
    omni_msgs::msg::Reference r;
    spoil(r, kind, k, t, v);
    r.q(v);
    r.q_dot(v);
    r.q_ddot(v);
    ref->publish(r);
    omni_msgs::msg::StateEstimate e;
    spoil(e, kind, k, t, v);
    e.q(v);
    e.q_dot(v);
    est->publish(e);
    omni_msgs::msg::WheelCommand w;
    spoil(w, kind, k, t, v);
    w.torque(v);
    w.wheel_speed_rpm(v);
    cmd->publish(w);
  });
  while (!ended && std::chrono::steady_clock::now() < deadline) ctx.spin_once(std::chrono::milliseconds(20));
  const auto drain = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (std::chrono::steady_clock::now() < drain) ctx.spin_once(std::chrono::milliseconds(20));
  const auto diag_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  const std::string nodes[] = {ns + "/controller", ns + "/observer", ns + "/plant"};
  auto all_final = [&] {
    for (const auto& n : nodes)
      if (!diagnostics_after_end[n]) return false;
    return true;
  };
  while (ended && !all_final() && std::chrono::steady_clock::now() < diag_deadline) ctx.spin_once(std::chrono::milliseconds(20));
  for (const auto& [name, line] : diagnostics) std::printf("diagnostics %s %s\n", name.c_str(), line.c_str());
  for (int i = 0; i < kKinds; ++i) std::printf("sent %s %ld\n", kNames[i], sent[i]);
  std::printf("ticks %ld statuses %ld controller dropped_samples %u\n", ticks, statuses, dropped_reported);
  return ended ? 0 : 1;
}
