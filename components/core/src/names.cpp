// ROS 2 names on DDS: rcl/rmw topic name validation and the rt/ prefix.
#include "transport_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {

// ---------------------------------------------------------------------------
// Names (the rules of rcl/rmw topic name validation, minus substitutions and
// private '~' names, which need a node name we do not have here).

namespace {

constexpr size_t kMaxRosNameLength = 247;  // RMW_TOPIC_MAX_NAME_LENGTH: 255 minus rmw_fastrtps' prefix room

// Validates `/`-separated tokens of `name` starting at `begin`; `what` is for the message.
void validate_tokens(const std::string& name, size_t begin, const char* what) {
  if (begin >= name.size()) throw std::invalid_argument(std::string(what) + " '" + name + "' is empty");
  size_t token_start = begin;
  for (size_t i = begin; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '/') {
      if (i == token_start) {
        throw std::invalid_argument(std::string(what) + " '" + name +
                                    "' has an empty token ('//' or a trailing '/')");
      }
      if (std::isdigit(static_cast<unsigned char>(name[token_start]))) {
        throw std::invalid_argument(std::string(what) + " '" + name + "' has a token starting with a digit");
      }
      token_start = i + 1;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!(std::isalnum(c) || c == '_')) {
      throw std::invalid_argument(std::string(what) + " '" + name + "' contains '" + name[i] +
                                  "' (allowed: A-Z a-z 0-9 _ /)");
    }
  }
}

}  // namespace

std::string dds_topic_name(const std::string& ns, const std::string& topic) {
  if (topic.empty()) throw std::invalid_argument("topic name is empty");
  std::string full;
  if (topic.front() == '/') {
    full = topic;  // absolute: the namespace does not apply (e.g. /clock)
  } else {
    if (!ns.empty() && ns != "/") {
      if (ns.front() != '/') throw std::invalid_argument("namespace '" + ns + "' is not absolute");
      validate_tokens(ns, 1, "namespace");
      full = ns + "/" + topic;
    } else {
      full = "/" + topic;
    }
  }
  validate_tokens(full, 1, "topic");
  if (full.size() > kMaxRosNameLength) {
    throw std::invalid_argument("topic '" + full + "' is longer than " + std::to_string(kMaxRosNameLength));
  }
  return "rt" + full;
}

}  // namespace omni::core
