// The typed subscription: DDS reads of loaned samples, intra-process deliveries, the pending
// ring, dispatch on receive or on the executor, deadline and liveliness events.
#pragma once

#include "publisher_impl.hpp"

namespace omni::core::detail {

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

  // DataReaderListener (Fast DDS thread): drain the reader into our queue. Fast DDS decodes
  // every sample on this thread, in CountingPubSubType::deserialize, which refuses a
  // malformed one (type_support.hpp): Fast DDS removes it from the history, and it is counted
  // here (malformed()), never handed on.
  void on_data_available(dds::DataReader* reader) override {
    const uint64_t refused_before = thread_malformed_samples();
    if (plain_layout<T, typename PubSubTypeOf<T>::type>().plain) {
      read_plain(reader);
    } else {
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
        fill_info(mi, info, writer);
        receive(std::move(msg), mi);
      }
    }
    const uint64_t refused = thread_malformed_samples() - refused_before;
    if (refused > 0) note_malformed(reader, refused);
  }

  // Plain types: the samples are decoded into buffers of this thread (no loan: a loaned
  // sample of a plain type is the received payload's bytes themselves, however many there
  // are, so a truncated or oversized payload would be handed on as a sample), then copied
  // into the subscription's ring of pending samples. Samples of our own participant are
  // decoded but never handed on.
  //
  // read(NOT_READ), not take(): Fast DDS 2.9's DataReaderHistory erases an
  // instance from its std::map of instances with data when a take() empties
  // it, and add_to_instance() inserts it again (a map node: one heap
  // allocation) for the next sample, i.e. once per message when the reader
  // keeps up. The samples read at the previous notification are taken first
  // (with a loan: not decoded again), while the new (unread) ones keep the
  // instance non-empty, so it never empties and the hop allocates nothing; the
  // history holds one notification's samples, so neither call scans more than a few.
  void read_plain(dds::DataReader* reader) {
    // With data sharing the samples are taken at once: a sample left in the reader's
    // history until the next notification (the read pattern below) makes each hop slower.
    // The map-node allocation that the read pattern avoids matters to the preallocated
    // profile only, which has no data sharing.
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
  // ones (they stay in the history, see read_plain), take=true takes every sample. Fast DDS
  // decodes them into the subscription's batch buffers (allocated with it; with ownership,
  // so Fast DDS itself checks a data-sharing slot that the writer recycled under the copy).
  // Fast DDS calls on_data_available of one reader under that reader's mutex
  // (StatelessReader/StatefulReader::change_received), so the buffers have one user at a
  // time; each batch is copied out before it is handed on, so a callback run here (dispatch
  // on receive) may read again.
  void deliver_batches(dds::DataReader* reader, bool take) {
    dds::LoanableSequence<T>& data = batch_;
    dds::SampleInfoSeq& infos = batch_infos_;
    std::array<T, kBatch> msgs;
    std::array<MessageInfo, kBatch> mis;
    // Samples of our own participant are not decoded (OwnedRead, type_support.hpp).
    OwnedRead owned;
    owned.slots = data.buffer();
    owned.infos = &infos;
    owned.n = kBatch;
    owned.own = core_->own_prefix;
    for (;;) {
      int n = 0;
      // Fast DDS appends after a collection's length: empty them first, infos without a writer.
      infos.length(kBatch);
      for (int i = 0; i < kBatch; ++i) infos[i].sample_identity = rtps::SampleIdentity::unknown();
      data.length(0);
      infos.length(0);
      if (core_->intra_process) current_owned_read() = &owned;  // for this read only
      const ReturnCode_t rc =
          take ? reader->take(data, infos, kBatch, dds::ANY_SAMPLE_STATE, dds::ANY_VIEW_STATE, dds::ANY_INSTANCE_STATE)
               : reader->read(data, infos, kBatch, dds::NOT_READ_SAMPLE_STATE, dds::ANY_VIEW_STATE,
                              dds::ANY_INSTANCE_STATE);
      current_owned_read() = nullptr;
      if (rc != ReturnCode_t::RETCODE_OK) break;
      for (dds::LoanableCollection::size_type i = 0; i < data.length(); ++i) {
        const dds::SampleInfo& info = infos[i];
        if (!info.valid_data) continue;  // dispose/unregister notifications carry no data
        const rtps::GUID_t& writer = info.sample_identity.writer_guid();
        // Samples written by our own participant were already delivered
        // intra-process by Publisher::publish(); never deliver twice.
        if (core_->intra_process && writer.guidPrefix == core_->own_prefix) continue;
        msgs[n] = data[i];
        fill_info(mis[n++], info, writer);
      }
      for (int i = 0; i < n; ++i) receive(msgs[i], mis[i]);
    }
  }

  void fill_info(MessageInfo& mi, const dds::SampleInfo& info, const rtps::GUID_t& writer) const {
    mi.source_timestamp_ns = info.source_timestamp.to_ns();
    mi.reception_timestamp_ns = info.reception_timestamp.to_ns();
    mi.intra_process = false;
    mi.publisher_id = guid_hash(writer);
    mi.publisher_gid = gid_of(writer);
    mi.end_of_run = is_end_of_run_marker(info);
    mi.sender_token = sender_token_of(info);
  }

  // Malformed samples (on_data_available): counted; the first one is said on stderr.
  void note_malformed(dds::DataReader* reader, uint64_t n) {
    if (malformed_->fetch_add(n, std::memory_order_relaxed) == 0)
      std::fprintf(stderr,
                   "omni::core: %s: dropped a malformed sample (it does not decode as %s, or decodes outside the "
                   "type's documented bounds); further ones are counted as malformed\n",
                   topic_.c_str(), reader->get_topicdescription()->get_type_name().c_str());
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
  uint64_t malformed() const { return malformed_->load(std::memory_order_relaxed); }
  std::shared_ptr<const std::atomic<uint64_t>> malformed_counter() const { return malformed_; }
  Gid gid() const { return gid_; }
  const std::string& topic() const { return topic_; }

 private:
  struct Pending {
    T msg;
    MessageInfo info;
  };
  static constexpr int kBatch = 8;  // samples per read in deliver_batches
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
  dds::LoanableSequence<T> batch_{kBatch};  // deliver_batches: Fast DDS decodes into these
  dds::SampleInfoSeq batch_infos_{kBatch};
  Ring<Pending> pending_{static_cast<size_t>(std::min(qos_.depth, 16))};  // guarded by core_->queue_mutex
  std::atomic<int> remote_writers_{0};
  std::atomic<uint64_t> received_{0};
  std::atomic<uint64_t> dropped_{0};
  // Shared, so a counter outlives the subscription (runtime::InputGuard reads it).
  const std::shared_ptr<std::atomic<uint64_t>> malformed_ = std::make_shared<std::atomic<uint64_t>>(0);
};

}  // namespace omni::core::detail
