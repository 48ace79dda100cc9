// SHA-256 (FIPS 180-4) of a byte string, as lowercase hex. Small and dependency-free: the
// study names what a run was computed from by hashes of canonical texts (scenario_fingerprint.hpp),
// and the scenario layer links no crypto library.
#pragma once

#include <string>

namespace omni::bringup {

// 64 hex digits.
std::string sha256_hex(const std::string& data);

}  // namespace omni::bringup
