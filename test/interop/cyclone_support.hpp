// What the Cyclone DDS test programs of test/interop share: failure counting, return-code
// checks, GUIDs as hex, and a RELIABLE reader of a topic.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dds/dds.h"

namespace omni::test::cyclone {

inline int failures = 0;
inline void fail(const std::string& what) {
  std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  ++failures;
}
inline void check(dds_return_t rc, const char* what) {
  if (rc < 0) {
    std::fprintf(stderr, "ERROR: %s: %s\n", what, dds_strretcode(rc));
    std::exit(2);
  }
}
inline std::string hex(const uint8_t* p, size_t n) {
  std::string s;
  char b[4];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
  }
  return s;
}
// RELIABLE, TRANSIENT_LOCAL or VOLATILE. keep_all: KEEP_ALL (keyless ros_discovery_info: one
// instance shared by every participant's writer, so no announcement replaces another before
// it is read); else KEEP_LAST 1.
inline dds_entity_t reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* name, bool transient_local,
                           bool keep_all = true) {
  const dds_entity_t tp = dds_create_topic(pp, desc, name, nullptr, nullptr);
  check(tp, name);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q, transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (keep_all) {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  }
  const dds_entity_t rd = dds_create_reader(pp, tp, q, nullptr);
  dds_delete_qos(q);
  check(rd, "dds_create_reader");
  return rd;
}

}  // namespace omni::test::cyclone
