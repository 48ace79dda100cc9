// The typed publisher: intra-process hand-over to local subscriptions, DDS writes from loaned
// samples, writers on demand.
#pragma once

#include "context_core.hpp"

namespace omni::core::detail {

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
      const rtps::GUID_t placeholder(core_->own_prefix, 0xff000000u | static_cast<uint32_t>(++core_->lazy_ids & 0xffffffu));
      id_.store(guid_hash(placeholder), std::memory_order_relaxed);
      set_identity(gid_of(placeholder));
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
    set_identity(gid_);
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

  void publish(const T& msg, bool end_of_run = false);
  void set_sender_token(const Gid& token) {
    std::lock_guard<std::mutex> wl(write_mutex_);
    token_ = token;
    has_token_.store(token != Gid{}, std::memory_order_release);
  }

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
  Gid token_{};  // set_sender_token (write_mutex_; read without it once has_token_ is seen)
  std::atomic<bool> has_token_{false};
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
  void write_locked(const T& msg, bool end_of_run);
  // The GUID intra-process samples carry (the writer's, or the placeholder's until a writer
  // on demand exists), lock-free: publish() must not wait for a DDS write in progress.
  std::array<std::atomic<uint64_t>, 2> identity_{};
  void set_identity(const Gid& g) {
    uint64_t w[2];
    std::memcpy(w, g.data(), sizeof w);
    identity_[0].store(w[0], std::memory_order_relaxed);
    identity_[1].store(w[1], std::memory_order_relaxed);
  }
  Gid identity_gid() const {
    const uint64_t w[2] = {identity_[0].load(std::memory_order_relaxed), identity_[1].load(std::memory_order_relaxed)};
    Gid g;
    std::memcpy(g.data(), w, sizeof w);
    return g;
  }
};

}  // namespace omni::core::detail
