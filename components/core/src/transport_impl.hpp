// Private implementation of omni/core/transport.hpp. This is the only place
// (with transport.cpp / message_types.cpp) that sees Fast DDS.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <thread>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/status/DeadlineMissedStatus.hpp>
#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/Guid.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include "omni/core/transport.hpp"

namespace omni::core::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Duration_t = eprosima::fastrtps::Duration_t;  // seconds + nanosec (DDS durations)

// --- serialisation counters (debug::serialize_calls) ------------------------
extern std::atomic<uint64_t> g_serialize_calls;
extern std::atomic<uint64_t> g_deserialize_calls;
extern std::atomic<uint64_t> g_loaned_writes;
extern std::atomic<int64_t> g_first_publish_ns;
extern std::atomic<int64_t> g_last_publish_ns;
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
// Fast DDS calls a type "plain" when its in-memory representation is its CDR
// encoding; then DataWriter::loan_sample() hands out the sample's bytes inside
// a payload (after the 4-byte encapsulation header) and writing the loan needs
// no serialisation, and a data-sharing reader in another process reads those
// bytes from shared memory. fastddsgen 2.3 generates `is_plain() { return
// true; }` for every struct without strings or sequences, without checking
// the layout. PlainLayout checks it for this machine and compiler: the
// members must sit at their CDR offsets (XCDR1, little endian: alignment =
// size, relative to the end of the encapsulation header), and the loaned
// region must hold them.
//
// The check: deserialize a payload of all-0xFF bytes into a zero-filled
// object, so every member byte becomes 0xFF and every padding byte stays 0;
// serialize that object into a zero-filled payload, so CDR member bytes are
// 0xFF and CDR alignment gaps 0. The type is plain iff both byte maps agree
// over the CDR size and the object has nothing but padding after it. The map
// also gives the padding bytes, which the loan path zeroes (deterministic
// wire bytes, no stray stack contents).
struct PlainLayout {
  bool plain = false;
  size_t cdr_size = 0;                 // bytes of the members in CDR = in memory (from offset 0)
  size_t loan_size = 0;                // bytes available in a loaned sample (m_typeSize - header)
  std::vector<uint16_t> padding;       // padding byte offsets inside [0, cdr_size)
  std::string why_not;                 // empty when plain
};

template <class T, class GeneratedPubSubType>
PlainLayout check_plain_layout() {
  static_assert(sizeof(T) < 65536, "wire types are small");
  PlainLayout out;
  GeneratedPubSubType type;
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  out.why_not = "big-endian host: memory layout is not the little-endian CDR a loan declares";
  return out;
#endif
#ifdef TOPIC_DATA_TYPE_API_HAS_IS_PLAIN
  if (!type.is_plain()) {
    out.why_not = "the generated TopicDataType is not plain";
    return out;
  }
#endif
  constexpr uint32_t kHeader = rtps::SerializedPayload_t::representation_header_size;
  if (type.m_typeSize < kHeader) {
    out.why_not = "no room for the encapsulation header";
    return out;
  }
  out.loan_size = type.m_typeSize - kHeader;

  alignas(T) unsigned char object_bytes[sizeof(T)];
  std::memset(object_bytes, 0, sizeof object_bytes);
  T* object = new (object_bytes) T();
  std::memset(object_bytes, 0, sizeof object_bytes);  // constructors may leave padding alone: zero it all
  rtps::SerializedPayload_t ones(type.m_typeSize);
  std::memset(ones.data, 0xFF, type.m_typeSize);
  ones.data[0] = 0x00;
  ones.data[1] = 0x01;  // CDR_LE
  ones.data[2] = ones.data[3] = 0x00;
  ones.length = type.m_typeSize;
  bool ok = false;
  try {
    ok = type.deserialize(&ones, object);
  } catch (const std::exception&) {
    ok = false;
  }
  rtps::SerializedPayload_t cdr(type.m_typeSize);
  std::memset(cdr.data, 0, type.m_typeSize);
  if (ok) ok = type.serialize(object, &cdr);
  if (!ok || cdr.length < kHeader) {
    object->~T();
    out.why_not = "cannot round-trip a sample";
    return out;
  }
  out.cdr_size = cdr.length - kHeader;
  if (out.cdr_size > out.loan_size) {
    out.why_not = "members do not fit the loaned sample";
  } else if (out.cdr_size > sizeof(T)) {
    out.why_not = "CDR encoding is longer than the object";
  } else {
    for (size_t i = 0; i < sizeof(T) && out.why_not.empty(); ++i) {
      const unsigned char mem = object_bytes[i];
      const unsigned char wire = i < out.cdr_size ? cdr.data[kHeader + i] : 0x00;
      if (mem != wire || (mem != 0x00 && mem != 0xFF)) {
        out.why_not = "member byte " + std::to_string(i) + " is not at its CDR offset";
      } else if (i < out.cdr_size && mem == 0x00) {
        out.padding.push_back(static_cast<uint16_t>(i));
      }
    }
  }
  object->~T();
  out.plain = out.why_not.empty();
  return out;
}

template <class T, class GeneratedPubSubType>
const PlainLayout& plain_layout() {
  static const PlainLayout layout = check_plain_layout<T, GeneratedPubSubType>();
  return layout;
}

// Wraps a fastddsgen TopicDataType and counts (de)serialisations, so tests
// can tell a DDS hop from an intra-process hand-over, and declares
// plainness from the checked layout (see PlainLayout) instead of trusting the
// generator. Type name, size and bounded flag are the generated ones, so the
// wire is unchanged.
template <class T, class GeneratedPubSubType>
class CountingPubSubType : public GeneratedPubSubType {
 public:
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    g_serialize_calls.fetch_add(1, std::memory_order_relaxed);
    return GeneratedPubSubType::serialize(data, payload);
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    g_deserialize_calls.fetch_add(1, std::memory_order_relaxed);
    return GeneratedPubSubType::deserialize(payload, data);
  }
#ifdef TOPIC_DATA_TYPE_API_HAS_IS_PLAIN
  bool is_plain() const override { return plain_layout<T, GeneratedPubSubType>().plain; }
#endif
};

// Maps a message struct to its generated TopicDataType; specialised for
// every entry of OMNI_CORE_MESSAGE_TYPES in message_types.cpp.
template <class T>
struct PubSubTypeOf;

int64_t now_ns();
uint64_t guid_hash(const rtps::GUID_t& guid);

class SubscriptionBase;
class ContextCore;
class RosGraph;  // ros_graph.cpp: ros_discovery_info
// ContextOptions::ros_distro ("" -> environment) -> "humble" | "jazzy" | "off";
// std::invalid_argument for anything else.
std::string resolve_ros_distro(const std::string& requested);

// GUID bytes (prefix + entity id), as ROS 2's rmw layers copy them into a Gid.
inline Gid gid_of(const rtps::GUID_t& guid) {
  Gid g{};
  for (size_t i = 0; i < 12; ++i) g[i] = guid.guidPrefix.value[i];
  for (size_t i = 0; i < 4; ++i) g[12 + i] = guid.entityId.value[i];
  return g;
}

// Anything owning a DDS entity of the participant; the Context detaches all
// of them before deleting the participant.
class EndpointBase {
 public:
  virtual ~EndpointBase() = default;
  // Called with ContextCore::entity_mutex held. Deletes the DDS entity.
  virtual void detach_locked() = 0;
};

// A FIFO that keeps its storage: it grows (doubling) only when full and never
// shrinks, so a queue in steady state (the executor queue, a subscription's
// pending samples) allocates nothing per item. Popped slots are reset to T()
// (a token's weak_ptr, a task's closure are released at once).
template <class T>
class Ring {
 public:
  explicit Ring(size_t capacity) : slots_(std::max<size_t>(capacity, 1)) {}
  bool empty() const { return count_ == 0; }
  size_t size() const { return count_; }
  T& front() { return slots_[head_]; }
  template <class U>
  void push_back(U&& item) {
    if (count_ == slots_.size()) grow();
    slots_[(head_ + count_) % slots_.size()] = std::forward<U>(item);
    ++count_;
  }
  void pop_front() {
    slots_[head_] = T();
    head_ = (head_ + 1) % slots_.size();
    --count_;
  }
  void clear() {
    while (!empty()) pop_front();
  }
  // Room for `n` items without growing.
  void reserve(size_t n) {
    if (n > slots_.size()) relayout(n);
  }
  void swap(Ring& other) noexcept {
    slots_.swap(other.slots_);
    std::swap(head_, other.head_);
    std::swap(count_, other.count_);
  }

 private:
  void grow() { relayout(slots_.size() * 2); }
  void relayout(size_t capacity) {
    std::vector<T> next(capacity);
    for (size_t i = 0; i < count_; ++i) next[i] = std::move(slots_[(head_ + i) % slots_.size()]);
    slots_.swap(next);
    head_ = 0;
  }
  std::vector<T> slots_;
  size_t head_ = 0;
  size_t count_ = 0;
};

// One queued executor item: either a posted task or "deliver the oldest
// pending message of this subscription".
struct QueueItem {
  std::function<void()> task;
  std::weak_ptr<SubscriptionBase> subscription;
  // Context::post_blocking: run by the executor thread only, never drained inline on a
  // receive thread (drain_inline stops in front of it, so the order stays).
  bool executor_thread = false;
};

class SubscriptionBase {
 public:
  virtual ~SubscriptionBase() = default;
  // Called by the executor with `lock` (on ContextCore::queue_mutex) held:
  // pops the oldest pending message, releases the lock, runs the callback.
  // Returns false (lock still held) if nothing was pending.
  virtual bool deliver_front(std::unique_lock<std::mutex>& lock) = 0;
};

// One DDS Topic per name per participant, shared by its endpoints.
struct TopicEntry {
  dds::Topic* topic = nullptr;
  std::string type_name;
  int refs = 0;
};

class ContextCore : public std::enable_shared_from_this<ContextCore> {
 public:
  ContextCore(const ContextOptions& options);
  ~ContextCore();

  // --- DDS entities (guarded by entity_mutex) ---
  std::mutex entity_mutex;
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::set<EndpointBase*> endpoints;
  std::map<std::string, TopicEntry> topics;
  std::set<std::string> registered_types;
  rtps::GuidPrefix_t own_prefix;
  int domain_id = 0;
  bool intra_process = true;
  // ROS 2 graph presence (ros_graph.cpp); created by the first add_ros_node().
  // Lock order: ros_graph_mutex before entity_mutex (the graph's writer is created with
  // both held; the demand thread and ~PublisherImpl change the record with both held).
  std::mutex ros_graph_mutex;
  std::shared_ptr<RosGraph> ros_graph;  // set with both mutexes held
  std::string ros_distro = "humble";
  // ros_graph.cpp, each with ros_graph_mutex held. The graph (its writer created on first
  // use); false when ros_distro is "off".
  bool ros_graph_ensure_locked();
  // Node (ns, name) in the record, without announcing; true if it was new.
  bool ros_graph_node_locked(const std::string& ns, const std::string& name);
  // Lists (`listed`) or takes out an endpoint of node (ns, name) in the record, without
  // announcing; true if the record changed. No-op without a graph.
  bool ros_graph_record_locked(const std::string& ns, const std::string& name, const Gid& gid, bool is_writer,
                               bool listed);
  // Publishes the record (while held: marks it pending). No-op without a graph.
  void ros_graph_announce_locked();
  // DDS Security is on (ContextOptions::security_*); security_note explains a refused endpoint.
  bool secure = false;
  std::string security_note;

  // --- DDS writers on demand (ContextOptions::writers_on_demand) ---
  // A publisher without its DDS writer yet. The demand thread, once a remote reader of its
  // topic is known, calls create_writer_locked() with ros_graph_mutex and entity_mutex
  // held, then list_in_ros_graph_locked() (ros_graph_mutex held): the new writer goes into
  // its node's entry of ros_discovery_info, if the publisher has a node (true then).
  class LazyWriter {
   public:
    virtual void create_writer_locked() = 0;
    virtual bool list_in_ros_graph_locked() = 0;

   protected:
    ~LazyWriter() = default;
  };
  bool writers_on_demand = false;
  std::map<std::string, std::vector<LazyWriter*>> lazy_writers;  // entity_mutex; by topic
  // The discovery listener takes only demand_mutex (a leaf lock): Fast DDS calls it with
  // its own locks held, and entity_mutex is held around create/delete calls into Fast DDS.
  std::mutex demand_mutex;
  std::condition_variable demand_cv;
  std::set<std::string> remote_reader_topics;  // demand_mutex: a remote reader was seen
  std::vector<std::string> demanded;           // demand_mutex: topics whose writers to create
  bool demand_stop = false;                    // demand_mutex
  std::thread demand_thread;
  uint64_t lazy_ids = 0;  // entity_mutex: placeholder publisher ids until the writer exists
  std::unique_ptr<dds::DomainParticipantListener> discovery_listener;

  // --- the domain's endpoints (ContextOptions::observe_graph; graph_observer.cpp) ---
  // Called by the discovery listener on Fast DDS's threads; observed_mutex is a leaf lock.
  bool observe_graph = false;
  mutable std::mutex observed_mutex;
  std::map<Gid, DiscoveredEndpoint> observed;
  void observe_writer(const rtps::WriterDiscoveryInfo& info);
  void observe_reader(const rtps::ReaderDiscoveryInfo& info);
  void observe_participant(const rtps::ParticipantDiscoveryInfo& info);
  bool remote_reader_known(const std::string& topic);  // takes demand_mutex
  void remote_reader_discovered(const std::string& topic);
  void demand_loop();
  void stop_demand_thread();

  // Registers the type if needed and returns the topic entry (refs + 1).
  // Throws std::invalid_argument on a type clash. entity_mutex must be held.
  TopicEntry& acquire_topic_locked(const std::string& name, dds::TypeSupport type);
  void release_topic_locked(const std::string& name);
  void teardown();  // ~Context

  // --- graph changes (matching), for wait_for_* ---
  mutable std::mutex graph_mutex;
  mutable std::condition_variable graph_cv;
  uint64_t graph_generation = 0;                      // guarded by graph_mutex
  std::vector<std::function<void()>> graph_waiters;   // guarded by graph_mutex (post_on_graph_change)
  void notify_graph_change() {
    std::vector<std::function<void()>> waiters;
    {
      std::lock_guard<std::mutex> lk(graph_mutex);
      ++graph_generation;
      waiters.swap(graph_waiters);
    }
    graph_cv.notify_all();
    for (auto& task : waiters) post(std::move(task));
  }
  template <class Pred>
  bool wait_graph(std::chrono::milliseconds timeout, Pred pred) const {
    std::unique_lock<std::mutex> lk(graph_mutex);
    return graph_cv.wait_for(lk, timeout, pred);
  }

  // Local endpoints per topic, for intra-process delivery. The subscription
  // list is copy-on-write so publish() only copies a shared_ptr under the lock.
  std::shared_ptr<const std::vector<std::weak_ptr<SubscriptionBase>>> local_subscriptions(
      const std::string& topic) {
    std::lock_guard<std::mutex> lk(local_mutex);
    auto it = local_subs.find(topic);
    return it == local_subs.end() ? nullptr : it->second;
  }
  void add_local_subscription(const std::string& topic, std::weak_ptr<SubscriptionBase> sub);
  void remove_local_subscription(const std::string& topic, const SubscriptionBase* sub);
  size_t local_subscription_count(const std::string& topic) const;
  void add_local_publisher(const std::string& topic, int delta);
  size_t local_publisher_count(const std::string& topic) const;
  mutable std::mutex local_mutex;
  std::map<std::string, std::shared_ptr<const std::vector<std::weak_ptr<SubscriptionBase>>>> local_subs;
  std::map<std::string, size_t> local_pubs;

  // --- executor queue ---
  mutable std::mutex queue_mutex;
  std::condition_variable queue_cv;
  Ring<QueueItem> queue{256};  // grows past 256 only in a burst; never allocates per item after
  bool is_shutdown = false;
  std::atomic<bool> spinning{false};
  // Lock-free view of `queue.size()` and `is_shutdown` for the executor's
  // poll before it blocks (ContextOptions::executor_spin_us).
  std::atomic<size_t> queue_size{0};
  std::atomic<bool> shutdown_flag{false};
  int spin_us = 0;
  // Called with queue_mutex held by subscriptions after adding a pending message. The
  // caller wakes the executor (queue_cv.notify_one()) after releasing queue_mutex: woken
  // while the producer still held it, the executor would block again on the mutex and
  // need a second wake-up from the unlock (on this VM each costs ~10 us of the hop).
  void push_token_locked(std::weak_ptr<SubscriptionBase> sub) {
    queue.push_back(QueueItem{nullptr, std::move(sub)});
    queue_size.store(queue.size(), std::memory_order_release);
  }
  // Polls until work is queued, shutdown, `spin_us` elapsed or `deadline`.
  void poll_for_work(std::chrono::steady_clock::time_point deadline, bool forever);
  void post(std::function<void()> task, bool executor_thread = false);
  // Room in the executor queue for `n` more items without growing (a subscription with a
  // preallocated history reserves its depth of tokens).
  void reserve_queue(size_t n) {
    std::lock_guard<std::mutex> q(queue_mutex);
    queue_reserved += n;
    queue.reserve(queue_reserved);
  }
  size_t queue_reserved = 256;  // guarded by queue_mutex: the initial capacity plus the reservations
  bool run_one(std::chrono::steady_clock::time_point deadline, bool forever);
  // queue_mutex held (`lock`), queue not empty: pops the front item and runs it. True when
  // a task or a callback ran (lock released); false when its subscription was gone or had
  // nothing pending (lock held).
  bool run_front(std::unique_lock<std::mutex>& lock);

  // --- dispatch on receive (ContextOptions::dispatch_on_receive) ---
  bool receive_dispatch = false;
  // Held while any callback or task runs when receive_dispatch is on (order: callback_mutex,
  // then queue_mutex). The receive thread only try_lock()s it: never waits for the executor.
  std::mutex callback_mutex;
  std::exception_ptr deferred_error;  // guarded by queue_mutex: thrown by a callback on a receive thread
  // The calling thread holds callback_mutex as a receive-thread dispatcher: what its callback
  // queues is run by it (drain_inline), so the executor is not woken for it.
  static thread_local bool dispatching_inline;
  // Receive thread, callback_mutex held: spin() is running. Checked under callback_mutex,
  // which spin() takes once after clearing `spinning` on its way out: once spin() has
  // returned, no callback runs on a receive thread any more (the components may go).
  bool executor_spinning() const { return spinning.load(std::memory_order_acquire); }
  // Runs a receive-thread callback and everything it queued, then releases callback_mutex
  // (a template: a std::function of the callback would allocate per message).
  template <class F>
  void run_inline(F&& body) {
    std::unique_lock<std::mutex> cb(callback_mutex, std::adopt_lock);
    dispatching_inline = true;
    try {
      body();
      drain_inline();
    } catch (...) {
      defer_current_exception();
    }
    dispatching_inline = false;
    end_inline(cb);
  }
  void drain_inline();             // what the callback queued, in order, on this thread
  void defer_current_exception();  // rethrown by spin()
  void end_inline(std::unique_lock<std::mutex>& cb);
  void wake_executor() {
    if (!dispatching_inline) queue_cv.notify_one();
  }
  void shutdown();
};

// std::invalid_argument for a depth < 1, a negative deadline or lease, a lease under 1 ms.
void validate_qos(const QosProfile& qos);
dds::DataWriterQos make_writer_qos(dds::Publisher* publisher, const QosProfile& qos);
dds::DataReaderQos make_reader_qos(dds::Subscriber* subscriber, const QosProfile& qos);

// ---------------------------------------------------------------------------
// Publisher

template <class T>
class PublisherImpl : public EndpointBase, public ContextCore::LazyWriter, public dds::DataWriterListener {
 public:
  PublisherImpl(std::shared_ptr<ContextCore> core, std::string topic, const QosProfile& qos)
      : core_(std::move(core)), topic_(std::move(topic)), qos_(qos) {
    validate_qos(qos_);
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    core_->acquire_topic_locked(topic_, dds::TypeSupport(new CountingPubSubType<T, typename PubSubTypeOf<T>::type>()));
    counters_ = topic_counters(topic_);
    loans_ = plain_layout<T, typename PubSubTypeOf<T>::type>().plain;
    // Writers on demand (ContextOptions::writers_on_demand): no DDS writer until a reader
    // of the topic in another participant is known (a VOLATILE writer created later loses
    // nothing that reader could have had). A reader already known: create it now.
    const bool lazy = core_->writers_on_demand && core_->intra_process &&
                      qos_.durability == QosProfile::Durability::Volatile && !core_->remote_reader_known(topic_);
    if (lazy) {
      lazy_.store(true);
      // A placeholder identity (never 0), replaced by the writer's once it exists.
      id_.store(guid_hash(rtps::GUID_t(core_->own_prefix, 0xff000000u | static_cast<uint32_t>(++core_->lazy_ids & 0xffffffu))),
                std::memory_order_relaxed);
      core_->lazy_writers[topic_].push_back(this);
    } else {
      try {
        create_writer_locked();
      } catch (...) {
        core_->release_topic_locked(topic_);
        throw;
      }
    }
    core_->endpoints.insert(this);
    if (core_->intra_process) core_->add_local_publisher(topic_, +1);
    core_->notify_graph_change();
  }

  ~PublisherImpl() override {
    // ros_graph_mutex first (the lock order): the writer leaves its node's entry of
    // ros_discovery_info as it is deleted, and no demand thread lists it in between.
    std::lock_guard<std::mutex> graph_lock(core_->ros_graph_mutex);
    bool context_alive = false;
    {
      std::lock_guard<std::mutex> lk(core_->entity_mutex);
      context_alive = core_->participant != nullptr;  // else the participant left with its record
      detach_locked();
      core_->endpoints.erase(this);
    }
    if (!ros_listed_ || !context_alive) return;
    try {
      if (core_->ros_graph_record_locked(ros_ns_, ros_name_, ros_gid_, /*is_writer=*/true, /*listed=*/false))
        core_->ros_graph_announce_locked();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "omni::core: ros_discovery_info: %s\n", e.what());
    }
  }

  // ros_graph_mutex held, ros_graph not null (Context::add_ros_node_publisher): the writer
  // belongs to node (ns, name); it is listed now if it exists. True if the record changed.
  bool set_ros_node_locked(const std::string& ns, const std::string& name) {
    bool changed = false;
    if (ros_listed_ && (ns != ros_ns_ || name != ros_name_)) {  // moved to another node
      changed = core_->ros_graph_record_locked(ros_ns_, ros_name_, ros_gid_, /*is_writer=*/true, /*listed=*/false);
      ros_listed_ = false;
    }
    has_ros_node_ = true;
    ros_ns_ = ns;
    ros_name_ = name;
    return list_in_ros_graph_locked() || changed;
  }

  // ros_graph_mutex held: a writer that exists now goes into its node's entry (once).
  bool list_in_ros_graph_locked() override {
    if (!has_ros_node_ || ros_listed_) return false;
    const Gid writer = gid();
    if (writer == Gid{}) return false;  // on demand, not created (yet)
    ros_listed_ = true;
    ros_gid_ = writer;
    return core_->ros_graph_record_locked(ros_ns_, ros_name_, ros_gid_, /*is_writer=*/true, /*listed=*/true);
  }

  // entity_mutex held: the DDS writer (now, or on demand).
  // write_mutex_ is held across the creation: the writer matches the remote readers
  // inside create_datawriter() (on_publication_matched), and a publish() that sees that
  // match must wait for writer_ instead of finding it still null and dropping the sample.
  void create_writer_locked() override {
    if (detached_.load()) return;
    std::lock_guard<std::mutex> wl(write_mutex_);
    dds::DataWriter* w = core_->publisher->create_datawriter(core_->topics.at(topic_).topic,
                                                             make_writer_qos(core_->publisher, qos_), this,
                                                             dds::StatusMask::publication_matched());
    if (w == nullptr) throw std::runtime_error("omni::core: cannot create DataWriter on " + topic_ + core_->security_note);
    writer_ = w;
    gid_ = gid_of(w->guid());
    id_.store(guid_hash(w->guid()), std::memory_order_relaxed);
    lazy_.store(false, std::memory_order_release);
    core_->notify_graph_change();
  }

  void detach_locked() override {
    if (detached_.exchange(true)) return;
    if (lazy_.load()) {
      auto it = core_->lazy_writers.find(topic_);
      if (it != core_->lazy_writers.end()) {
        auto& v = it->second;
        v.erase(std::remove(v.begin(), v.end(), static_cast<ContextCore::LazyWriter*>(this)), v.end());
        if (v.empty()) core_->lazy_writers.erase(it);
      }
    }
    {
      std::lock_guard<std::mutex> wl(write_mutex_);
      if (writer_ != nullptr) {
        writer_->set_listener(nullptr);
        core_->publisher->delete_datawriter(writer_);
        writer_ = nullptr;
      }
    }
    core_->release_topic_locked(topic_);
    if (core_->intra_process) core_->add_local_publisher(topic_, -1);
    core_->notify_graph_change();
  }

  void publish(const T& msg);

  size_t matched_subscriptions() const {
    return static_cast<size_t>(remote_readers_.load()) +
           (core_->intra_process ? core_->local_subscription_count(topic_) : 0);
  }
  bool wait_for_subscriptions(size_t n, std::chrono::milliseconds timeout) const {
    return core_->wait_graph(timeout, [&] { return matched_subscriptions() >= n; });
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) const {
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return lazy_.load() && !detached_.load();  // on demand, none yet: nothing to acknowledge
    const auto ns = timeout.count() * 1000000LL;
    Duration_t d(static_cast<int32_t>(ns / 1000000000LL), static_cast<uint32_t>(ns % 1000000000LL));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }
  uint64_t published() const { return published_.load(); }
  uint64_t loaned() const { return loaned_.load(); }
  bool loans_samples() const { return loans_; }
  Gid gid() const {
    std::lock_guard<std::mutex> wl(write_mutex_);
    return gid_;  // all zero while an on-demand writer does not exist
  }
  const std::string& topic() const { return topic_; }

  // DataWriterListener (Fast DDS thread).
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    const rtps::GUID_t reader = rtps::iHandle2GUID(status.last_subscription_handle);
    // Our own participant's readers belong to local subscriptions that are
    // served intra-process; they must not make us serialise.
    if (core_->intra_process && reader.guidPrefix == core_->own_prefix) return;
    remote_readers_.fetch_add(status.current_count_change);
    core_->notify_graph_change();
  }

 private:
  std::shared_ptr<ContextCore> core_;
  const std::string topic_;
  const QosProfile qos_;
  mutable std::mutex write_mutex_;  // guards writer_ against detach during publish
  Gid gid_{};
  dds::DataWriter* writer_ = nullptr;
  std::atomic<bool> lazy_{false};  // no writer yet, waiting for a remote reader (changed under write_mutex_)
  std::atomic<bool> detached_{false};
  std::atomic<uint64_t> id_{0};
  std::atomic<int> remote_readers_{0};
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> loaned_{0};
  bool loans_ = false;
  std::shared_ptr<TopicCounters> counters_;
  // Its node in ros_discovery_info (Context::add_ros_node_publisher); core_->ros_graph_mutex.
  bool has_ros_node_ = false;
  bool ros_listed_ = false;  // ros_gid_ is in the node's writers
  std::string ros_ns_, ros_name_;
  Gid ros_gid_{};

  // write_mutex_ held, writer_ != nullptr.
  void write_locked(const T& msg);
};

// ---------------------------------------------------------------------------
// Subscription

template <class T>
class SubscriptionImpl : public SubscriptionBase,
                         public EndpointBase,
                         public dds::DataReaderListener,
                         public std::enable_shared_from_this<SubscriptionImpl<T>> {
 public:
  using Callback = std::function<void(const T&, const MessageInfo&)>;

  SubscriptionImpl(std::shared_ptr<ContextCore> core, std::string topic, Callback cb, const QosProfile& qos,
                   const SubscriptionEvents& events = {})
      : core_(std::move(core)), topic_(std::move(topic)), callback_(std::move(cb)), qos_(qos), events_(events) {
    if (!callback_) throw std::invalid_argument("omni::core: empty subscription callback for " + topic_);
    validate_qos(qos_);
  }

  // Second phase (needs shared_from_this): create the reader and register
  // for intra-process delivery.
  void start() {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry =
        core_->acquire_topic_locked(topic_, dds::TypeSupport(new CountingPubSubType<T, typename PubSubTypeOf<T>::type>()));
    // Register locally before the reader exists, so no sample can arrive on
    // either path before the other is ready.
    if (core_->intra_process) core_->add_local_subscription(topic_, this->weak_from_this());
    dds::StatusMask mask = dds::StatusMask::data_available() << dds::StatusMask::subscription_matched();
    if (qos_.deadline.count() > 0) mask << dds::StatusMask::requested_deadline_missed();
    if (events_.liveliness_changed) mask << dds::StatusMask::liveliness_changed();
    const dds::DataReaderQos reader_qos = make_reader_qos(core_->subscriber, qos_);
    // A profile with preallocated histories (config/fastdds_realtime.xml) gets our
    // queues at their full size too: the pending ring holds `depth` samples and the
    // executor queue their tokens, so a burst behind a descheduled executor never
    // grows (allocates) them. Otherwise they start small and grow on demand.
    if (reader_qos.endpoint().history_memory_policy == rtps::PREALLOCATED_MEMORY_MODE) {
      {
        std::lock_guard<std::mutex> q(core_->queue_mutex);
        pending_.reserve(static_cast<size_t>(qos_.depth));
      }
      core_->reserve_queue(static_cast<size_t>(qos_.depth));
    }
    data_sharing_ = reader_qos.data_sharing().kind() != dds::OFF;
    reader_ = core_->subscriber->create_datareader(entry.topic, reader_qos, this, mask);
    if (reader_ == nullptr) {
      if (core_->intra_process) core_->remove_local_subscription(topic_, this);
      core_->release_topic_locked(topic_);
      throw std::runtime_error("omni::core: cannot create DataReader on " + topic_ + core_->security_note);
    }
    gid_ = gid_of(reader_->guid());
    core_->endpoints.insert(this);
    core_->notify_graph_change();
  }

  ~SubscriptionImpl() override {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (reader_ != nullptr) detach_locked();
    core_->endpoints.erase(this);
  }

  void detach_locked() override {
    if (reader_ == nullptr) return;
    if (core_->intra_process) core_->remove_local_subscription(topic_, this);
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
    reader_ = nullptr;
    core_->release_topic_locked(topic_);
    {
      std::lock_guard<std::mutex> q(core_->queue_mutex);
      pending_.clear();
    }
    core_->notify_graph_change();
  }

  // Intra-process path and DDS path both end here. The message is copied (or
  // moved) into the subscription's ring of pending samples: no allocation per
  // message once the ring has its steady-state size.
  template <class M>
  void enqueue(M&& msg, const MessageInfo& info) {
    last_sample_steady_ns_.store(steady_ns(), std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> q(core_->queue_mutex);
      if (core_->is_shutdown) return;
      if (pending_.size() >= static_cast<size_t>(qos_.depth)) {
        // KEEP_LAST applies to samples waiting for the executor too: drop the
        // oldest. Its queue token is still queued and will deliver the next
        // one, so no new token is pushed and tokens == pending stays true.
        pending_.pop_front();
        dropped_.fetch_add(1, std::memory_order_relaxed);
        pending_.push_back(Pending{std::forward<M>(msg), info});
        return;
      }
      pending_.push_back(Pending{std::forward<M>(msg), info});
      core_->push_token_locked(this->weak_from_this());
    }
    core_->wake_executor();  // after the unlock (see push_token_locked)
  }

  // A sample from another participant (Fast DDS's receive thread): with dispatch on
  // receive, run the callback on this thread when the executor is idle and nothing at all
  // waits in its queue; else queue it for the executor. "Nothing at all", not only nothing
  // of this subscription: a sample queued on another topic a moment ago (the executor was
  // busy) runs first, so callbacks keep the order in which their samples arrived, across
  // topics too, as with dispatch: executor (a status that arrived before the report it
  // caused is seen before it).
  template <class M>
  void receive(M&& msg, const MessageInfo& info) {
    if (core_->receive_dispatch && core_->callback_mutex.try_lock()) {
      bool direct = false;
      if (core_->executor_spinning()) {
        std::lock_guard<std::mutex> q(core_->queue_mutex);
        // Every pending sample has its token in the queue: an empty queue means nothing
        // of this subscription waits either.
        direct = !core_->is_shutdown && core_->queue.empty();
      }
      if (direct) {
        last_sample_steady_ns_.store(steady_ns(), std::memory_order_relaxed);
        received_.fetch_add(1, std::memory_order_relaxed);
        core_->run_inline([&] { callback_(msg, info); });  // unlocks callback_mutex
        return;
      }
      core_->callback_mutex.unlock();
    }
    enqueue(std::forward<M>(msg), info);
  }

  bool deliver_front(std::unique_lock<std::mutex>& lock) override {
    if (pending_.empty()) return false;
    // Out of the ring before the lock is released (a producer may reuse the slot).
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    lock.unlock();
    received_.fetch_add(1, std::memory_order_relaxed);
    callback_(p.msg, p.info);
    return true;
  }

  // DataReaderListener (Fast DDS thread): drain the reader into our queue.
  void on_data_available(dds::DataReader* reader) override {
    if (plain_layout<T, typename PubSubTypeOf<T>::type>().plain) {
      take_loaned(reader);
      return;
    }
    dds::SampleInfo info;
    for (;;) {
      T msg;
      if (reader->take_next_sample(&msg, &info) != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;  // dispose/unregister notifications carry no data
      const rtps::GUID_t& writer = info.sample_identity.writer_guid();
      // Samples written by our own participant were already delivered
      // intra-process by Publisher::publish(); never deliver twice.
      if (core_->intra_process && writer.guidPrefix == core_->own_prefix) continue;
      MessageInfo mi;
      mi.source_timestamp_ns = info.source_timestamp.to_ns();
      mi.reception_timestamp_ns = info.reception_timestamp.to_ns();
      mi.intra_process = false;
      mi.publisher_id = guid_hash(writer);
      receive(std::move(msg), mi);
    }
  }

  // Plain types: read loaned samples, which for a plain type are the received
  // payload's bytes themselves (no deserialisation; with data sharing, the
  // writer's shared-memory pool). Samples of our own participant are dropped
  // without ever being decoded; the others are copied once, into the
  // subscription's ring of pending samples.
  //
  // read(NOT_READ), not take(): Fast DDS 2.9's DataReaderHistory erases an
  // instance from its std::map of instances with data when a take() empties
  // it, and add_to_instance() inserts it again (a map node: one heap
  // allocation) for the next sample, i.e. once per message when the reader
  // keeps up. The samples read at the previous notification are taken first,
  // while the new (unread) ones keep the instance non-empty, so it never empties
  // and the hop allocates nothing; the history holds one notification's samples,
  // so neither call scans more than a few.
  void take_loaned(dds::DataReader* reader) {
    // With data sharing the samples are taken at once: a sample left in
    // the reader's history until the next notification (the read pattern below) cost each
    // hop ~9 us more (omni_bench_latency, 4 alternating A/B runs, ends pinned to CPUs 0
    // and 1: 60.5 -> 51.5 us through the executor, 57.9 -> 48.7 us with dispatch on receive;
    // raw Fast DDS's listener 41 us). The map-node allocation that the read pattern avoids
    // matters to the preallocated profile only, which has no data sharing.
    if (data_sharing_) {
      deliver_batches(reader, /*take=*/true);
      return;
    }
    if (reader->get_unread_count() > 0) {
      dds::LoanableSequence<T> old;
      dds::SampleInfoSeq old_infos;
      if (reader->take(old, old_infos, dds::LENGTH_UNLIMITED, dds::READ_SAMPLE_STATE, dds::ANY_VIEW_STATE,
                       dds::ANY_INSTANCE_STATE) == ReturnCode_t::RETCODE_OK)
        reader->return_loan(old, old_infos);
    }
    deliver_batches(reader, /*take=*/false);
  }

  // Hands on the reader's samples in batches of at most kBatch: take=false reads the NOT_READ
  // ones (they stay in the history, see take_loaned), take=true takes every sample. Each
  // batch is copied out and its loan returned before the samples are handed on, so a
  // callback run here (dispatch on receive) never runs while this reader holds a loan.
  void deliver_batches(dds::DataReader* reader, bool take) {
    constexpr int kBatch = 8;
    std::array<T, kBatch> msgs;
    std::array<MessageInfo, kBatch> mis;
    for (;;) {
      int n = 0;
      {
        dds::LoanableSequence<T> data;
        dds::SampleInfoSeq infos;
        const ReturnCode_t rc =
            take ? reader->take(data, infos, kBatch, dds::ANY_SAMPLE_STATE, dds::ANY_VIEW_STATE, dds::ANY_INSTANCE_STATE)
                 : reader->read(data, infos, kBatch, dds::NOT_READ_SAMPLE_STATE, dds::ANY_VIEW_STATE,
                                dds::ANY_INSTANCE_STATE);
        if (rc != ReturnCode_t::RETCODE_OK) break;
        for (dds::LoanableCollection::size_type i = 0; i < data.length(); ++i) {
          const dds::SampleInfo& info = infos[i];
          if (!info.valid_data) continue;  // dispose/unregister notifications carry no data
          const rtps::GUID_t& writer = info.sample_identity.writer_guid();
          // Samples written by our own participant were already delivered
          // intra-process by Publisher::publish(); never deliver twice.
          if (core_->intra_process && writer.guidPrefix == core_->own_prefix) continue;
          msgs[n] = data[i];
          // A data-sharing writer may recycle the slot once the sample is
          // acknowledged; Fast DDS tells whether it changed under the copy.
          if (!reader->is_sample_valid(&data[i], &info)) {
            dropped_.fetch_add(1, std::memory_order_relaxed);
            continue;
          }
          MessageInfo& mi = mis[n++];
          mi.source_timestamp_ns = info.source_timestamp.to_ns();
          mi.reception_timestamp_ns = info.reception_timestamp.to_ns();
          mi.intra_process = false;
          mi.publisher_id = guid_hash(writer);
        }
        reader->return_loan(data, infos);
      }
      for (int i = 0; i < n; ++i) receive(msgs[i], mis[i]);
    }
  }

  // DDS events (Fast DDS thread, with the reader's mutex held): hand them to the executor
  // as tasks, so they run on its thread in order with the samples.
  void on_requested_deadline_missed(dds::DataReader*, const dds::RequestedDeadlineMissedStatus&) override {
    // Fast DDS's timer sees only DDS samples; a co-located writer's samples come
    // intra-process and never reach the reader's history. A miss is real only if no
    // sample came on either path within the deadline (less 10%: Fast DDS's timer runs from
    // its reception time, slightly before our enqueue time of the same sample).
    const int64_t last = last_sample_steady_ns_.load(std::memory_order_relaxed);
    if (last != 0 && steady_ns() - last < qos_.deadline.count() * 9 / 10) return;
    DeadlineMissedStatus st;
    st.total_count = deadline_misses_.fetch_add(1, std::memory_order_relaxed) + 1;
    st.last_sample_steady_ns = last;
    if (!events_.deadline_missed) return;
    std::weak_ptr<SubscriptionImpl<T>> self = this->weak_from_this();
    core_->post([self, st] {
      if (auto sub = self.lock()) sub->events_.deadline_missed(st);
    });
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& status) override {
    if (!events_.liveliness_changed) return;
    LivelinessChangedStatus st;
    st.alive_count = status.alive_count;
    st.not_alive_count = status.not_alive_count;
    st.alive_count_change = status.alive_count_change;
    st.not_alive_count_change = status.not_alive_count_change;
    std::weak_ptr<SubscriptionImpl<T>> self = this->weak_from_this();
    core_->post([self, st] {
      if (auto sub = self.lock()) sub->events_.liveliness_changed(st);
    });
  }
  uint64_t deadline_misses() const { return deadline_misses_.load(); }

  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    const rtps::GUID_t writer = rtps::iHandle2GUID(status.last_publication_handle);
    if (core_->intra_process && writer.guidPrefix == core_->own_prefix) return;  // counted as local
    remote_writers_.fetch_add(status.current_count_change);
    core_->notify_graph_change();
  }

  size_t matched_publishers() const {
    return static_cast<size_t>(remote_writers_.load()) +
           (core_->intra_process ? core_->local_publisher_count(topic_) : 0);
  }
  bool wait_for_publishers(size_t n, std::chrono::milliseconds timeout) const {
    return core_->wait_graph(timeout, [&] { return matched_publishers() >= n; });
  }
  uint64_t received() const { return received_.load(); }
  uint64_t dropped() const { return dropped_.load(); }
  Gid gid() const { return gid_; }
  const std::string& topic() const { return topic_; }

 private:
  struct Pending {
    T msg;
    MessageInfo info;
  };
  std::shared_ptr<ContextCore> core_;
  const std::string topic_;
  const Callback callback_;
  const QosProfile qos_;
  const SubscriptionEvents events_;
  Gid gid_{};
  dds::DataReader* reader_ = nullptr;
  bool data_sharing_ = false;  // the reader may use Fast DDS data sharing (take_loaned)
  std::atomic<int64_t> last_sample_steady_ns_{0};
  std::atomic<uint64_t> deadline_misses_{0};
  static int64_t steady_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  Ring<Pending> pending_{static_cast<size_t>(std::min(qos_.depth, 16))};  // guarded by core_->queue_mutex
  std::atomic<int> remote_writers_{0};
  std::atomic<uint64_t> received_{0};
  std::atomic<uint64_t> dropped_{0};
};

template <class T>
void PublisherImpl<T>::publish(const T& msg) {
  // No lock is held during the intra-process hand-over: releasing the last
  // reference to a subscription destroys it, which takes entity_mutex.
  if (detached_.load()) return;  // Context (or this publisher) torn down
  published_.fetch_add(1, std::memory_order_relaxed);
  counters_->published.fetch_add(1, std::memory_order_relaxed);
  note_publish_time();
  if (core_->intra_process) {
    // An on-demand writer being created (it matched, its constructor has not returned):
    // wait for it, so that this sample carries the writer's identity on both paths.
    if (lazy_.load(std::memory_order_acquire) && remote_readers_.load() > 0) std::lock_guard<std::mutex> wl(write_mutex_);
    auto subs = core_->local_subscriptions(topic_);
    if (subs && !subs->empty()) {
      // Copied into each local subscription's ring (no allocation per message).
      MessageInfo info;
      info.source_timestamp_ns = now_ns();
      info.reception_timestamp_ns = info.source_timestamp_ns;
      info.intra_process = true;
      info.publisher_id = id_.load(std::memory_order_relaxed);
      for (const auto& weak : *subs) {
        if (auto sub = weak.lock()) static_cast<SubscriptionImpl<T>*>(sub.get())->enqueue(msg, info);
      }
    }
    // Skip DDS (and its serialisation) when nobody outside this participant
    // listens. This is safe for VOLATILE topics: a reader that matches later
    // would not receive earlier samples anyway, and remote_readers_ is
    // updated on match, so it gets every sample published after that.
    // TRANSIENT_LOCAL must keep its history for late joiners: always write.
    if (remote_readers_.load() == 0 && qos_.durability == QosProfile::Durability::Volatile) {
      counters_->intra_only.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  std::lock_guard<std::mutex> wl(write_mutex_);
  if (writer_ != nullptr) write_locked(msg);
}

template <class T>
void PublisherImpl<T>::write_locked(const T& msg) {
  if (loans_) {
    // Zero copy: borrow the sample from the writer's payload pool (shared
    // memory when data sharing is on), put the message bytes there (for a
    // plain type this memcpy is the whole serialisation) and write the loan.
    void* sample = nullptr;
    if (writer_->loan_sample(sample, dds::DataWriter::LoanInitializationKind::NO_LOAN_INITIALIZATION) ==
        ReturnCode_t::RETCODE_OK) {
      const PlainLayout& layout = plain_layout<T, typename PubSubTypeOf<T>::type>();
      auto* bytes = static_cast<unsigned char*>(sample);
      std::memcpy(bytes, &msg, layout.cdr_size);
      for (uint16_t pad : layout.padding) bytes[pad] = 0;
      if (layout.loan_size > layout.cdr_size) std::memset(bytes + layout.cdr_size, 0, layout.loan_size - layout.cdr_size);
      // The encapsulation header in front of the sample: Fast DDS sets byte 1
      // (CDR_LE); the others are whatever the pooled buffer held. Identifier
      // high byte and options must be 0 (XCDR1, no padding announced).
      unsigned char* header = bytes - rtps::SerializedPayload_t::representation_header_size;
      header[0] = 0x00;
      header[2] = 0x00;
      header[3] = 0x00;
      if (writer_->write(sample, rtps::c_InstanceHandle_Unknown) == ReturnCode_t::RETCODE_OK) {
        loaned_.fetch_add(1, std::memory_order_relaxed);
        counters_->dds_loaned.fetch_add(1, std::memory_order_relaxed);
        g_loaned_writes.fetch_add(1, std::memory_order_relaxed);
      } else {
        // A failed write (history full past max_blocking_time) gives the loan back to us.
        writer_->discard_loan(sample);
      }
      return;
    }
    // Pool exhausted (cannot happen with KEEP_LAST, but be safe): the copying path.
  }
  writer_->write(const_cast<T*>(&msg));
  counters_->dds_serialized.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace omni::core::detail
