// ROS 2 conventions for omni recordings; see mcap_ros.hpp.
#include "mcap_ros.hpp"

#include <cctype>
#include <set>
#include <stdexcept>

#include "omni/core/transport.hpp"

namespace omni::bringup {

using scenario::LogRow;
namespace col = scenario::col;

namespace {

std::string type_of_token(const std::string& token) {
  if (token == "clock") return "rosgraph_msgs/msg/Clock";
  // The standard ROS 2 names of the graph (ros_adapter, diagnostics, teleop).
  static const std::map<std::string, std::string> standard = {
      {"tf", "tf2_msgs/msg/TFMessage"},         {"tf_static", "tf2_msgs/msg/TFMessage"},
      {"odom", "nav_msgs/msg/Odometry"},        {"reference_path", "nav_msgs/msg/Path"},
      {"diagnostics", "diagnostic_msgs/msg/DiagnosticArray"}, {"cmd_vel", "geometry_msgs/msg/Twist"},
      {"estop", "omni_msgs/msg/Trigger"},       {"reset_fault", "omni_msgs/msg/Trigger"}};
  const auto it = standard.find(token);
  if (it != standard.end()) return it->second;
  // snake_case -> CamelCase, the rosidl naming rule.
  std::string camel;
  bool up = true;
  for (char c : token) {
    if (c == '_') { up = true; continue; }
    camel.push_back(up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c);
    up = false;
  }
  return "omni_msgs/msg/" + camel;
}

// The ROS name of a DDS-free topic spec, validated with the middleware's rules.
std::string ros_name(const std::string& ns, const std::string& topic) {
  return core::dds_topic_name(ns, topic).substr(2);  // "rt/omni/x" -> "/omni/x"
}

}  // namespace

std::vector<RecordedTopic> namespace_topics(const std::string& ns) {
  std::vector<RecordedTopic> out;
  for (const char* t : {"reference", "measured_pose", "state_estimate", "wheel_command", "controller_status",
                        "ground_truth"}) {
    out.push_back({ros_name(ns, t), type_of_token(t)});
  }
  out.push_back({ros_name(ns, "clock"), "rosgraph_msgs/msg/Clock"});
  out.push_back({"/clock", "rosgraph_msgs/msg/Clock"});
  return out;
}

std::vector<RecordedTopic> standard_topics(const std::string& ns) {
  return {{ros_name(ns, "odom"), "nav_msgs/msg/Odometry"},
          {ros_name(ns, "reference_path"), "nav_msgs/msg/Path"},
          {ros_name(ns, "hardware_status"), "omni_msgs/msg/HardwareStatus"},
          {ros_name(ns, "cmd_vel"), "geometry_msgs/msg/Twist"}};
}

std::vector<RecordedTopic> graph_topics() {
  return {{"/tf", "tf2_msgs/msg/TFMessage"},
          {"/tf_static", "tf2_msgs/msg/TFMessage"},
          {"/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"}};
}

RecordedTopic parse_topic_spec(const std::string& spec) {
  RecordedTopic t;
  const auto colon = spec.find(':');
  t.ros_name = spec.substr(0, colon);
  if (t.ros_name.empty() || t.ros_name.front() != '/')
    throw std::invalid_argument("topic '" + spec + "' must be an absolute ROS name (/ns/topic)");
  t.ros_name = ros_name("", t.ros_name);  // validates
  if (colon != std::string::npos) {
    t.ros_type = spec.substr(colon + 1);
  } else {
    t.ros_type = type_of_token(t.ros_name.substr(t.ros_name.rfind('/') + 1));
    if (core::find_wire_type(t.ros_type) == nullptr) t.ros_type.clear();  // from discovery
    return t;
  }
  if (core::find_wire_type(t.ros_type) == nullptr) {
    std::string known;
    for (const auto& w : core::wire_types()) known += " " + w.ros_name;
    throw std::invalid_argument("topic '" + spec + "': type " + t.ros_type +
                                " is not a wire type (give NAME:TYPE with one of:" + known + ")");
  }
  return t;
}

std::string offered_qos_profiles_yaml(const std::vector<OfferedQos>& offers) {
  if (offers.empty()) return "[]";
  auto duration = [](int64_t ns, const char* indent) {
    int64_t sec = 9223372036LL, nsec = 854775807LL;  // RMW_DURATION_INFINITE
    if (ns > 0) sec = ns / 1000000000LL, nsec = ns % 1000000000LL;
    return std::string("\n") + indent + "sec: " + std::to_string(sec) + "\n" + indent + "nsec: " + std::to_string(nsec);
  };
  std::string y;
  for (const auto& q : offers) {
    if (!y.empty()) y += "\n";
    // rmw (Humble): reliability 1 RELIABLE, 2 BEST_EFFORT; durability 1 TRANSIENT_LOCAL,
    // 2 VOLATILE; liveliness 1 AUTOMATIC, 3 MANUAL_BY_TOPIC; history 3 UNKNOWN.
    y += "- history: 3\n  depth: 0\n  reliability: " + std::to_string(q.reliable ? 1 : 2) +
         "\n  durability: " + std::to_string(q.transient_local ? 1 : 2) + "\n  deadline:" +
         duration(q.deadline_ns, "    ") + "\n  lifespan:" + duration(0, "    ") +
         "\n  liveliness: " + std::to_string(q.liveliness_manual_by_topic ? 3 : 1) +
         "\n  liveliness_lease_duration:" + duration(q.liveliness_lease_ns, "    ") +
         "\n  avoid_ros_namespace_conventions: false";
  }
  return y;
}

namespace {

template <class T>
std::map<uint64_t, T> by_seq(const mcap::Recording& rec, const std::string& path, const std::string& topic,
                             const std::string& ros_type) {
  std::set<uint16_t> ids;
  for (const auto& [id, ch] : rec.channels) {
    if (ch.topic != topic) continue;
    auto s = rec.schemas.find(ch.schema_id);
    if (s == rec.schemas.end() || s->second.name != ros_type || ch.message_encoding != "cdr")
      throw mcap::McapError(path + ": channel " + topic + " is not " + ros_type + " in CDR");
    ids.insert(id);
  }
  if (ids.empty()) throw mcap::McapError(path + ": no channel " + topic + " in the recording");
  std::map<uint64_t, T> out;
  for (const auto& m : rec.messages) {
    if (ids.count(m.channel_id) == 0) continue;
    T msg;
    try {
      msg = core::from_cdr<T>(m.data.data(), m.data.size());
    } catch (const std::exception& e) {
      throw mcap::McapError(path + ": " + topic + " message " + std::to_string(m.sequence) + ": " + e.what());
    }
    out.emplace(msg.seq(), msg);  // keeps the first copy of a retransmitted seq
  }
  return out;
}

}  // namespace

std::vector<LogRow> rows_from_recording(const mcap::Recording& rec, const std::string& path, std::string ns) {
  if (ns.empty()) {
    std::vector<std::string> found;
    const std::string suffix = "/controller_status";
    for (const auto& [id, ch] : rec.channels) {
      if (ch.topic.size() > suffix.size() &&
          ch.topic.compare(ch.topic.size() - suffix.size(), suffix.size(), suffix) == 0) {
        found.push_back(ch.topic.substr(0, ch.topic.size() - suffix.size()));
      }
    }
    if (found.empty()) throw mcap::McapError(path + ": the recording has no */controller_status topic");
    if (found.size() > 1) {
      std::string list;
      for (const auto& f : found) list += " " + f;
      throw mcap::McapError(path + ": several namespaces (" + list.substr(1) + "); choose one with " + path +
                            ":NAMESPACE");
    }
    ns = found.front();
  }
  const auto refs = by_seq<omni_msgs::msg::Reference>(rec, path, ns + "/reference", "omni_msgs/msg/Reference");
  const auto ests =
      by_seq<omni_msgs::msg::StateEstimate>(rec, path, ns + "/state_estimate", "omni_msgs/msg/StateEstimate");
  const auto stats =
      by_seq<omni_msgs::msg::ControllerStatus>(rec, path, ns + "/controller_status", "omni_msgs/msg/ControllerStatus");
  const auto cmds =
      by_seq<omni_msgs::msg::WheelCommand>(rec, path, ns + "/wheel_command", "omni_msgs/msg/WheelCommand");
  std::vector<LogRow> rows;
  uint64_t expected = 0;
  for (const auto& [k, st] : stats) {
    if (k != expected)
      throw mcap::McapError(path + ": " + ns + "/controller_status jumps from seq " + std::to_string(expected) +
                            " to " + std::to_string(k) + " (messages missing from the recording)");
    ++expected;
    auto r = refs.find(k);
    auto e = ests.find(k);
    auto c = cmds.find(k);
    if (r == refs.end() || e == ests.end() || c == cmds.end())
      throw mcap::McapError(path + ": step " + std::to_string(k) + " of " + ns +
                            " lacks its reference, state_estimate or wheel_command");
    LogRow row{};
    row[col::t] = st.t();
    for (int i = 0; i < 3; ++i) {
      row[col::q + i] = e->second.q()[i];
      row[col::q_dot + i] = e->second.q_dot()[i];
      row[col::q_d + i] = r->second.q()[i];
      row[col::q_d_dot + i] = r->second.q_dot()[i];
      row[col::q_d_ddot + i] = r->second.q_ddot()[i];
      row[col::error + i] = st.q_err()[i];
      row[col::error_dot + i] = st.q_err_dot()[i];
      row[col::s + i] = st.s()[i];
      row[col::torque + i] = c->second.torque()[i];
      row[col::rpm + i] = c->second.wheel_speed_rpm()[i];
      row[col::d_hat + i] = st.d_hat()[i];
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace omni::bringup
