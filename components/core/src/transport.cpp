// Non-template parts of the middleware: names, QoS, the Context (participant
// + executor). Template endpoint code is in transport_impl.hpp and is
// instantiated per message type in message_types.cpp.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <typeinfo>
#include <utility>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPFinder.h>
#include <fastrtps/utils/md5.h>
#include <unistd.h>

#include "omni/core/security.hpp"
#include "transport_impl.hpp"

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

// ---------------------------------------------------------------------------
// Names (the rules of rcl/rmw topic name validation, minus substitutions and
// private '~' names, which need a node name we do not have here).

namespace {

constexpr size_t kMaxRosNameLength = 247;  // RMW_TOPIC_MAX_NAME_LENGTH: 255 minus rmw_fastrtps' prefix room

// Validates `/`-separated tokens of `name` starting at `begin`; `what` is for the message.
void validate_tokens(const std::string& name, size_t begin, const char* what) {
  if (begin >= name.size()) throw std::invalid_argument(std::string(what) + " '" + name + "' is empty");
  size_t token_start = begin;
  for (size_t i = begin; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '/') {
      if (i == token_start) {
        throw std::invalid_argument(std::string(what) + " '" + name +
                                    "' has an empty token ('//' or a trailing '/')");
      }
      if (std::isdigit(static_cast<unsigned char>(name[token_start]))) {
        throw std::invalid_argument(std::string(what) + " '" + name + "' has a token starting with a digit");
      }
      token_start = i + 1;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!(std::isalnum(c) || c == '_')) {
      throw std::invalid_argument(std::string(what) + " '" + name + "' contains '" + name[i] +
                                  "' (allowed: A-Z a-z 0-9 _ /)");
    }
  }
}

}  // namespace

std::string dds_topic_name(const std::string& ns, const std::string& topic) {
  if (topic.empty()) throw std::invalid_argument("topic name is empty");
  std::string full;
  if (topic.front() == '/') {
    full = topic;  // absolute: the namespace does not apply (e.g. /clock)
  } else {
    if (!ns.empty() && ns != "/") {
      if (ns.front() != '/') throw std::invalid_argument("namespace '" + ns + "' is not absolute");
      validate_tokens(ns, 1, "namespace");
      full = ns + "/" + topic;
    } else {
      full = "/" + topic;
    }
  }
  validate_tokens(full, 1, "topic");
  if (full.size() > kMaxRosNameLength) {
    throw std::invalid_argument("topic '" + full + "' is longer than " + std::to_string(kMaxRosNameLength));
  }
  return "rt" + full;
}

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

// --- ContextCore -------------------------------------------------------------

namespace {

int resolve_domain_id(int requested) {
  if (requested >= 0) return requested;
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end == nullptr || *end != '\0' || v < 0 || v > 232) {
      throw std::invalid_argument(std::string("ROS_DOMAIN_ID='") + env + "' is not a domain id in [0, 232]");
    }
    return static_cast<int>(v);
  }
  return 0;
}

// How long an idle executor polls before it blocks (ContextOptions::executor_spin_us).
constexpr int kDefaultExecutorSpinUs = 0;

int resolve_spin_us(int requested) {
  if (requested >= 0) return requested;
  if (const char* env = std::getenv("OMNI_EXECUTOR_SPIN_US"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end == nullptr || *end != '\0' || v < 0 || v > 1000000) {
      throw std::invalid_argument(std::string("OMNI_EXECUTOR_SPIN_US='") + env + "' is not a number of microseconds in [0, 1000000]");
    }
    return static_cast<int>(v);
  }
  return kDefaultExecutorSpinUs;
}

// ContextOptions' -1 ("from the environment") for a two-valued option (dispatch_on_receive:
// OMNI_DISPATCH, writers_on_demand: OMNI_DDS_WRITERS): env `name` unset or empty ->
// `fallback`, `off` -> false, `on` -> true, anything else std::invalid_argument naming the
// variable and both values.
bool resolve_env_choice(int requested, const char* name, const char* off, const char* on, bool fallback) {
  if (requested >= 0) return requested != 0;
  const char* env = std::getenv(name);
  if (env == nullptr || *env == '\0') return fallback;
  if (std::strcmp(env, off) == 0) return false;
  if (std::strcmp(env, on) == 0) return true;
  throw std::invalid_argument(std::string(name) + "='" + env + "' is not '" + off + "' or '" + on + "'");
}

// The participant's listener: remote readers for writers on demand, every remote endpoint
// for ContextOptions::observe_graph, and the start gates it
// forwards to, OMNI_WAIT_FOR_READERS (raw_transport.cpp) and OMNI_LAUNCH_BARRIER
// (launch_barrier.cpp). Fast DDS calls it on its discovery threads with its own locks held:
// it only records and wakes the demand thread.
class DiscoveryListener : public dds::DomainParticipantListener {
 public:
  DiscoveryListener(ContextCore& core, std::vector<dds::DomainParticipantListener*> gates)
      : core_(core), gates_(std::move(gates)) {}
  void on_participant_discovery(dds::DomainParticipant* p, rtps::ParticipantDiscoveryInfo&& info) override {
    if (core_.observe_graph) core_.observe_participant(info);
    for (auto* g : gates_) {
      rtps::ParticipantDiscoveryInfo copy(info);
      g->on_participant_discovery(p, std::move(copy));
    }
  }
  void on_publisher_discovery(dds::DomainParticipant* p, rtps::WriterDiscoveryInfo&& info) override {
    if (core_.observe_graph && info.info.guid().guidPrefix != p->guid().guidPrefix) core_.observe_writer(info);
  }
  void on_subscriber_discovery(dds::DomainParticipant* p, rtps::ReaderDiscoveryInfo&& info) override {
    if (core_.observe_graph && info.info.guid().guidPrefix != p->guid().guidPrefix) core_.observe_reader(info);
    if (core_.writers_on_demand &&
        (info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER ||
         info.status == rtps::ReaderDiscoveryInfo::CHANGED_QOS_READER) &&
        info.info.guid().guidPrefix != p->guid().guidPrefix)
      core_.remote_reader_discovered(info.info.topicName().to_string());
    for (auto* g : gates_) {
      rtps::ReaderDiscoveryInfo copy(info);
      g->on_subscriber_discovery(p, std::move(copy));
    }
  }

 private:
  ContextCore& core_;
  const std::vector<dds::DomainParticipantListener*> gates_;
};

// Profile files are loaded once per process: the factory is a singleton and
// reloading would only re-register the same profiles.
std::mutex g_profile_mutex;
std::set<std::string> g_loaded_profiles;

void load_profile_file(dds::DomainParticipantFactory* factory, const std::string& file) {
  std::lock_guard<std::mutex> lk(g_profile_mutex);
  if (g_loaded_profiles.count(file) != 0) return;
  // Fast DDS 2.9 pitfall: load_XML_profiles_file() registers the file's
  // profiles but does not refresh the factory's cached default participant
  // QoS, so the file's is_default_profile="true" participant would be
  // silently ignored. Load the standard default file first (otherwise the
  // next step ignores XML), then reset the default from the XML manager.
  factory->load_profiles();
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("omni::core: cannot load Fast DDS profile file '" + file + "'");
  }
  factory->set_default_participant_qos(dds::PARTICIPANT_QOS_DEFAULT);
  g_loaded_profiles.insert(file);
}

// Fast DDS 2.9 shared-memory pitfall (eProsima/Fast-DDS#2811, fixed upstream by #4728 in
// later releases): a participant picks the lowest free participant id, and its SHM user-data
// port has the number of the UDP one, so a process started after one was SIGKILLed (a
// respawned controller) reuses the dead process's port. Opening it, Fast DDS finds the port
// "zombie" (its owner's lock is gone), unlinks the segment and creates a new one, while the
// processes still running keep writing into the old, unlinked segment they have mapped: the
// new process matches every writer and receives nothing (seen in 1 of 3 restarts here).
// When nothing else chose the user-data locators, give the SHM one a port unique to this
// process and participant (pid and a per-process count; pids of live processes differ),
// so a port is never reopened by another process while others hold it; UDP keeps its
// well-known port (port 0: Fast DDS calculates it, address 0: every allowed interface).
// Transports other than UDPv4 and SHM leave Fast DDS's defaults alone.
uint16_t compute_fastdds_host_id() {
  // As Fast DDS 2.9's Host::id() (src/cpp/utils/Host.hpp, not installed): the MD5 digest of
  // the host's IPv4 interface addresses (16-byte locator addresses), folded to 16 bits by
  // XOR; 127.0.0.1 as two bytes when the host has none. Checked against the host id in the
  // participant's GUID prefix (bytes 2 and 3) once the participant exists.
  rtps::LocatorList_t addresses;
  rtps::IPFinder::getIP4Address(&addresses);
  if (addresses.empty()) return static_cast<uint16_t>(127u | (1u << 8));
  MD5 md5;
  for (const auto& a : addresses) md5.update(a.address, static_cast<MD5::size_type>(sizeof a.address));
  md5.finalize();
  uint16_t id = 0;
  for (size_t i = 0; i < sizeof md5.digest; i += 2)
    id = static_cast<uint16_t>(id ^ ((static_cast<unsigned>(md5.digest[i]) << 8) | md5.digest[i + 1]));
  return id;
}

// Once per process (the interface list is read through getifaddrs: ~0.3 ms here).
uint16_t fastdds_host_id() {
  static const uint16_t id = compute_fastdds_host_id();
  return id;
}

// True when it chose the user-data locators (an SHM one among them).
bool unique_shm_user_port(dds::DomainParticipantQos& pqos) {
  auto& wire = pqos.wire_protocol();
  if (!wire.default_unicast_locator_list.empty() || !wire.default_multicast_locator_list.empty()) return false;
  bool shm = false, udp = false;
  auto classify = [&](const std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>& t) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) {
      shm = true;
      return true;
    }
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
      udp = true;
      return true;
    }
    return false;
  };
  for (const auto& t : pqos.transport().user_transports)
    if (!classify(t)) return false;
  if (pqos.transport().use_builtin_transports) shm = udp = true;  // Fast DDS 2.9 on Linux: UDPv4 + SHM
  if (!shm) return false;
  static std::atomic<uint32_t> count{0};
  rtps::Locator_t shm_locator;
  shm_locator.kind = LOCATOR_KIND_SHM;
  // The address Fast DDS 2.9 gives its own SHM locators ('U' for unicast, then the host id):
  // a peer uses an SHM locator only when it is "from this host" by these bytes. With an
  // all-zero address (this function's first version) every peer dropped the SHM locator and
  // sent all user traffic to the UDP one: samples of fastdds_loopback.xml, and the ACKNACKs
  // of every data-sharing sample, went over UDP on 127.0.0.1.
  const uint16_t host = fastdds_host_id();
  shm_locator.address[0] = 'U';
  shm_locator.address[1] = static_cast<rtps::octet>(host & 0xffu);
  shm_locator.address[2] = static_cast<rtps::octet>(host >> 8);
  // pid <= 2^22 (Linux's PID_MAX_LIMIT): pid * 256 + count fits 32 bits; above the UDP ports.
  shm_locator.port = 0x00010000u + static_cast<uint32_t>(::getpid()) * 256u + (count.fetch_add(1) & 0xffu);
  wire.default_unicast_locator_list.push_back(shm_locator);
  if (udp) {
    rtps::Locator_t udp_locator;  // kind UDPv4, address and port 0
    udp_locator.kind = LOCATOR_KIND_UDPv4;
    wire.default_unicast_locator_list.push_back(udp_locator);
  }
  return true;
}

}  // namespace

// raw_transport.cpp
dds::DomainParticipantListener* reader_gate_from_env();
void await_reader_gate(dds::DomainParticipantListener* gate);
// launch_barrier.cpp
dds::DomainParticipantListener* launch_barrier_from_env(dds::DomainParticipantQos& pqos);
void pass_launch_barrier(dds::DomainParticipantListener* barrier);

ContextCore::ContextCore(const ContextOptions& options)
    : intra_process(options.intra_process), observe_graph(options.observe_graph) {
  domain_id = resolve_domain_id(options.domain_id);
  spin_us = resolve_spin_us(options.executor_spin_us);
  receive_dispatch = resolve_env_choice(options.dispatch_on_receive, "OMNI_DISPATCH", "executor", "receive", true);
  writers_on_demand =
      resolve_env_choice(options.writers_on_demand, "OMNI_DDS_WRITERS", "eager", "on_demand", false) && intra_process;
  auto* factory = dds::DomainParticipantFactory::get_instance();

  std::string profile_file = options.profile_file;
  if (profile_file.empty()) {
    if (const char* env = std::getenv("OMNI_FASTDDS_PROFILE"); env != nullptr) profile_file = env;
  }
  dds::DomainParticipantQos pqos;
  if (!profile_file.empty()) {
    load_profile_file(factory, profile_file);
  }
  if (!options.profile_name.empty()) {
    if (factory->get_participant_qos_from_profile(options.profile_name, pqos) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("omni::core: no participant profile '" + options.profile_name + "'");
    }
  } else {
    // The file's is_default_profile="true" participant (see load_profile_file),
    // or Fast DDS's defaults.
    factory->get_default_participant_qos(pqos);
  }
  pqos.name(options.participant_name);
  // DDS Security (security.hpp): the enclave's files, checked before Fast DDS sees them.
  const security::Settings sec = security::resolve(options.security_keystore, options.security_enclave);
  if (sec.enabled && !sec.enforce && !security::exists(sec.keystore, sec.enclave)) {
    std::fprintf(stderr, "omni::core: DDS Security: enclave %s not found in keystore %s; running UNSECURED "
                 "(ROS_SECURITY_STRATEGY=Permissive)\n", sec.enclave.c_str(), sec.keystore.c_str());
  } else if (sec.enabled) {
    const security::EnclaveFiles files = security::check_enclave(sec.keystore, sec.enclave);
    for (const auto& [name, value] : security::participant_properties(files))
      pqos.properties().properties().emplace_back(name, value);
    secure = true;
    security_note = " (DDS Security: enclave " + sec.enclave + " is not permitted this topic by " + files.permissions_xml + ")";
  }
  const std::string user_data =
      secure && options.user_data == "enclave=/;" ? "enclave=" + sec.enclave + ";" : options.user_data;  // as rmw_fastrtps
  pqos.user_data().data_vec(std::vector<rtps::octet>(user_data.begin(), user_data.end()));

  const bool own_shm_locator = unique_shm_user_port(pqos);

  // Writers on demand are off under DDS Security: an endpoint's permissions are checked when
  // it is created, and a refusal must come from the constructor, not from a later discovery.
  if (secure && writers_on_demand) {
    std::fprintf(stderr, "omni::core: OMNI_DDS_WRITERS=on_demand is ignored under DDS Security (writers are eager)\n");
    writers_on_demand = false;
  }

  // OMNI_WAIT_FOR_READERS (raw_transport.cpp) and OMNI_LAUNCH_BARRIER (launch_barrier.cpp):
  // listeners that see discovery from the start.
  dds::DomainParticipantListener* reader_gate = reader_gate_from_env();
  dds::DomainParticipantListener* launch_barrier = launch_barrier_from_env(pqos);
  std::vector<dds::DomainParticipantListener*> gates;
  for (auto* g : {reader_gate, launch_barrier})
    if (g != nullptr) gates.push_back(g);
  dds::DomainParticipantListener* listener = nullptr;
  if (writers_on_demand || observe_graph || !gates.empty()) {
    discovery_listener = std::make_unique<DiscoveryListener>(*this, std::move(gates));
    listener = discovery_listener.get();
  }
  participant = factory->create_participant(static_cast<dds::DomainId_t>(domain_id), pqos, listener,
                                            dds::StatusMask::none());
  if (participant == nullptr) {
    throw std::runtime_error("omni::core: cannot create DomainParticipant on domain " + std::to_string(domain_id) +
                             (secure ? " with DDS Security (enclave " + sec.enclave + ", keystore " + sec.keystore + ")" : ""));
  }
  own_prefix = participant->guid().guidPrefix;
  if (own_shm_locator) {
    const uint16_t host = fastdds_host_id();
    if (own_prefix.value[2] != static_cast<rtps::octet>(host & 0xffu) || own_prefix.value[3] != static_cast<rtps::octet>(host >> 8)) {
      std::fprintf(stderr, "omni::core: this Fast DDS computes its host id unlike 2.9 (GUID prefix %02x%02x, ours %04x): "
                   "peers will not use this participant's shared-memory locator and reach it over UDP\n",
                   own_prefix.value[3], own_prefix.value[2], host);
    }
  }
  publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher == nullptr || subscriber == nullptr) {
    teardown();
    throw std::runtime_error("omni::core: cannot create DDS publisher/subscriber");
  }
  if (secure) {
    // Data sharing hands samples over in shared memory, outside the RTPS messages that
    // the crypto plugin protects: off for every endpoint (make_*_qos start from these).
    dds::DataWriterQos wq = publisher->get_default_datawriter_qos();
    wq.data_sharing().off();
    publisher->set_default_datawriter_qos(wq);
    dds::DataReaderQos rq = subscriber->get_default_datareader_qos();
    rq.data_sharing().off();
    subscriber->set_default_datareader_qos(rq);
  }
  // Before any endpoint exists: the launch's other processes know this participant, and the
  // recorder's readers are known here.
  if (launch_barrier != nullptr) pass_launch_barrier(launch_barrier);
  if (reader_gate != nullptr) await_reader_gate(reader_gate);
  // The gates are passed: without writers on demand nothing needs the participant's
  // listener any more, and it goes, as in a Context without gates. Left on, it slowed this
  // participant's matching of a peer that joins later: the plant of a launch took a
  // respawned controller's commands only from step 69 instead of 62, in each of the 4
  // fast restarts of Supervision.KilledControllerIsStoppedRespawned... (Fast DDS 2.9.1; the
  // cause inside it not found). The listeners themselves live on (a callback may be running).
  if (!writers_on_demand && !observe_graph && listener != nullptr)
    participant->set_listener(nullptr, dds::StatusMask::none());
  // Last: a constructor that throws must not leave it running (readers discovered before
  // it starts are in `demanded` already).
  if (writers_on_demand) demand_thread = std::thread([this] { demand_loop(); });
}

ContextCore::~ContextCore() { teardown(); }

TopicEntry& ContextCore::acquire_topic_locked(const std::string& name, dds::TypeSupport type) {
  if (name.empty()) throw std::invalid_argument("omni::core: empty DDS topic name");
  const std::string type_name = type.get_type_name();
  if (registered_types.count(type_name) != 0) {
    // One TopicDataType per type name per participant: a raw endpoint (bytes) and a
    // typed one (struct) of the same type cannot share it.
    dds::TypeSupport registered = participant->find_type(type_name);
    if (!registered.empty() && typeid(*registered.get()) != typeid(*type.get())) {
      throw std::invalid_argument("omni::core: type " + type_name +
                                  " is already used by this Context with another (raw/typed) type support");
    }
  }
  auto it = topics.find(name);
  if (it != topics.end()) {
    if (it->second.type_name != type_name) {
      throw std::invalid_argument("omni::core: topic " + name + " already has type " + it->second.type_name +
                                  ", not " + type_name);
    }
    ++it->second.refs;
    return it->second;
  }
  if (registered_types.count(type_name) == 0) {
    // No TypeObject / TypeInformation in the endpoints' discovery data (as rmw_fastrtps): the
    // generated types register none, and filling them in created Fast DDS's TypeObjectFactory
    // with its builtin annotation types at the first endpoint, ~2 ms of every process's start.
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("omni::core: cannot register type " + type_name);
    }
    registered_types.insert(type_name);
  }
  dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("omni::core: cannot create topic " + name);
  TopicEntry& e = topics[name];
  e.topic = topic;
  e.type_name = type_name;
  e.refs = 1;
  return e;
}

void ContextCore::release_topic_locked(const std::string& name) {
  auto it = topics.find(name);
  if (it == topics.end()) return;
  if (--it->second.refs > 0) return;
  if (participant != nullptr) participant->delete_topic(it->second.topic);
  topics.erase(it);
}

bool ContextCore::remote_reader_known(const std::string& topic) {
  std::lock_guard<std::mutex> d(demand_mutex);
  return remote_reader_topics.count(topic) != 0;
}

// Discovery thread: a reader of `topic` in another participant. Its writers, if any wait,
// are created by the demand thread (never here: creating a writer inside Fast DDS's
// discovery callback would take locks that the callback's caller holds).
void ContextCore::remote_reader_discovered(const std::string& topic) {
  {
    std::lock_guard<std::mutex> d(demand_mutex);
    if (!remote_reader_topics.insert(topic).second) return;  // known: its writers exist
    demanded.push_back(topic);
  }
  demand_cv.notify_one();
}

void ContextCore::demand_loop() {
  std::vector<std::string> topics_now;
  for (;;) {
    {
      std::unique_lock<std::mutex> d(demand_mutex);
      demand_cv.wait(d, [&] { return demand_stop || !demanded.empty(); });
      if (demand_stop) return;
      topics_now.swap(demanded);
    }
    // ros_graph_mutex before entity_mutex (the lock order of add_ros_node): each new writer
    // goes into its node's entry of ros_discovery_info while both are held, so a publisher
    // destroyed meanwhile cannot leave its gid behind.
    std::lock_guard<std::mutex> graph_lock(ros_graph_mutex);
    std::unique_lock<std::mutex> lk(entity_mutex);
    if (participant == nullptr) return;
    bool listed = false;
    for (const auto& topic : topics_now) {
      auto it = lazy_writers.find(topic);
      if (it == lazy_writers.end()) continue;  // no publisher of it (yet: its constructor will see the reader)
      const std::vector<LazyWriter*> waiting = std::move(it->second);
      lazy_writers.erase(it);
      for (LazyWriter* w : waiting) {
        try {
          w->create_writer_locked();
          listed = w->list_in_ros_graph_locked() || listed;
        } catch (const std::exception& e) {
          // Nobody to throw to: say it (the publisher goes on serving local subscriptions).
          std::fprintf(stderr, "omni::core: writer on demand: %s\n", e.what());
        }
      }
    }
    topics_now.clear();
    lk.unlock();
    // One sample for the writers of this round (the participant's whole record), written
    // outside entity_mutex.
    if (listed) {
      try {
        ros_graph_announce_locked();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "omni::core: ros_discovery_info: %s\n", e.what());
      }
    }
  }
}

void ContextCore::stop_demand_thread() {
  if (!demand_thread.joinable()) return;
  {
    std::lock_guard<std::mutex> d(demand_mutex);
    demand_stop = true;
  }
  demand_cv.notify_one();
  demand_thread.join();
}

void ContextCore::teardown() {
  shutdown();
  stop_demand_thread();  // before entity_mutex: it takes it
  {
    std::lock_guard<std::mutex> lk(entity_mutex);
    if (participant == nullptr) return;
    // Readers and writers first (they reference topics), then the rest.
    // detach_locked() does not erase from `endpoints`; iterate over a copy.
    const std::set<EndpointBase*> all = endpoints;
    for (EndpointBase* e : all) e->detach_locked();
    endpoints.clear();
    for (auto& [name, entry] : topics) participant->delete_topic(entry.topic);
    topics.clear();
    if (publisher != nullptr) participant->delete_publisher(publisher);
    if (subscriber != nullptr) participant->delete_subscriber(subscriber);
    publisher = nullptr;
    subscriber = nullptr;
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    participant = nullptr;
  }
  // Destroy queued tasks (they may own user objects) outside every lock.
  Ring<QueueItem> drained(1);
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    drained.swap(queue);
  }
}

void ContextCore::add_local_subscription(const std::string& topic, std::weak_ptr<SubscriptionBase> sub) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto& list = local_subs[topic];
  auto next = list ? std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>(*list)
                   : std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>();
  next->push_back(std::move(sub));
  list = std::move(next);
}

void ContextCore::remove_local_subscription(const std::string& topic, const SubscriptionBase* sub) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_subs.find(topic);
  if (it == local_subs.end() || !it->second) return;
  auto next = std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>();
  for (const auto& w : *it->second) {
    // Compare by owner-independent address: expired entries (the one being
    // destroyed included) are removed too.
    auto s = w.lock();
    if (s && s.get() != sub) next->push_back(w);
  }
  if (next->empty()) {
    local_subs.erase(it);
  } else {
    it->second = std::move(next);
  }
}

size_t ContextCore::local_subscription_count(const std::string& topic) const {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_subs.find(topic);
  return it == local_subs.end() || !it->second ? 0 : it->second->size();
}

void ContextCore::add_local_publisher(const std::string& topic, int delta) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto& n = local_pubs[topic];
  n = static_cast<size_t>(static_cast<long>(n) + delta);
  if (n == 0) local_pubs.erase(topic);
}

size_t ContextCore::local_publisher_count(const std::string& topic) const {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_pubs.find(topic);
  return it == local_pubs.end() ? 0 : it->second;
}

// --- executor ----------------------------------------------------------------

void ContextCore::post(std::function<void()> task, bool executor_thread) {
  if (!task) return;
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    if (is_shutdown) return;
    queue.push_back(QueueItem{std::move(task), {}, executor_thread});
    queue_size.store(queue.size(), std::memory_order_release);
  }
  wake_executor();  // after the unlock (see push_token_locked); end_inline wakes it otherwise
}

thread_local bool ContextCore::dispatching_inline = false;

// What a receive-thread callback queued (intra-process deliveries, posted tasks): run
// here, in order, while this thread is the dispatcher, up to the first task that must run
// on the executor thread (post_blocking); end_inline() then wakes the executor for the rest.
void ContextCore::drain_inline() {
  std::unique_lock<std::mutex> lock(queue_mutex);
  while (!is_shutdown && !queue.empty() && deferred_error == nullptr && !queue.front().executor_thread)
    if (run_front(lock)) lock.lock();
}

bool ContextCore::run_front(std::unique_lock<std::mutex>& lock) {
  QueueItem item = std::move(queue.front());
  queue.pop_front();
  queue_size.store(queue.size(), std::memory_order_release);
  if (item.task) {
    lock.unlock();
    item.task();
    return true;
  }
  if (auto sub = item.subscription.lock()) {
    if (sub->deliver_front(lock)) return true;  // lock released inside
    // `sub` may be the last reference (the user dropped the Subscription);
    // its destructor takes queue_mutex, so release it unlocked.
    lock.unlock();
    sub.reset();
    lock.lock();
  }
  return false;
}

// Callbacks' exceptions propagate out of spin(): hand this one to the executor.
void ContextCore::defer_current_exception() {
  std::lock_guard<std::mutex> q(queue_mutex);
  if (deferred_error == nullptr) deferred_error = std::current_exception();
}

void ContextCore::end_inline(std::unique_lock<std::mutex>& cb) {
  bool wake = false;
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    wake = !queue.empty() || deferred_error != nullptr;
  }
  cb.unlock();
  if (wake) queue_cv.notify_one();
}

void ContextCore::shutdown() {
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    is_shutdown = true;
    shutdown_flag.store(true, std::memory_order_release);
  }
  queue_cv.notify_all();
}

void ContextCore::poll_for_work(std::chrono::steady_clock::time_point deadline, bool forever) {
  if (spin_us <= 0 || queue_size.load(std::memory_order_acquire) > 0) return;
  auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
  if (!forever && deadline < until) until = deadline;
  for (unsigned i = 0;; ++i) {
    if (queue_size.load(std::memory_order_acquire) > 0 || shutdown_flag.load(std::memory_order_acquire)) return;
    if ((i & 15u) == 15u) {
      if (std::chrono::steady_clock::now() >= until) return;
      // Let Fast DDS's receive thread (or another process) have this core: on
      // a 2-core machine a pure busy loop would delay the very sample we wait for.
      std::this_thread::yield();
    } else {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }
}

// Runs one item. Returns false on timeout or shutdown.
bool ContextCore::run_one(std::chrono::steady_clock::time_point deadline, bool forever) {
  poll_for_work(deadline, forever);
  std::unique_lock<std::mutex> lock(queue_mutex);
  for (;;) {
    auto ready = [&] { return is_shutdown || !queue.empty() || deferred_error != nullptr; };
    if (forever) {
      queue_cv.wait(lock, ready);
    } else if (!queue_cv.wait_until(lock, deadline, ready)) {
      return false;
    }
    if (deferred_error != nullptr) std::rethrow_exception(std::exchange(deferred_error, nullptr));
    if (is_shutdown) return false;
    std::unique_lock<std::mutex> cb;
    if (receive_dispatch) {
      // One callback at a time with the receive threads: callback_mutex before queue_mutex.
      lock.unlock();
      cb = std::unique_lock<std::mutex>(callback_mutex);
      lock.lock();
      if (is_shutdown) return false;
      if (queue.empty()) continue;  // a receive thread ran it meanwhile
    }
    if (run_front(lock)) return true;
    // Subscription gone (or its message dropped as overflow): not an item
    // of work; keep waiting within the same deadline.
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------
// Context

Context::Context(const ContextOptions& options) : core_(std::make_shared<detail::ContextCore>(options)) {
  core_->ros_distro = detail::resolve_ros_distro(options.ros_distro);
}

Context::~Context() { core_->teardown(); }

namespace {
// Enforces the executor contract "one callback at a time".
struct SpinGuard {
  detail::ContextCore& core;
  explicit SpinGuard(detail::ContextCore& c) : core(c) {
    if (core.spinning.exchange(true)) throw std::logic_error("omni::core::Context: spin() called from two threads");
  }
  ~SpinGuard() {
    core.spinning.store(false);
    // Dispatch on receive: wait for a callback running on a receive thread to end; none
    // starts after this (they check `spinning` under callback_mutex).
    if (core.receive_dispatch) std::lock_guard<std::mutex> wait(core.callback_mutex);
  }
};
}  // namespace

void Context::spin() {
  SpinGuard guard(*core_);
  while (core_->run_one({}, true)) {
  }
}

bool Context::spin_once(std::chrono::nanoseconds timeout) {
  SpinGuard guard(*core_);
  return core_->run_one(std::chrono::steady_clock::now() + timeout, false);
}

void Context::post(std::function<void()> task) { core_->post(std::move(task)); }
void Context::post_blocking(std::function<void()> task) { core_->post(std::move(task), /*executor_thread=*/true); }

uint64_t Context::graph_generation() const {
  std::lock_guard<std::mutex> lk(core_->graph_mutex);
  return core_->graph_generation;
}

void Context::post_on_graph_change(uint64_t seen, std::function<void()> task) {
  if (!task) return;
  {
    std::lock_guard<std::mutex> lk(core_->graph_mutex);
    if (core_->graph_generation == seen) {
      core_->graph_waiters.push_back(std::move(task));
      return;
    }
  }
  core_->post(std::move(task));  // changed already
}
void Context::shutdown() { core_->shutdown(); }

bool Context::dispatch_on_receive() const { return core_->receive_dispatch; }

bool Context::ok() const {
  std::lock_guard<std::mutex> q(core_->queue_mutex);
  return !core_->is_shutdown;
}

int Context::domain_id() const { return core_->domain_id; }
bool Context::intra_process() const { return core_->intra_process; }

size_t Context::queued() const {
  std::lock_guard<std::mutex> q(core_->queue_mutex);
  return core_->queue.size();
}

}  // namespace omni::core
