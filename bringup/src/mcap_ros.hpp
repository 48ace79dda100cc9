// ROS 2 conventions for omni recordings: which topics a namespace has and their types,
// the schema text of every wire type, and turning a recording back into 34-column log
// rows. Needs the middleware (CDR decoding of the generated types).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "omni/scenario/log_format.hpp"
#include "omni/bringup/mcap.hpp"
#include "omni/core/interfaces.hpp"

namespace omni::bringup {

struct RecordedTopic {
  std::string ros_name;  // "/omni/reference"
  std::string ros_type;  // "omni_msgs/msg/Reference"
};

// The wire contract's topics of a robot namespace (DESIGN.md), then the clocks: /clock
// and <ns>/clock (side-by-side simulators publish a namespaced clock). Throws
// std::invalid_argument for an invalid namespace.
std::vector<RecordedTopic> namespace_topics(const std::string& ns);

// The other topics of a robot namespace (the ros_adapter's <ns>/odom and <ns>/reference_path,
// the hardware bridge's <ns>/hardware_status, teleop's <ns>/cmd_vel) and the standard ROS 2
// topics of the graph (/tf, /tf_static, /diagnostics), with their types.
std::vector<RecordedTopic> standard_topics(const std::string& ns);
std::vector<RecordedTopic> graph_topics();

// "NAME" or "NAME:TYPE": the type is inferred from the last name token when omitted
// ("/omni/wheel_command" -> omni_msgs/msg/WheelCommand, "/clock" -> rosgraph_msgs/msg/Clock,
// "/tf" -> tf2_msgs/msg/TFMessage, "/omni/odom" -> nav_msgs/msg/Odometry). ros_type is ""
// when it cannot be inferred (the recorder then takes it from DDS discovery); a given type
// that is not a wire type throws std::invalid_argument naming the topic.
RecordedTopic parse_topic_spec(const std::string& spec);

// The schemas of the wire types and the stamp a message carries first: the middleware's
// (omni/core/interfaces.hpp), which the Foxglove bridge serves too.
using core::leading_stamp_ns;
using core::ros2idl_schema;
using core::ros2msg_schema;
using core::ros_type_of_dds;
using core::schema_text;

// The QoS one publisher offers, as the channel metadata offered_qos_profiles carries it.
struct OfferedQos {
  bool reliable = true;
  bool transient_local = false;
  int64_t deadline_ns = 0;          // 0: infinite
  bool liveliness_manual_by_topic = false;
  int64_t liveliness_lease_ns = 0;  // 0: infinite
};
// rosbag2's offered_qos_profiles YAML in ROS 2 Humble's form (rosbag2_transport/qos.cpp,
// rmw's integer enums): a sequence with one map per publisher. History and depth are not
// announced by DDS discovery: history 3 (UNKNOWN) and depth 0, as Humble's recorder writes
// them; lifespan is infinite. Infinite durations are RMW_DURATION_INFINITE
// {sec: 9223372036, nsec: 854775807}.
std::string offered_qos_profiles_yaml(const std::vector<OfferedQos>& offers);

// Rebuilds the controller's 34-column log of namespace `ns` from a recording: row k joins
// reference(k), state_estimate(k), controller_status(k) and wheel_command(k) (the first
// copy of each seq; lockstep retransmissions repeat them). `ns` "" picks the only
// namespace that has /<ns>/controller_status. Throws McapError naming the file when a
// topic is missing, a seq has a gap, or the namespace is ambiguous.
std::vector<scenario::LogRow> rows_from_recording(const mcap::Recording& rec, const std::string& path, std::string ns);

}  // namespace omni::bringup
