// The participant of a Context: options from the environment, Fast DDS profiles, DDS
// Security, the discovery listener, the start gates, the publisher and subscriber.
#include "transport_impl.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <unistd.h>

#include "omni/core/security.hpp"
#include "shm_locator.hpp"
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace omni::core {
namespace detail {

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

// Remote participants DDS Security refused, by GUID, for the whole process: none of their
// samples or service requests reaches any endpoint (no endpoint of ours matches theirs). Fast
// DDS 2.9 tells the participant's listener only of a handshake that fails on this side
// (UNAUTHORIZED_PARTICIPANT); a refusal after the handshake, remote permissions not signed by
// our permissions CA or not granting the domain, it only logs ("Error validating remote
// permissions for <GUID> ...", "Error checking remote participant <GUID> ..."), so a Fast DDS
// log consumer counts those (RefusalLog). A handshake that fails first on the other side
// leaves nothing here to count: that participant stays unauthenticated and gets nothing.
std::mutex g_refused_mutex;
std::set<std::string> g_refused;  // GUIDs as Fast DDS prints them

void note_refused_participant(const std::string& guid) {
  std::lock_guard<std::mutex> lk(g_refused_mutex);
  if (!g_refused.insert(guid).second) return;
  std::fprintf(stderr, "omni::core: DDS Security refused participant %s (its identity or permissions did not pass): "
                       "none of its samples or requests is taken\n",
               guid.c_str());
}

class RefusalLog : public eprosima::fastdds::dds::LogConsumer {
 public:
  void Consume(const eprosima::fastdds::dds::Log::Entry& e) override {
    if (e.kind != eprosima::fastdds::dds::Log::Kind::Error || e.context.category == nullptr ||
        std::strncmp(e.context.category, "SECURITY", 8) != 0 || e.message.find("remote") == std::string::npos)
      return;
    static const std::regex guid(R"(([0-9a-f]{1,2}\.){11}[0-9a-f]{1,2}\|[0-9a-f]{1,2}(\.[0-9a-f]{1,2}){3})");
    std::smatch m;
    if (std::regex_search(e.message, m, guid)) note_refused_participant(m.str());
  }
};

void count_security_refusals_once() {
  static std::once_flag once;
  std::call_once(once, [] { eprosima::fastdds::dds::Log::RegisterConsumer(std::make_unique<RefusalLog>()); });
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
  // DDS Security: a remote participant whose handshake failed on this side (an identity not
  // from our identity CA, expired files). See note_refused_participant.
  void onParticipantAuthentication(dds::DomainParticipant*, rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    std::ostringstream guid;
    guid << info.guid;
    note_refused_participant(guid.str());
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

// Fast DDS 2.9.1 deadlocks two participants of one process (a container with the Foxglove
// bridge's own Context, a Python tool with two, a test's raw writer): each one's event
// thread asserts its writers' liveliness (WLP) while holding its own PDP mutex, the sample
// goes straight to the other participant's WLP reader (intraprocess delivery), and that
// reader's listener waits for the other PDP mutex, held by the other event thread doing the
// same. From then on neither participant announces itself or handles discovery: a peer that
// joins later never matches their endpoints (seen in 8 of 26 runs of a lockstep graph
// joined by a process with three participants; gdb: both event threads in
// WLPListener::onNewCacheChangeAdded, every receive thread in
// PDP::assert_remote_participant_liveliness). Fast DDS's fix for an earlier form of it (#3115)
// is in 2.9.1 and does not cover it. INTRAPROCESS_USER_DATA_ONLY sends builtin traffic
// between participants of one process through the transport (loopback UDP) and keeps user
// data intraprocess. Applied before every participant, after the profile files (an XML
// <library_settings> that turns intraprocess delivery OFF is kept; FULL is not).
void avoid_builtin_intraprocess_deadlock() {
  namespace xml = eprosima::fastrtps::xmlparser;
  std::lock_guard<std::mutex> lk(g_profile_mutex);
  eprosima::fastrtps::LibrarySettingsAttributes settings = xml::XMLProfileManager::library_settings();
  if (settings.intraprocess_delivery != eprosima::fastrtps::INTRAPROCESS_FULL) return;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_USER_DATA_ONLY;
  xml::XMLProfileManager::library_settings(settings);
}

}  // namespace

size_t refused_participant_count() {
  std::lock_guard<std::mutex> lk(g_refused_mutex);
  return g_refused.size();
}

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
  if (writers_on_demand || observe_graph || secure || !gates.empty()) {
    discovery_listener = std::make_unique<DiscoveryListener>(*this, std::move(gates));
    listener = discovery_listener.get();
  }
  avoid_builtin_intraprocess_deadlock();
  if (secure) count_security_refusals_once();
  participant = factory->create_participant(static_cast<dds::DomainId_t>(domain_id), pqos, listener,
                                            dds::StatusMask::none());
  if (participant == nullptr) {
    throw std::runtime_error("omni::core: cannot create DomainParticipant on domain " + std::to_string(domain_id) +
                             (secure ? " with DDS Security (enclave " + sec.enclave + ", keystore " + sec.keystore + ")" : ""));
  }
  own_prefix = participant->guid().guidPrefix;
  // The check of our host id against Fast DDS's, through the host id Fast DDS 2.9 puts in an
  // unsecured participant's GUID prefix (bytes 2 and 3). Under DDS Security the prefix is the
  // participant key that PKI-DH derives from the identity (a hash), so those bytes are not
  // the host id and the check says nothing; a peer's Fast DDS 2.9 does not look at them
  // either: it keeps a remote SHM locator when the locator's own address carries its host id
  // (ProxyDataFilters::filter_locators -> SHMLocator::is_shm_and_from_this_host), which
  // unique_shm_user_port writes, secured or not. So secured participants on one host reach
  // each other over shared memory (Security.SecuredProcessesOnOneHostExchangeSamplesOverSharedMemory);
  // every unsecured participant of the same build checks the host id.
  if (own_shm_locator && !secure) {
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

}  // namespace detail
}  // namespace omni::core
