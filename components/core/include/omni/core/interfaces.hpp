// The interface definitions of the wire types, as ROS 2 tools read them: the IDL of every
// type of idl/ and the .msg text that cmake/idl_to_msg.py derives from it at build time, so
// that idl/ stays the one source of truth. Recordings (MCAP schemas) and the Foxglove bridge
// (channel schemas) serve the same texts. No DDS: plain strings over the generated tables.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace omni::core {

// "pkg/msg/Type" -> the text of idl/pkg/msg/Type.idl, for every type of idl/.
const std::map<std::string, std::string>& idl_texts();
// "pkg/msg/Type" -> its .msg text (generated from the IDL).
const std::map<std::string, std::string>& msg_texts();

// DDS type name -> ROS type ("pkg::msg::dds_::Type_" -> "pkg/msg/Type"); "" if it is not
// in that form.
std::string ros_type_of_dds(const std::string& dds_type);

// The schema of a type as rosbag2 writes it for .idl interfaces (encoding "ros2idl"): the
// type's IDL file, then every IDL it includes, each after a line of 80 '=' and
// "IDL: pkg/msg/Type". std::invalid_argument for a type that is not in idl/.
std::string ros2idl_schema(const std::string& ros_type);

// The schema of a type as rosbag2 (and foxglove_bridge) write it for a type with a .msg
// (encoding "ros2msg"): the type's .msg text, then each dependency once, depth first in
// sorted order, after "\n", a line of 80 '=' and "MSG: pkg/Type".
std::string ros2msg_schema(const std::string& ros_type);

// "ros2msg" or "ros2idl" -> the schema text; std::invalid_argument for another encoding.
std::string schema_text(const std::string& ros_type, const std::string& encoding);

// The stamp a message carries first, in ns, if its type starts with a builtin_interfaces/Time
// or std_msgs/Header (omni_msgs, Clock, Odometry, Path, DiagnosticArray) or with a sequence
// of such (TFMessage: its first transform's); -1 if it has none or `cdr` (a serialized sample
// with its encapsulation header) is too short. Thread-safe.
int64_t leading_stamp_ns(const std::string& ros_type, const uint8_t* cdr, size_t size);

}  // namespace omni::core
