// The known payload of the capture test: a double whose 8 bytes (little endian, as
// plain CDR carries it) appear three times in a row in every marked Reference sample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace omni::test {

constexpr double kMarker = 31337.123456789;

// Occurrences of three consecutive kMarker doubles in [data, data + size).
inline size_t count_marker(const uint8_t* data, size_t size) {
  uint8_t pattern[24];
  for (int i = 0; i < 3; ++i) std::memcpy(pattern + 8 * i, &kMarker, 8);
  size_t n = 0;
  for (size_t i = 0; i + sizeof pattern <= size; ++i)
    if (data[i] == pattern[0] && std::memcmp(data + i, pattern, sizeof pattern) == 0) {
      ++n;
      i += sizeof pattern - 1;
    }
  return n;
}

}  // namespace omni::test
