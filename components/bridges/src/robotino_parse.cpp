// The Robotino REST API's answers and the emulator's fault specs, parsed (no HTTP here:
// the HTTP client and server are in the omni_robotino_http module, see http_module.cpp).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "omni/hardware/robotino_emulator.hpp"
#include "omni/hardware/robotino_rest.hpp"

namespace omni::hardware {

// ------------------------------------------------------------------ parsing
namespace {
// A finite JSON number; null (how NaN serialises) or a non-number is not.
bool number_at(const nlohmann::json& a, size_t i, double* v, bool* non_finite) {
  if (a[i].is_null()) {
    *non_finite = true;
    return false;
  }
  if (!a[i].is_number()) return false;
  *v = a[i].get<double>();
  if (!std::isfinite(*v)) {
    *non_finite = true;
    return false;
  }
  return true;
}
}  // namespace

bool parse_odometry(const std::string& body, OdometryReading* out, bool* non_finite) {
  *non_finite = false;
  const auto j = nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_array() || j.size() != 7) return false;
  double v[7];
  bool ok = true;
  for (size_t i = 0; i < 7; ++i) ok = number_at(j, i, &v[i], non_finite) && ok;
  if (!ok) return false;
  if (v[6] < 0 || v[6] != std::floor(v[6])) return false;  // the counter is a whole number
  *out = {v[0], v[1], v[2], v[3], v[4], v[5], static_cast<uint64_t>(v[6])};
  return true;
}

bool parse_bumper(const std::string& body, bool* pressed) {
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("value") || !j["value"].is_boolean()) return false;
  *pressed = j["value"].get<bool>();
  return true;
}

bool parse_distances(const std::string& body, std::vector<double>* out, bool* non_finite) {
  *non_finite = false;
  const auto j = nlohmann::json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_array() || j.size() != 9) return false;
  std::vector<double> d(9);
  bool ok = true;
  for (size_t i = 0; i < 9; ++i) ok = number_at(j, i, &d[i], non_finite) && ok;
  if (!ok) return false;
  *out = std::move(d);
  return true;
}

EmulatorFault parse_emulator_fault(const std::string& spec) {
  EmulatorFault f;
  std::string head = spec;
  const auto at = spec.find('@');
  if (at != std::string::npos) {
    head = spec.substr(0, at);
    try {
      f.at = std::stod(spec.substr(at + 1));
    } catch (...) {
      throw std::invalid_argument("fault '" + spec + "': the time after @ is not a number");
    }
  }
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const auto c = head.find(':', start);
    parts.push_back(head.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  f.kind = parts[0];
  static const std::vector<std::string> kinds = {"latency", "drop",   "status500", "malformed",
                                                 "wrong_length", "nan", "bumper", "obstacle"};
  if (std::find(kinds.begin(), kinds.end(), f.kind) == kinds.end())
    throw std::invalid_argument("fault '" + spec +
                                "': kind must be latency|drop|status500|malformed|wrong_length|nan|bumper|obstacle");
  if (parts.size() > 1 && !parts[1].empty()) f.endpoint = parts[1];
  static const std::vector<std::string> endpoints = {"odometry", "omnidrive", "bumper", "distancesensorarray"};
  if (std::find(endpoints.begin(), endpoints.end(), f.endpoint) == endpoints.end())
    throw std::invalid_argument("fault '" + spec + "': endpoint must be odometry|omnidrive|bumper|distancesensorarray");
  if (parts.size() > 2) {
    try {
      f.count = std::stoi(parts[2]);
    } catch (...) {
      throw std::invalid_argument("fault '" + spec + "': count is not a number");
    }
    if (f.count < 1) throw std::invalid_argument("fault '" + spec + "': count must be >= 1");
  }
  if (parts.size() > 3) throw std::invalid_argument("fault '" + spec + "': expected kind[:endpoint[:count]][@time]");
  return f;
}

}  // namespace omni::hardware
