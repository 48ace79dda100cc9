// The domain's endpoints as DDS discovery reports them (ContextOptions::observe_graph):
// what `omni-topic list`, `omni-topic info` and `omni-echo` read, as ROS 2's graph cache.
// The discovery listener (participant.cpp) calls these on Fast DDS's discovery threads, with
// Fast DDS's own locks held: they take only observed_mutex, a leaf lock.
#include "transport_impl.hpp"

namespace omni::core {
namespace detail {
namespace {

template <class Qos>
QosProfile announced_qos(const Qos& q) {
  QosProfile p;
  p.depth = 0;  // not announced
  p.reliability = q.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS ? QosProfile::Reliability::Reliable
                                                                        : QosProfile::Reliability::BestEffort;
  p.durability = q.m_durability.kind == dds::VOLATILE_DURABILITY_QOS ? QosProfile::Durability::Volatile
                                                                     : QosProfile::Durability::TransientLocal;
  auto to_ns = [](const eprosima::fastrtps::Duration_t& d) -> std::chrono::nanoseconds {
    if (d == eprosima::fastrtps::c_TimeInfinite) return std::chrono::nanoseconds{0};
    return std::chrono::seconds{d.seconds} + std::chrono::nanoseconds{d.nanosec};
  };
  p.deadline = to_ns(q.m_deadline.period);
  p.liveliness = q.m_liveliness.kind == dds::MANUAL_BY_TOPIC_LIVELINESS_QOS ? QosProfile::Liveliness::ManualByTopic
                                                                            : QosProfile::Liveliness::Automatic;
  p.liveliness_lease = to_ns(q.m_liveliness.lease_duration);
  return p;
}

Gid participant_gid(const rtps::GuidPrefix_t& prefix) {
  return gid_of(rtps::GUID_t(prefix, rtps::c_EntityId_RTPSParticipant));
}

template <class Info>
void record(ContextCore& core, const Info& info, bool is_writer, bool gone) {
  const Gid gid = gid_of(info.info.guid());
  std::lock_guard<std::mutex> lk(core.observed_mutex);
  if (gone) {
    core.observed.erase(gid);
    return;
  }
  DiscoveredEndpoint& e = core.observed[gid];
  e.dds_topic = info.info.topicName().to_string();
  e.dds_type = info.info.typeName().to_string();
  e.is_writer = is_writer;
  e.gid = gid;
  e.participant = participant_gid(info.info.guid().guidPrefix);
  e.qos = announced_qos(info.info.m_qos);
}

}  // namespace

void ContextCore::observe_writer(const rtps::WriterDiscoveryInfo& info) {
  record(*this, info, true, info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
}

void ContextCore::observe_reader(const rtps::ReaderDiscoveryInfo& info) {
  record(*this, info, false, info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
}

void ContextCore::observe_participant(const rtps::ParticipantDiscoveryInfo& info) {
  if (info.status != rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT &&
      info.status != rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT)
    return;
  const Gid gone = participant_gid(info.info.m_guid.guidPrefix);
  std::lock_guard<std::mutex> lk(observed_mutex);
  for (auto it = observed.begin(); it != observed.end();) it = it->second.participant == gone ? observed.erase(it) : ++it;
}

}  // namespace detail

std::vector<DiscoveredEndpoint> Context::discovered_endpoints() const {
  std::vector<DiscoveredEndpoint> out;
  {
    std::lock_guard<std::mutex> lk(core_->observed_mutex);
    out.reserve(core_->observed.size());
    for (const auto& [gid, e] : core_->observed) out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const DiscoveredEndpoint& a, const DiscoveredEndpoint& b) {
    return a.dds_topic < b.dds_topic;
  });
  return out;
}

}  // namespace omni::core
