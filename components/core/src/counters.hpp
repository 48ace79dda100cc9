// Process-wide counters of the middleware (debug::serialize_calls, the per-topic write
// counters of debug::topic_write_counters, the first and last publish time).
#pragma once

#include "fastdds.hpp"

namespace omni::core::detail {

// --- serialisation counters (debug::serialize_calls) ------------------------
extern std::atomic<uint64_t> g_serialize_calls;
extern std::atomic<uint64_t> g_deserialize_calls;
extern std::atomic<uint64_t> g_loaned_writes;
extern std::atomic<int64_t> g_first_publish_ns;
extern std::atomic<int64_t> g_last_publish_ns;
// Samples this thread refused to decode (CountingPubSubType::deserialize): Fast DDS decodes
// a reader's samples on the thread that reads them, so a subscription takes the difference
// around its reads (SubscriptionImpl::on_data_available). No lock, no atomic. (A function's
// static, constant-initialised: no TLS init call, which GCC's LTO turned into a call to
// address 0 for an extern thread_local.)
inline uint64_t& thread_malformed_samples() {
  static thread_local uint64_t n = 0;
  return n;
}
inline void note_publish_time() {
  const int64_t t =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  int64_t zero = 0;
  if (g_first_publish_ns.load(std::memory_order_relaxed) == 0)
    g_first_publish_ns.compare_exchange_strong(zero, t, std::memory_order_relaxed);
  g_last_publish_ns.store(t, std::memory_order_relaxed);
}

// Per-topic write counters (debug::topic_write_counters); one entry per DDS
// topic name for the life of the process, shared by its publishers.
struct TopicCounters {
  std::atomic<uint64_t> published{0};
  std::atomic<uint64_t> dds_loaned{0};
  std::atomic<uint64_t> dds_serialized{0};
  std::atomic<uint64_t> intra_only{0};
};
std::shared_ptr<TopicCounters> topic_counters(const std::string& topic);

// --- plain types ---------------------------------------------------------------
//

}  // namespace omni::core::detail
