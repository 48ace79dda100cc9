#pragma once

#include <string>

#include "../support/domain.hpp"

namespace omni::test {

// Environment for a graph run: the loopback profile and the test's own DDS domain, so
// parallel tests never see each other's topics (a test's graphs run one after the other,
// or side by side in different namespaces).
inline std::string graph_env(int slot = 0) {
  const int domain = claim_domain(slot);
  return "OMNI_FASTDDS_PROFILE='" + std::string(OMNI_LOOPBACK_PROFILE) + "' ROS_DOMAIN_ID=" + std::to_string(domain) + " ";
}

}  // namespace omni::test
