// Private implementation of omni/core/transport.hpp. This is the only place
// (with transport.cpp / message_types.cpp) that sees Fast DDS.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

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

#include "omni/core/transport.hpp"

namespace omni::core::detail {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Duration_t = eprosima::fastrtps::Duration_t;  // seconds + nanosec (DDS durations)

// --- serialisation counters (debug::serialize_calls) ------------------------
extern std::atomic<uint64_t> g_serialize_calls;
extern std::atomic<uint64_t> g_deserialize_calls;

// Wraps a fastddsgen TopicDataType and counts (de)serialisations, so tests
// can tell a DDS hop from an intra-process hand-over. Type name, size and
// plain/bounded flags are the generated ones, so the wire is unchanged.
template <class GeneratedPubSubType>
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
};

// Maps a message struct to its generated TopicDataType; specialised for
// every entry of OMNI_CORE_MESSAGE_TYPES in message_types.cpp.
template <class T>
struct PubSubTypeOf;

int64_t now_ns();
uint64_t guid_hash(const rtps::GUID_t& guid);

class SubscriptionBase;
class ContextCore;

// Anything owning a DDS entity of the participant; the Context detaches all
// of them before deleting the participant.
class EndpointBase {
 public:
  virtual ~EndpointBase() = default;
  // Called with ContextCore::entity_mutex held. Deletes the DDS entity.
  virtual void detach_locked() = 0;
};

// One queued executor item: either a posted task or "deliver the oldest
// pending message of this subscription".
struct QueueItem {
  std::function<void()> task;
  std::weak_ptr<SubscriptionBase> subscription;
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

  // Registers the type if needed and returns the topic entry (refs + 1).
  // Throws std::invalid_argument on a type clash. entity_mutex must be held.
  TopicEntry& acquire_topic_locked(const std::string& name, dds::TypeSupport type);
  void release_topic_locked(const std::string& name);
  void teardown();  // ~Context

  // --- graph changes (matching), for wait_for_* ---
  mutable std::mutex graph_mutex;
  mutable std::condition_variable graph_cv;
  void notify_graph_change() {
    { std::lock_guard<std::mutex> lk(graph_mutex); }
    graph_cv.notify_all();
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
  std::deque<QueueItem> queue;
  bool is_shutdown = false;
  std::atomic<bool> spinning{false};
  // Called with queue_mutex held by subscriptions after adding a pending message.
  void push_token_locked(std::weak_ptr<SubscriptionBase> sub) {
    queue.push_back(QueueItem{nullptr, std::move(sub)});
    queue_cv.notify_one();
  }
  void post(std::function<void()> task);
  bool run_one(std::chrono::steady_clock::time_point deadline, bool forever);
  void shutdown();
};

dds::DataWriterQos make_writer_qos(dds::Publisher* publisher, const QosProfile& qos);
dds::DataReaderQos make_reader_qos(dds::Subscriber* subscriber, const QosProfile& qos);

// ---------------------------------------------------------------------------
// Publisher

template <class T>
class PublisherImpl : public EndpointBase, public dds::DataWriterListener {
 public:
  PublisherImpl(std::shared_ptr<ContextCore> core, std::string topic, const QosProfile& qos)
      : core_(std::move(core)), topic_(std::move(topic)), qos_(qos) {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry =
        core_->acquire_topic_locked(topic_, dds::TypeSupport(new CountingPubSubType<typename PubSubTypeOf<T>::type>()));
    writer_ = core_->publisher->create_datawriter(entry.topic, make_writer_qos(core_->publisher, qos_), this,
                                                 dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      core_->release_topic_locked(topic_);
      throw std::runtime_error("omni::core: cannot create DataWriter on " + topic_);
    }
    id_ = guid_hash(writer_->guid());
    core_->endpoints.insert(this);
    if (core_->intra_process) core_->add_local_publisher(topic_, +1);
    core_->notify_graph_change();
  }

  ~PublisherImpl() override {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (writer_ != nullptr) detach_locked();
    core_->endpoints.erase(this);
  }

  void detach_locked() override {
    detached_.store(true);
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return;
    writer_->set_listener(nullptr);
    core_->publisher->delete_datawriter(writer_);
    writer_ = nullptr;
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
    if (writer_ == nullptr) return false;
    const auto ns = timeout.count() * 1000000LL;
    Duration_t d(static_cast<int32_t>(ns / 1000000000LL), static_cast<uint32_t>(ns % 1000000000LL));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }
  uint64_t published() const { return published_.load(); }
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
  dds::DataWriter* writer_ = nullptr;
  std::atomic<bool> detached_{false};
  uint64_t id_ = 0;
  std::atomic<int> remote_readers_{0};
  std::atomic<uint64_t> published_{0};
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

  SubscriptionImpl(std::shared_ptr<ContextCore> core, std::string topic, Callback cb, const QosProfile& qos)
      : core_(std::move(core)), topic_(std::move(topic)), callback_(std::move(cb)), qos_(qos) {
    if (!callback_) throw std::invalid_argument("omni::core: empty subscription callback for " + topic_);
    if (qos_.depth < 1) throw std::invalid_argument("omni::core: QoS depth must be >= 1");
  }

  // Second phase (needs shared_from_this): create the reader and register
  // for intra-process delivery.
  void start() {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry =
        core_->acquire_topic_locked(topic_, dds::TypeSupport(new CountingPubSubType<typename PubSubTypeOf<T>::type>()));
    // Register locally before the reader exists, so no sample can arrive on
    // either path before the other is ready.
    if (core_->intra_process) core_->add_local_subscription(topic_, this->weak_from_this());
    reader_ = core_->subscriber->create_datareader(
        entry.topic, make_reader_qos(core_->subscriber, qos_), this,
        dds::StatusMask::data_available() << dds::StatusMask::subscription_matched());
    if (reader_ == nullptr) {
      if (core_->intra_process) core_->remove_local_subscription(topic_, this);
      core_->release_topic_locked(topic_);
      throw std::runtime_error("omni::core: cannot create DataReader on " + topic_);
    }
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

  // Intra-process path and DDS path both end here.
  void enqueue(std::shared_ptr<const T> msg, const MessageInfo& info) {
    std::lock_guard<std::mutex> q(core_->queue_mutex);
    if (core_->is_shutdown) return;
    if (pending_.size() >= static_cast<size_t>(qos_.depth)) {
      // KEEP_LAST applies to samples waiting for the executor too: drop the
      // oldest. Its queue token is still queued and will deliver the next
      // one, so no new token is pushed and tokens == pending stays true.
      pending_.pop_front();
      dropped_.fetch_add(1, std::memory_order_relaxed);
      pending_.push_back(Pending{std::move(msg), info});
      return;
    }
    pending_.push_back(Pending{std::move(msg), info});
    core_->push_token_locked(this->weak_from_this());
  }

  bool deliver_front(std::unique_lock<std::mutex>& lock) override {
    if (pending_.empty()) return false;
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    lock.unlock();
    received_.fetch_add(1, std::memory_order_relaxed);
    callback_(*p.msg, p.info);
    return true;
  }

  // DataReaderListener (Fast DDS thread): drain the reader into our queue.
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    for (;;) {
      auto msg = std::make_shared<T>();
      if (reader->take_next_sample(msg.get(), &info) != ReturnCode_t::RETCODE_OK) break;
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
      enqueue(std::move(msg), mi);
    }
  }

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
  const std::string& topic() const { return topic_; }

 private:
  struct Pending {
    std::shared_ptr<const T> msg;
    MessageInfo info;
  };
  std::shared_ptr<ContextCore> core_;
  const std::string topic_;
  const Callback callback_;
  const QosProfile qos_;
  dds::DataReader* reader_ = nullptr;
  std::deque<Pending> pending_;  // guarded by core_->queue_mutex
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
  if (core_->intra_process) {
    auto subs = core_->local_subscriptions(topic_);
    if (subs && !subs->empty()) {
      // One immutable copy shared by every local subscription.
      auto shared = std::make_shared<const T>(msg);
      MessageInfo info;
      info.source_timestamp_ns = now_ns();
      info.reception_timestamp_ns = info.source_timestamp_ns;
      info.intra_process = true;
      info.publisher_id = id_;
      for (const auto& weak : *subs) {
        if (auto sub = weak.lock()) static_cast<SubscriptionImpl<T>*>(sub.get())->enqueue(shared, info);
      }
    }
    // Skip DDS (and its serialisation) when nobody outside this participant
    // listens. This is safe for VOLATILE topics: a reader that matches later
    // would not receive earlier samples anyway, and remote_readers_ is
    // updated on match, so it gets every sample published after that.
    // TRANSIENT_LOCAL must keep its history for late joiners: always write.
    if (remote_readers_.load() == 0 && qos_.durability == QosProfile::Durability::Volatile) return;
  }
  std::lock_guard<std::mutex> wl(write_mutex_);
  if (writer_ != nullptr) writer_->write(const_cast<T*>(&msg));
}

}  // namespace omni::core::detail
