// ROS 2 conventions for omni recordings; see mcap_ros.hpp.
#include "mcap_ros.hpp"

#include <cctype>
#include <cstring>
#include <regex>
#include <set>
#include <stdexcept>

#include <functional>
#include <mutex>

#include "omni/core/transport.hpp"

namespace omni::bringup {

using scenario::LogRow;
namespace col = scenario::col;

namespace detail {
// Generated at configure time from idl/*/msg/*.idl (bringup/CMakeLists.txt):
// "pkg/msg/Type" -> the file's text.
const std::map<std::string, std::string>& idl_texts();
// Generated at build time by cmake/idl_to_msg.py: "pkg/msg/Type" -> its .msg text.
const std::map<std::string, std::string>& msg_texts();
}  // namespace detail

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

std::string ros_type_of_dds(const std::string& dds_type) {
  static const std::regex form(R"(^([A-Za-z0-9_]+)::msg::dds_::([A-Za-z0-9_]+)_$)");
  std::smatch m;
  if (!std::regex_match(dds_type, m, form)) return "";
  return m[1].str() + "/msg/" + m[2].str();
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

std::string ros2idl_schema(const std::string& ros_type) {
  const auto& texts = detail::idl_texts();
  auto text_of = [&](const std::string& type) -> const std::string& {
    auto it = texts.find(type);
    if (it == texts.end()) throw std::invalid_argument("no IDL for " + type + " in idl/");
    return it->second;
  };
  // Dependencies in the order they are first included (depth first), each once.
  std::vector<std::string> order;
  std::set<std::string> seen{ros_type};
  std::vector<std::string> todo{ros_type};
  while (!todo.empty()) {
    const std::string cur = todo.back();
    todo.pop_back();
    const std::string& text = text_of(cur);
    size_t pos = 0;
    std::vector<std::string> found;
    while ((pos = text.find("#include \"", pos)) != std::string::npos) {
      pos += 10;
      const auto end = text.find('"', pos);
      std::string inc = text.substr(pos, end - pos);  // "builtin_interfaces/msg/Time.idl"
      if (inc.size() > 4 && inc.compare(inc.size() - 4, 4, ".idl") == 0) inc.resize(inc.size() - 4);
      if (seen.insert(inc).second) found.push_back(inc);
      pos = end;
    }
    for (auto it = found.rbegin(); it != found.rend(); ++it) todo.push_back(*it);
    for (const auto& f : found) order.push_back(f);
  }
  std::string schema = text_of(ros_type);
  for (const auto& dep : order) {
    schema += "\n" + std::string(80, '=') + "\nIDL: " + dep + "\n" + text_of(dep);
  }
  return schema;
}

namespace {

const std::string& msg_text(const std::string& type) {
  const auto& texts = detail::msg_texts();
  auto it = texts.find(type);
  if (it == texts.end()) throw std::invalid_argument("no .msg for " + type + " (generated from idl/)");
  return it->second;
}

// "pkg/Type" -> "pkg/msg/Type"
std::string full_name(const std::string& msg_name) {
  const auto slash = msg_name.find('/');
  return msg_name.substr(0, slash) + "/msg/" + msg_name.substr(slash + 1);
}

// The message types a .msg text's fields use ("pkg/Type"), sorted, as rosbag2 finds them.
std::set<std::string> msg_dependencies(const std::string& text) {
  static const std::regex field(R"((?:^|\n)\s*([a-zA-Z0-9_]+/[a-zA-Z0-9_]+)(?:\[[^\]]*\])?\s+)");
  std::set<std::string> deps;
  for (std::sregex_iterator it(text.begin(), text.end(), field), end; it != end; ++it) deps.insert((*it)[1]);
  return deps;
}

// The first field of a .msg text: {type, is_array}.
std::pair<std::string, bool> first_field(const std::string& text) {
  size_t pos = 0;
  while (pos < text.size()) {
    const auto eol = text.find('\n', pos);
    std::string line = text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    pos = eol == std::string::npos ? text.size() : eol + 1;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    std::string type = line.substr(b, line.find_first_of(" \t", b) - b);
    if (line.find('=') != std::string::npos) continue;  // a constant
    const auto br = type.find('[');
    return {type.substr(0, br), br != std::string::npos};
  }
  return {"", false};
}

bool starts_with_stamp(const std::string& ros_type) {
  const auto [t, array] = first_field(msg_text(ros_type));
  return !array && (t == "builtin_interfaces/Time" || t == "std_msgs/Header");
}

}  // namespace

std::string ros2msg_schema(const std::string& ros_type) {
  std::set<std::string> seen;
  std::function<std::string(const std::string&)> append = [&](const std::string& type) {
    std::string text = msg_text(type);
    for (const auto& dep : msg_dependencies(text)) {
      if (!seen.insert(dep).second) continue;
      text += "\n" + std::string(80, '=') + "\nMSG: " + dep + "\n" + append(full_name(dep));
    }
    return text;
  };
  return append(ros_type);
}

std::string schema_text(const std::string& ros_type, const std::string& encoding) {
  if (encoding == "ros2msg") return ros2msg_schema(ros_type);
  if (encoding == "ros2idl") return ros2idl_schema(ros_type);
  throw std::invalid_argument("schema encoding '" + encoding + "' is not one of ros2msg, ros2idl");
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

int64_t leading_stamp_ns(const std::string& ros_type, const uint8_t* cdr, size_t size) {
  static std::map<std::string, int> layout;  // 0 none, 1 stamp first, 2 sequence of stamped first
  static std::mutex m;
  int kind = 0;
  {
    std::lock_guard<std::mutex> lk(m);
    auto it = layout.find(ros_type);
    if (it == layout.end()) {
      const auto [t, array] = first_field(msg_text(ros_type));
      if (!array && (t == "builtin_interfaces/Time" || t == "std_msgs/Header")) kind = 1;
      else if (array && t.find('/') != std::string::npos && starts_with_stamp(full_name(t))) kind = 2;
      it = layout.emplace(ros_type, kind).first;
    }
    kind = it->second;
  }
  if (kind == 0) return -1;
  const size_t at = kind == 1 ? 4 : 8;  // after the encapsulation header (and a sequence's length)
  if (size < at + 8 || (cdr[1] & 1) == 0) return -1;  // little endian only (what Fast DDS writes here)
  if (kind == 2) {
    uint32_t n = 0;
    std::memcpy(&n, cdr + 4, 4);
    if (n == 0) return -1;
  }
  int32_t sec = 0;
  uint32_t nsec = 0;
  std::memcpy(&sec, cdr + at, 4);
  std::memcpy(&nsec, cdr + at + 4, 4);
  if (sec < 0) return -1;
  return static_cast<int64_t>(sec) * 1000000000LL + nsec;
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
