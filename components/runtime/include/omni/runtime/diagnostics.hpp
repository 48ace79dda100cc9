// /diagnostics: each component's health as diagnostic_msgs/msg/DiagnosticArray, ROS 2's own
// type (idl/diagnostic_msgs), so `ros2 topic echo /diagnostics`, rqt_robot_monitor and the
// diagnostic_aggregator read it as they read any ROS 2 node's.
//
// One DiagnosticStatus per component (name = the node's fully qualified name), published on
// the absolute topic /diagnostics (DDS rt/diagnostics) once per second of wall clock, in
// lockstep and realtime alike, and once more at shutdown with the final counts. Values
// (KeyValue, strings as ROS 2 has them):
//   "<topic> accepted"           samples of an input topic accepted
//   "<topic> <reason>"           samples dropped per reason (InputGuard::reason_name: non_finite,
//                                out_of_bounds, stale, repeated_seq, backward_seq, future_stamp,
//                                seq_window, unmarked_end, malformed, foreign_writer), every reason listed
//   "<topic> malformed"          an input without a guard (add_malformed): samples that did not decode
//   component-specific ones      deadline misses, fault state, liveliness of command writers
// Level: OK; WARN when samples were dropped or deadlines missed; ERROR on a fault or a stop.
//
// Header-only; the publish runs on the component's executor thread (a Node timer), so the
// filler reads the component's state without locks. Not on the control path: the type is
// unbounded (strings, sequences) and the stamps are wall clock, never sim time.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "omni/runtime/input_guard.hpp"
#include "omni/runtime/origin.hpp"
#include "omni/core/component.hpp"

namespace omni::runtime {

using diagnostic_msgs::msg::DiagnosticStatus;
namespace diagnostic_level = diagnostic_msgs::msg::DiagnosticStatus_Constants;

inline void add_value(DiagnosticStatus& s, const std::string& key, const std::string& value) {
  diagnostic_msgs::msg::KeyValue kv;
  kv.key(key);
  kv.value(value);
  s.values().push_back(std::move(kv));
}
inline void add_value(DiagnosticStatus& s, const std::string& key, uint64_t value) {
  add_value(s, key, std::to_string(value));
}
// Raises the level (never lowers it) and sets the message if it got worse.
inline void raise_level(DiagnosticStatus& s, uint8_t level, const std::string& message) {
  if (level > s.level()) {
    s.level(level);
    s.message(message);
  }
}

// An input topic's counts: accepted and dropped per reason (all reasons, zeros too, so a
// monitor sees the full table from the first message).
inline void add_guard(DiagnosticStatus& s, const InputGuard& g) {
  add_value(s, g.topic() + " accepted", g.accepted());
  for (int r = 0; r < InputGuard::kReasons; ++r) add_value(s, g.topic() + " " + InputGuard::reason_name(r), g.count(r));
  if (g.dropped() > 0) raise_level(s, diagnostic_level::WARN, "input samples dropped");
}

// An input without a guard (a status, an event): "<topic> malformed", the samples the
// middleware refused to decode (core::Subscription::malformed()); WARN when there were any.
template <class Sub>
void add_malformed(DiagnosticStatus& s, const std::string& topic, const Sub& sub) {
  const uint64_t n = sub.malformed();
  add_value(s, topic + " malformed", n);
  if (n > 0) raise_level(s, diagnostic_level::WARN, "malformed samples dropped");
}

// A command topic's writers (origin.hpp CommandWriters): "wheel_command writers" (every
// writer seen, by GUID), "wheel_command foreign_writers"; with several commanders their
// table, the one driving, and the preempted commands and takeovers. ERROR when a foreign
// writer spoke, WARN when more writers are matched or seen than the launch names commanders.
inline void add_command_writers(DiagnosticStatus& s, const CommandWriters& w, size_t matched) {
  add_value(s, "wheel_command writers", w.seen_list());
  if (w.commanders() > 1) {
    add_value(s, "wheel_command commanders", w.table());
    add_value(s, "wheel_command commander", w.active().empty() ? std::string("none") : w.active());
    add_value(s, "wheel_command preempted", w.preempted());
    add_value(s, "wheel_command takeovers", w.takeovers());
  }
  if (!w.foreign().empty()) {
    add_value(s, "wheel_command foreign_writers", w.foreign_list());
    raise_level(s, diagnostic_level::ERROR, "wheel_command from a foreign writer: " + w.foreign_list());
  }
  // More writers than the launch names commanders (one without a launch).
  const size_t expected = std::max<size_t>(1, w.commanders());
  if (matched > expected || w.writers_seen() > expected)
    raise_level(s, diagnostic_level::WARN,
                std::to_string(std::max(matched, w.writers_seen())) + " wheel_command writers: " + w.seen_list());
}

class DiagnosticsPublisher {
 public:
  // Fills the component's status (level starts OK, message "ok", values empty).
  using Fill = std::function<void(DiagnosticStatus&)>;
  static constexpr std::chrono::milliseconds kPeriod{1000};

  // In on_configure: creates the publisher; publishing starts with start().
  void configure(core::Node& node, Fill fill) {
    node_ = &node;
    fill_ = std::move(fill);
    core::QosProfile qos = core::control_path_qos();
    qos.depth = 4;
    // Unbounded type: its maximum serialized size (fastddsgen's default bounds, 100 statuses
    // of 100 values of 255-character strings) is 5 MiB, which a preallocating history would
    // reserve `depth` times per writer (20 MiB); the arrays published here hold a few KiB.
    qos.payloads_on_demand = true;
    pub_ = node.create_publisher<diagnostic_msgs::msg::DiagnosticArray>("/diagnostics", qos);
  }
  // In on_activate (executor thread): every kPeriod from now on, until shutdown.
  void start() {
    if (!node_ || started_) return;
    started_ = true;
    node_->post_after(kPeriod, [this] { tick(); });
  }
  // In on_shutdown: the final counts, acknowledged by the readers (at most 0.5 s).
  void shutdown() {
    if (!node_ || stopped_) return;
    stopped_ = true;
    publish();
    pub_->raw().wait_for_acknowledgments(std::chrono::milliseconds(500));
  }
  void publish() {
    diagnostic_msgs::msg::DiagnosticArray array;
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    array.header().stamp().sec(static_cast<int32_t>(ns / 1000000000LL));
    array.header().stamp().nanosec(static_cast<uint32_t>(ns % 1000000000LL));
    DiagnosticStatus s;
    s.level(diagnostic_level::OK);
    s.name(node_->fully_qualified_name());
    s.message("ok");
    s.hardware_id("omni-rbf");
    if (fill_) fill_(s);
    array.status().push_back(std::move(s));
    pub_->raw().publish(array);  // in every lifecycle state: health is reported while inactive too
    ++published_;
  }
  uint64_t published() const { return published_; }

 private:
  void tick() {
    if (stopped_) return;
    publish();
    node_->post_after(kPeriod, [this] { tick(); });
  }
  core::Node* node_ = nullptr;
  Fill fill_;
  std::shared_ptr<core::LifecyclePublisher<diagnostic_msgs::msg::DiagnosticArray>> pub_;
  bool started_ = false, stopped_ = false;
  uint64_t published_ = 0;
};

}  // namespace omni::runtime
