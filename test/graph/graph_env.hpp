#pragma once

#include <atomic>
#include <string>
#include <unistd.h>

namespace omni::test {

// Environment for a graph run: the loopback profile and a DDS domain of its own (per test
// process and call), so parallel tests never see each other's topics.
inline std::string graph_env() {
  static std::atomic<int> counter{0};
  const int domain = 100 + (static_cast<int>(::getpid()) * 7 + counter++) % 120;
  return "OMNI_FASTDDS_PROFILE='" + std::string(OMNI_LOOPBACK_PROFILE) + "' ROS_DOMAIN_ID=" + std::to_string(domain) + " ";
}

}  // namespace omni::test
