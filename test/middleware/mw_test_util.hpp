// Shared helpers for the middleware tests and the mw_peer child process.
#pragma once

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "omni/core/transport.hpp"

#include "../support/domain.hpp"

namespace omni::test {

// Every test process uses its own DDS domain (derived from its pid) so that
// concurrent test runs and other engineers' graphs on this machine can
// never cross-talk. The child process is given the parent's domain.
inline int test_domain_id() {
  return claim_domain();  // test/support/domain.hpp: a lock-claimed domain in [100, 230]
}

inline omni::core::ContextOptions test_options(const std::string& name, int domain = test_domain_id()) {
  omni::core::ContextOptions o;
  o.domain_id = domain;
  o.participant_name = name;
  // config/fastdds_loopback.xml (compile definition), unless the run asks for
  // another one (e.g. OMNI_FASTDDS_PROFILE=config/fastdds_udp_loopback.xml
  // to run the suite without shared memory / data sharing).
  const char* env = std::getenv("OMNI_FASTDDS_PROFILE");
  o.profile_file = env != nullptr && *env != '\0' ? env : OMNI_TEST_FASTDDS_PROFILE;
  return o;
}

// True when the run uses a profile with Fast DDS data sharing on
// (config/fastdds_datasharing.xml), where acknowledgments from data-sharing
// readers are not reliable with Fast DDS 2.9.1 (docs/design.md, "Zero copy and intra-process delivery").
inline bool data_sharing_profile() {
  const char* env = std::getenv("OMNI_FASTDDS_PROFILE");
  return env != nullptr && std::string(env).find("datasharing") != std::string::npos;
}

// Unique DDS topic per test process and test, so stale peers never match.
inline std::string unique_topic(const std::string& base) {
  return "rt/omni_test_" + std::to_string(::getpid()) + "/" + base;
}

inline uint64_t bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

// Values that a lossy path would change: negative zero, a subnormal, the
// extremes, an irrational, and index-dependent bits.
inline double tricky_double(uint64_t seq, int field, int i) {
  switch ((field + i) % 6) {
    case 0: return -0.0;
    case 1: return std::numeric_limits<double>::denorm_min() * static_cast<double>(seq + 1);
    case 2: return std::numeric_limits<double>::max() / static_cast<double>(i + 2);
    case 3: return -std::numeric_limits<double>::min();
    case 4: return std::acos(-1.0) * static_cast<double>(seq) + 0.1 * field;
    default: return 1.0 / 3.0 - static_cast<double>(i) * 1e-300;
  }
}

inline void fill3(std::array<double, 3>& a, uint64_t seq, int field) {
  for (int i = 0; i < 3; ++i) a[static_cast<size_t>(i)] = tricky_double(seq, field, i);
}

inline void fill_header(builtin_interfaces::msg::Time& stamp, uint64_t& seq_field, uint64_t seq) {
  stamp.sec(static_cast<int32_t>(-7 + static_cast<int64_t>(seq)));  // negative seconds are legal
  stamp.nanosec(static_cast<uint32_t>(999999999u - seq));
  seq_field = seq;
}

}  // namespace omni::test
