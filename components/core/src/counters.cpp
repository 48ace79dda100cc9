// The process-wide counters of debug:: (serialisations, loaned writes, per-topic writes).
#include "transport_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {

// ---------------------------------------------------------------------------
// debug hooks

namespace debug {
uint64_t serialize_calls() { return detail::g_serialize_calls.load(); }
uint64_t deserialize_calls() { return detail::g_deserialize_calls.load(); }
uint64_t loaned_writes() { return detail::g_loaned_writes.load(); }
}  // namespace debug

namespace detail {

std::atomic<uint64_t> g_serialize_calls{0};
std::atomic<uint64_t> g_deserialize_calls{0};
std::atomic<uint64_t> g_loaned_writes{0};
std::atomic<int64_t> g_first_publish_ns{0};
std::atomic<int64_t> g_last_publish_ns{0};

namespace {
std::mutex g_topic_counters_mutex;
std::map<std::string, std::shared_ptr<TopicCounters>>& topic_counter_map() {
  static auto* m = new std::map<std::string, std::shared_ptr<TopicCounters>>();  // never destroyed: used at exit
  return *m;
}
}  // namespace

std::shared_ptr<TopicCounters> topic_counters(const std::string& topic) {
  std::lock_guard<std::mutex> lk(g_topic_counters_mutex);
  auto& slot = topic_counter_map()[topic];
  if (!slot) slot = std::make_shared<TopicCounters>();
  return slot;
}
}  // namespace detail

namespace debug {
int64_t first_publish_steady_ns() { return detail::g_first_publish_ns.load(); }
int64_t last_publish_steady_ns() { return detail::g_last_publish_ns.load(); }

std::vector<TopicWriteCounters> topic_write_counters() {
  std::lock_guard<std::mutex> lk(detail::g_topic_counters_mutex);
  std::vector<TopicWriteCounters> out;
  for (const auto& [topic, c] : detail::topic_counter_map()) {
    TopicWriteCounters t;
    t.topic = topic;
    t.published = c->published.load();
    t.dds_loaned = c->dds_loaned.load();
    t.dds_serialized = c->dds_serialized.load();
    t.intra_only = c->intra_only.load();
    out.push_back(std::move(t));
  }
  return out;
}

std::string format_counters() {
  std::string s;
  for (const auto& t : topic_write_counters()) {
    s += "omni-counters topic=" + t.topic + " published=" + std::to_string(t.published) +
         " loaned=" + std::to_string(t.dds_loaned) + " serialized=" + std::to_string(t.dds_serialized) +
         " intra_only=" + std::to_string(t.intra_only) + "\n";
  }
  s += "omni-counters total serialize=" + std::to_string(serialize_calls()) +
       " deserialize=" + std::to_string(deserialize_calls()) + " loaned=" + std::to_string(loaned_writes()) + "\n";
  return s;
}
}  // namespace debug

}  // namespace omni::core
