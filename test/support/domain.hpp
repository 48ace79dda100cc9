// A DDS domain of the test's own. ctest runs tests in parallel; two tests on one domain
// would see each other's topics. Each test process claims a domain from [100, 230] with an
// advisory lock file, held until the process exits, and gives it to its children through
// ROS_DOMAIN_ID. (Domains below 100 are left to tests that set a fixed one.)
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <map>
#include <string>

namespace omni::test {

// `slot` > 0 claims further domains, for a test that runs several graphs side by side.
inline int claim_domain(int slot = 0) {
  static std::map<int, int> claimed_by_slot;
  auto found = claimed_by_slot.find(slot);
  if (found != claimed_by_slot.end()) return found->second;
  int& claimed = claimed_by_slot[slot];
  if (const char* env = std::getenv("OMNI_TEST_DOMAIN_ID"); env && slot == 0) return claimed = std::atoi(env);
  constexpr int kFirst = 100, kCount = 131;
  const int start = static_cast<int>(::getpid() % kCount);
  for (int i = 0; i < kCount; ++i) {
    const int domain = kFirst + (start + i) % kCount;
    const std::string path = "/tmp/omni-test-domain-" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return claimed = domain;  // fd stays open: the lock lives with us
    ::close(fd);
  }
  return claimed = kFirst + start;  // every lock taken: fall back to the pid's
}

}  // namespace omni::test
