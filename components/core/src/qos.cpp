// QoS: the presets of the control path, sensors and realtime graphs, their checks, and their
// translation into Fast DDS writer and reader QoS.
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
// QoS

QosProfile control_path_qos() {
  QosProfile q;
  q.reliability = QosProfile::Reliability::Reliable;
  q.durability = QosProfile::Durability::Volatile;
  q.depth = 1000;
  return q;
}

QosProfile sensor_qos() {
  QosProfile q;
  q.reliability = QosProfile::Reliability::BestEffort;
  q.durability = QosProfile::Durability::Volatile;
  q.depth = 10;
  return q;
}

QosProfile realtime_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds liveliness_lease) {
  QosProfile q = control_path_qos();
  q.deadline = deadline;
  q.liveliness = QosProfile::Liveliness::Automatic;
  q.liveliness_lease = liveliness_lease;
  return q;
}

namespace detail {

int64_t now_ns() {
  // system_clock, like the source timestamps Fast DDS puts on samples, so the
  // two paths' MessageInfo timestamps are comparable.
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

uint64_t guid_hash(const rtps::GUID_t& guid) {
  // FNV-1a over the 16 GUID bytes: stable, and identical for a writer whether
  // its sample came intra-process or over DDS.
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const unsigned char* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ULL;
    }
  };
  mix(guid.guidPrefix.value, rtps::GuidPrefix_t::size);
  mix(guid.entityId.value, rtps::EntityId_t::size);
  return h;
}

// --- QoS mapping -------------------------------------------------------------

void validate_qos(const QosProfile& qos) {
  if (qos.depth < 1) throw std::invalid_argument("omni::core: QoS depth must be >= 1");
  if (qos.deadline.count() < 0) throw std::invalid_argument("omni::core: QoS deadline must be >= 0 (0: infinite)");
  if (qos.liveliness_lease.count() < 0)
    throw std::invalid_argument("omni::core: QoS liveliness lease must be >= 0 (0: infinite)");
  if (qos.liveliness_lease.count() > 0 && qos.liveliness_lease < std::chrono::milliseconds(1))
    throw std::invalid_argument("omni::core: QoS liveliness lease must be >= 1 ms");
}

namespace {
// 0 -> infinite, else seconds + nanoseconds.
Duration_t duration_of(std::chrono::nanoseconds d) {
  if (d.count() == 0) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(static_cast<int32_t>(d.count() / 1000000000LL), static_cast<uint32_t>(d.count() % 1000000000LL));
}
// DEADLINE and LIVELINESS of either end (the policies are the same types).
template <class Q>
void set_deadline_and_liveliness(Q& q, const QosProfile& qos, bool writer) {
  q.deadline().period = duration_of(qos.deadline);
  q.liveliness().kind = qos.liveliness == QosProfile::Liveliness::ManualByTopic ? dds::MANUAL_BY_TOPIC_LIVELINESS_QOS
                                                                               : dds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration_of(qos.liveliness_lease);
  // A writer's automatic assertions (Fast DDS's WLP, participant-wide) every lease / 4:
  // three may be lost or late before a reader declares it not alive.
  q.liveliness().announcement_period =
      writer && qos.liveliness_lease.count() > 0 ? duration_of(qos.liveliness_lease / 4) : eprosima::fastrtps::c_TimeInfinite;
}
// Samples (payloads and cache changes) reserved when an endpoint is created. A profile
// that asks for PREALLOCATED_MEMORY_MODE (config/fastdds_realtime.xml) gets the whole
// KEEP_LAST depth up front, so the history never grows (allocates) while it fills;
// otherwise up to 16, grown on demand.
int32_t preallocated_samples(rtps::MemoryManagementPolicy_t policy, int depth) {
  // Growing pools start with 16 cache changes and payloads (they grow on demand): every
  // endpoint used to reserve 100, which a container's start-up paid in page faults
  // (~240 of them for the paper's four components: 49.0 -> 45.6 ms for the whole
  // command, perf stat -r 8), although a lockstep or realtime hop has one or two in flight.
  return policy == rtps::PREALLOCATED_MEMORY_MODE ? depth : std::min(depth, 16);
}
Duration_t ms(int32_t milliseconds) {
  return Duration_t(milliseconds / 1000, static_cast<uint32_t>(milliseconds % 1000) * 1000000u);
}
}  // namespace

dds::DataWriterQos make_writer_qos(dds::Publisher* publisher, const QosProfile& qos) {
  validate_qos(qos);
  // Start from the publisher's defaults so XML data_writer profiles (e.g.
  // data sharing off in fastdds_udp_loopback.xml) still apply.
  dds::DataWriterQos w = publisher->get_default_datawriter_qos();
  if (qos.payloads_on_demand) w.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  w.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  w.history().depth = qos.depth;
  w.resource_limits().max_instances = 1;  // no @key: one instance per topic
  w.resource_limits().max_samples_per_instance = qos.depth;
  w.resource_limits().max_samples = qos.depth;
  w.resource_limits().allocated_samples = preallocated_samples(w.endpoint().history_memory_policy, qos.depth);
  w.reliability().kind = qos.reliability == QosProfile::Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                              : dds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind = qos.durability == QosProfile::Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                                  : dds::VOLATILE_DURABILITY_QOS;
  // Synchronous: write() puts the sample on the transport on the caller's
  // thread; no extra hop through the async flow-controller thread.
  w.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // Fast DDS defaults (3 s heartbeat) make a single lost datagram cost
  // seconds; at 400 Hz control rates a lost sample must be repaired within a
  // few periods. Heartbeat 50 ms, immediate NACK response.
  w.reliable_writer_qos().times.heartbeatPeriod = ms(50);
  w.reliable_writer_qos().times.nackResponseDelay = ms(0);
  // NACK suppression 5 ms, not 0: Fast DDS restarts this timer at every write to a remote
  // reader, and at 0 it fired at once, waking the event thread (and its locks) after every
  // sample: half of a four-process lockstep run's context switches (14,095 -> 4,580, CPU
  // 419 -> 296 ms) and 4-15 us per hop. The cost: a NACK that comes within 5 ms of the
  // sample's sending is ignored, and the next heartbeat (on a later sample, or the 50 ms
  // periodic one) brings it again; a lost sample is repaired up to ~5 ms later than before.
  w.reliable_writer_qos().times.nackSupressionDuration = ms(5);
  w.reliable_writer_qos().times.initialHeartbeatDelay = ms(0);
  set_deadline_and_liveliness(w, qos, /*writer=*/true);
  return w;
}

dds::DataReaderQos make_reader_qos(dds::Subscriber* subscriber, const QosProfile& qos) {
  validate_qos(qos);
  dds::DataReaderQos r = subscriber->get_default_datareader_qos();
  if (qos.payloads_on_demand) r.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  r.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = qos.depth;
  r.resource_limits().max_instances = 1;
  r.resource_limits().max_samples_per_instance = qos.depth;
  r.resource_limits().max_samples = qos.depth;
  r.resource_limits().allocated_samples = preallocated_samples(r.endpoint().history_memory_policy, qos.depth);
  r.reliability().kind = qos.reliability == QosProfile::Reliability::Reliable ? dds::RELIABLE_RELIABILITY_QOS
                                                                              : dds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind = qos.durability == QosProfile::Durability::TransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                                  : dds::VOLATILE_DURABILITY_QOS;
  // Answer heartbeats promptly (default 5 ms / 70 ms) for the same reason.
  r.reliable_reader_qos().times.heartbeatResponseDelay = ms(0);
  r.reliable_reader_qos().times.initialAcknackDelay = ms(0);
  set_deadline_and_liveliness(r, qos, /*writer=*/false);
  return r;
}

}  // namespace detail

}  // namespace omni::core
