// The interface texts of the wire types; see interfaces.hpp.
#include "omni/core/interfaces.hpp"

#include <cstring>
#include <functional>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace omni::core {

namespace detail {
// Generated at build time from idl/*/msg/*.idl by cmake/idl_to_msg.py
// (components/core/CMakeLists.txt): "pkg/msg/Type" -> the IDL text, and -> its .msg text.
const std::map<std::string, std::string>& idl_texts();
const std::map<std::string, std::string>& msg_texts();
}  // namespace detail

const std::map<std::string, std::string>& idl_texts() { return detail::idl_texts(); }
const std::map<std::string, std::string>& msg_texts() { return detail::msg_texts(); }

std::string ros_type_of_dds(const std::string& dds_type) {
  static const std::regex form(R"(^([A-Za-z0-9_]+)::msg::dds_::([A-Za-z0-9_]+)_$)");
  std::smatch m;
  if (!std::regex_match(dds_type, m, form)) return "";
  return m[1].str() + "/msg/" + m[2].str();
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

}  // namespace omni::core
