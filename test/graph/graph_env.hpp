#pragma once

#include <cstdio>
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

// A raw writer (raw_wire_writer: three participants in one process) used to miss the graph's
// endpoints in 8 of 26 runs: its participants deadlocked each other (docs/design.md,
// "Two participants in one process deadlock"), which the middleware now prevents (18 of 18
// runs matched, 8 of them under a CPU hog). A run in which the raw writer still could not send
// its attacks proves nothing about the graph: the tests run it again, at most `attempts` times
// in all (3; 2 for a minute-long fuzz), and print each retry.
inline bool raw_writer_missed_the_graph(bool missed, int attempt, int attempts = 3) {
  if (!missed) return false;
  std::printf("attempt %d: the raw writer's endpoints were not matched with the graph's (Fast DDS discovery); %s\n",
              attempt, attempt < attempts ? "running again" : "giving up");
  return attempt < attempts;
}

}  // namespace omni::test
