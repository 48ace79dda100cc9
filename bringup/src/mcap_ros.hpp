// ROS 2 conventions for omni recordings: which topics a namespace has and their types,
// the schema text of every wire type, and turning a recording back into 34-column log
// rows. Needs the middleware (CDR decoding of the generated types).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "omni/scenario/log_format.hpp"
#include "omni/bringup/mcap.hpp"

namespace omni::bringup {

struct RecordedTopic {
  std::string ros_name;  // "/omni/reference"
  std::string ros_type;  // "omni_msgs/msg/Reference"
};

// The wire contract's topics of a robot namespace (DESIGN.md), then the clocks: /clock
// and <ns>/clock (side-by-side simulators publish a namespaced clock). Throws
// std::invalid_argument for an invalid namespace.
std::vector<RecordedTopic> namespace_topics(const std::string& ns);

// "NAME" or "NAME:TYPE": the type is inferred from the last name token when omitted
// ("/omni/wheel_command" -> omni_msgs/msg/WheelCommand, "/clock" -> rosgraph_msgs/msg/Clock).
// Throws std::invalid_argument naming the topic if it cannot be.
RecordedTopic parse_topic_spec(const std::string& spec);

// The MCAP schema of a wire type as rosbag2 writes it for .idl interfaces (encoding
// "ros2idl"): the type's IDL file, then every IDL it includes, each after a line of 80
// '=' and "IDL: pkg/msg/Type". The IDL text is compiled in from idl/ at build time.
std::string ros2idl_schema(const std::string& ros_type);

// Rebuilds the controller's 34-column log of namespace `ns` from a recording: row k joins
// reference(k), state_estimate(k), controller_status(k) and wheel_command(k) (the first
// copy of each seq; lockstep retransmissions repeat them). `ns` "" picks the only
// namespace that has /<ns>/controller_status. Throws McapError naming the file when a
// topic is missing, a seq has a gap, or the namespace is ambiguous.
std::vector<scenario::LogRow> rows_from_recording(const mcap::Recording& rec, const std::string& path, std::string ns);

}  // namespace omni::bringup
