// Raw (type-erased) endpoints of omni/core/transport.hpp: samples as serialized CDR
// bytes, for recorders and replayers. The TopicDataType below copies bytes instead of
// (de)serialising a struct; it carries the generated type's DDS name and size bound, so
// its endpoints match the typed endpoints of other participants.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "transport_impl.hpp"

namespace omni::core {
namespace detail {

struct RawSample {
  std::vector<uint8_t> bytes;
};

class RawPubSubType : public dds::TopicDataType {
 public:
  explicit RawPubSubType(const WireType& w) {
    setName(w.dds_name.c_str());
    m_typeSize = static_cast<uint32_t>(w.max_cdr_size);
    m_isGetKeyDefined = false;  // no @key in the wire contract
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& b = static_cast<RawSample*>(data)->bytes;
    if (b.size() < 4 || b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<uint32_t>(b.size());
    // Byte 1 of the encapsulation header: 0x00 big endian, 0x01 little endian.
    payload->encapsulation = (b[1] & 1) ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto& b = static_cast<RawSample*>(data)->bytes;
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<uint32_t>(static_cast<RawSample*>(data)->bytes.size());
    return [n] { return n; };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};


// --- OMNI_WAIT_FOR_READERS: a Context that starts only once a recorder is known ---------
//
// `omni launch --record` sets OMNI_WAIT_FOR_READERS=omni_record:N in the graph's processes.
// Their Context constructor then waits (at most 10 s) until the participant named
// omni_record with at least N readers has been discovered, before any writer exists. A
// writer created after that is matched with the recorder's readers inside
// create_datawriter(), so not even a component's first sample can miss the recording
// (after the graph has started, a writer in another process may match a new reader only
// many steps later).
class ReaderGate : public dds::DomainParticipantListener {
 public:
  ReaderGate(std::string name, size_t readers) : name_(std::move(name)), readers_(readers) {}
  void on_participant_discovery(dds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    if (std::string(info.info.m_participantName.c_str()) != name_) return;
    std::lock_guard<std::mutex> lk(mutex_);
    named_.insert(info.info.m_guid.guidPrefix);
    cv_.notify_all();
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lk(mutex_);
    ++readers_of_[info.info.guid().guidPrefix];
    cv_.notify_all();
  }
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lk(mutex_);
    return cv_.wait_for(lk, timeout, [&] {
      for (const auto& p : named_) {
        auto it = readers_of_.find(p);
        if (it != readers_of_.end() && it->second >= readers_) return true;
      }
      return false;
    });
  }
  const std::string& name() const { return name_; }
  size_t readers() const { return readers_; }

 private:
  const std::string name_;
  const size_t readers_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::set<rtps::GuidPrefix_t> named_;
  std::map<rtps::GuidPrefix_t, size_t> readers_of_;
};

dds::DomainParticipantListener* reader_gate_from_env() {
  const char* env = std::getenv("OMNI_WAIT_FOR_READERS");
  if (env == nullptr || *env == '\0') return nullptr;
  const std::string v = env;
  const auto colon = v.rfind(':');
  char* end = nullptr;
  const long n = colon == std::string::npos ? -1 : std::strtol(v.c_str() + colon + 1, &end, 10);
  if (colon == 0 || n < 1 || end == nullptr || *end != '\0')
    throw std::invalid_argument("OMNI_WAIT_FOR_READERS='" + v + "' is not PARTICIPANT_NAME:READER_COUNT");
  // Kept for the life of the process: the participant may call it from a Fast DDS
  // thread until it is deleted, and set_listener(nullptr) does not wait for that.
  static std::mutex m;
  static std::vector<std::unique_ptr<ReaderGate>> gates;
  std::lock_guard<std::mutex> lk(m);
  gates.push_back(std::make_unique<ReaderGate>(v.substr(0, colon), static_cast<size_t>(n)));
  return gates.back().get();
}

void await_reader_gate(dds::DomainParticipantListener* listener) {
  auto* gate = static_cast<ReaderGate*>(listener);
  if (!gate->wait(std::chrono::seconds(10)))
    std::fprintf(stderr, "omni: %s with %zu readers not discovered within 10 s (OMNI_WAIT_FOR_READERS); starting anyway\n",
                 gate->name().c_str(), gate->readers());
}

namespace {
const WireType& require_type(const std::string& ros_type) {
  const WireType* w = find_wire_type(ros_type);
  if (w == nullptr) throw std::invalid_argument("omni::core: unknown wire type '" + ros_type + "'");
  return *w;
}
}  // namespace

class RawPublisherImpl : public EndpointBase, public dds::DataWriterListener {
 public:
  RawPublisherImpl(std::shared_ptr<ContextCore> core, std::string topic, const WireType& type, const QosProfile& qos)
      : core_(std::move(core)), topic_(std::move(topic)), max_size_(type.max_cdr_size) {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry = core_->acquire_topic_locked(topic_, dds::TypeSupport(new RawPubSubType(type)));
    writer_ = core_->publisher->create_datawriter(entry.topic, make_writer_qos(core_->publisher, qos), this,
                                                 dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      core_->release_topic_locked(topic_);
      throw std::runtime_error("omni::core: cannot create DataWriter on " + topic_ + core_->security_note);
    }
    core_->endpoints.insert(this);
    core_->notify_graph_change();
  }
  ~RawPublisherImpl() override {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (writer_ != nullptr) detach_locked();
    core_->endpoints.erase(this);
  }
  void detach_locked() override {
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return;
    writer_->set_listener(nullptr);
    core_->publisher->delete_datawriter(writer_);
    writer_ = nullptr;
    core_->release_topic_locked(topic_);
    core_->notify_graph_change();
  }
  void publish(const uint8_t* cdr, size_t size) {
    if (size < 4 || size > max_size_) {
      throw std::invalid_argument("omni::core: raw sample of " + std::to_string(size) + " bytes on " + topic_ +
                                  " (valid: 4.." + std::to_string(max_size_) + ")");
    }
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return;
    sample_.bytes.assign(cdr, cdr + size);
    if (writer_->write(&sample_)) published_.fetch_add(1, std::memory_order_relaxed);
  }
  size_t matched() const { return static_cast<size_t>(readers_.load()); }
  bool wait_for(size_t n, std::chrono::milliseconds timeout) const {
    return core_->wait_graph(timeout, [&] { return matched() >= n; });
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) const {
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return false;
    const auto ns = timeout.count() * 1000000LL;
    Duration_t d(static_cast<int32_t>(ns / 1000000000LL), static_cast<uint32_t>(ns % 1000000000LL));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    readers_.fetch_add(status.current_count_change);
    core_->notify_graph_change();
  }
  uint64_t published() const { return published_.load(); }
  const std::string& topic() const { return topic_; }

 private:
  std::shared_ptr<ContextCore> core_;
  const std::string topic_;
  const size_t max_size_;
  mutable std::mutex write_mutex_;
  dds::DataWriter* writer_ = nullptr;
  RawSample sample_;  // reused buffer, guarded by write_mutex_
  std::atomic<int> readers_{0};
  std::atomic<uint64_t> published_{0};
};

class RawSubscriptionImpl : public EndpointBase, public dds::DataReaderListener {
 public:
  RawSubscriptionImpl(std::shared_ptr<ContextCore> core, std::string topic, const WireType& type,
                      RawSubscription::Callback cb, const QosProfile& qos)
      : core_(std::move(core)), topic_(std::move(topic)), callback_(std::move(cb)) {
    if (!callback_) throw std::invalid_argument("omni::core: empty raw subscription callback for " + topic_);
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry = core_->acquire_topic_locked(topic_, dds::TypeSupport(new RawPubSubType(type)));
    reader_ = core_->subscriber->create_datareader(
        entry.topic, make_reader_qos(core_->subscriber, qos), this,
        dds::StatusMask::data_available() << dds::StatusMask::subscription_matched());
    if (reader_ == nullptr) {
      core_->release_topic_locked(topic_);
      throw std::runtime_error("omni::core: cannot create DataReader on " + topic_ + core_->security_note);
    }
    core_->endpoints.insert(this);
    core_->notify_graph_change();
  }
  ~RawSubscriptionImpl() override {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (reader_ != nullptr) detach_locked();
    core_->endpoints.erase(this);
  }
  void detach_locked() override {
    dds::DataReader* reader = nullptr;
    {
      std::lock_guard<std::mutex> tl(take_mutex_);  // waits for a callback in progress
      if (reader_ == nullptr) return;
      reader = reader_;
      reader_ = nullptr;  // drain() returns at once from now on
    }
    // Not under take_mutex_: Fast DDS calls on_data_available with the reader's mutex held
    // (and drain() then takes take_mutex_), and deleting the reader takes that mutex. With
    // take_mutex_ held here, a sample arriving during the close deadlocked both threads
    // (`omni record` hung on SIGTERM in CI once).
    reader->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader);
    core_->release_topic_locked(topic_);
    core_->notify_graph_change();
  }
  // Fast DDS's thread, with the reader's mutex held: take and call back under take_mutex_.
  void on_data_available(dds::DataReader*) override {
    std::lock_guard<std::mutex> tl(take_mutex_);
    if (reader_ == nullptr) return;
    dds::SampleInfo info;
    while (reader_->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) deliver(sample_, info);
    }
  }
  // Any other thread (RawSubscription::drain). Never calls into the reader with take_mutex_
  // held: the listener thread holds the reader's mutex and then wants take_mutex_, so that
  // order here deadlocked both (a sample arriving while `omni record` drained at SIGTERM).
  // entity_mutex (held by every detach) keeps the reader alive during each take; the
  // callback runs under take_mutex_, one at a time with the listener's.
  void drain() {
    RawSample sample;
    dds::SampleInfo info;
    for (;;) {
      {
        std::lock_guard<std::mutex> lk(core_->entity_mutex);
        if (reader_ == nullptr || reader_->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) return;
      }
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> tl(take_mutex_);
      if (reader_ == nullptr) return;
      deliver(sample, info);
    }
  }
  void deliver(const RawSample& sample, const dds::SampleInfo& info) {
    MessageInfo mi;
    mi.source_timestamp_ns = info.source_timestamp.to_ns();
    mi.reception_timestamp_ns = info.reception_timestamp.to_ns();
    mi.intra_process = false;
    mi.publisher_id = guid_hash(info.sample_identity.writer_guid());
    mi.publisher_gid = gid_of(info.sample_identity.writer_guid());
    mi.end_of_run = is_end_of_run_marker(info);
          mi.sender_token = sender_token_of(info);
    received_.fetch_add(1, std::memory_order_relaxed);
    callback_(sample.bytes, mi);
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    writers_.fetch_add(status.current_count_change);
    core_->notify_graph_change();
  }
  size_t matched() const { return static_cast<size_t>(writers_.load()); }
  bool wait_for(size_t n, std::chrono::milliseconds timeout) const {
    return core_->wait_graph(timeout, [&] { return matched() >= n; });
  }
  uint64_t received() const { return received_.load(); }
  const std::string& topic() const { return topic_; }

 private:
  std::shared_ptr<ContextCore> core_;
  const std::string topic_;
  const RawSubscription::Callback callback_;
  std::mutex take_mutex_;  // one take/callback at a time (listener thread vs drain())
  dds::DataReader* reader_ = nullptr;
  RawSample sample_;  // guarded by take_mutex_
  std::atomic<int> writers_{0};
  std::atomic<uint64_t> received_{0};
};

}  // namespace detail

RawPublisher::RawPublisher(std::shared_ptr<detail::RawPublisherImpl> impl) : impl_(std::move(impl)) {}
RawPublisher::~RawPublisher() = default;
void RawPublisher::publish(const uint8_t* cdr, size_t size) { impl_->publish(cdr, size); }
size_t RawPublisher::matched_subscriptions() const { return impl_->matched(); }
bool RawPublisher::wait_for_subscriptions(size_t n, std::chrono::milliseconds timeout) const {
  return impl_->wait_for(n, timeout);
}
bool RawPublisher::wait_for_acknowledgments(std::chrono::milliseconds timeout) const {
  return impl_->wait_for_acknowledgments(timeout);
}
uint64_t RawPublisher::published() const { return impl_->published(); }
const std::string& RawPublisher::topic() const { return impl_->topic(); }

RawSubscription::RawSubscription(std::shared_ptr<detail::RawSubscriptionImpl> impl) : impl_(std::move(impl)) {}
RawSubscription::~RawSubscription() = default;
size_t RawSubscription::matched_publishers() const { return impl_->matched(); }
bool RawSubscription::wait_for_publishers(size_t n, std::chrono::milliseconds timeout) const {
  return impl_->wait_for(n, timeout);
}
uint64_t RawSubscription::received() const { return impl_->received(); }
void RawSubscription::drain() { impl_->drain(); }
const std::string& RawSubscription::topic() const { return impl_->topic(); }

std::shared_ptr<RawPublisher> Context::create_raw_publisher(const std::string& dds_topic, const std::string& ros_type,
                                                            const QosProfile& qos) {
  auto impl = std::make_shared<detail::RawPublisherImpl>(core_, dds_topic, detail::require_type(ros_type), qos);
  return std::shared_ptr<RawPublisher>(new RawPublisher(std::move(impl)));
}

std::shared_ptr<RawSubscription> Context::create_raw_subscription(const std::string& dds_topic,
                                                                  const std::string& ros_type,
                                                                  RawSubscription::Callback callback,
                                                                  const QosProfile& qos) {
  auto impl = std::make_shared<detail::RawSubscriptionImpl>(core_, dds_topic, detail::require_type(ros_type),
                                                            std::move(callback), qos);
  return std::shared_ptr<RawSubscription>(new RawSubscription(std::move(impl)));
}

}  // namespace omni::core
