// ROS 2 services on DDS (omni/core/service.hpp), as rmw_fastrtps_shared_cpp does them: one
// DataReader and one DataWriter per service and per client, correlated through the sample
// identity that Fast DDS carries as inline QoS (PID_RELATED_SAMPLE_IDENTITY).
#include "omni/core/service.hpp"

#include "lifecycle_msgs/srv/ChangeStatePubSubTypes.h"
#include "lifecycle_msgs/srv/GetAvailableStatesPubSubTypes.h"
#include "lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h"
#include "lifecycle_msgs/srv/GetStatePubSubTypes.h"
#include "rcl_interfaces/srv/DescribeParametersPubSubTypes.h"
#include "rcl_interfaces/srv/GetParameterTypesPubSubTypes.h"
#include "rcl_interfaces/srv/GetParametersPubSubTypes.h"
#include "rcl_interfaces/srv/ListParametersPubSubTypes.h"
#include "rcl_interfaces/srv/SetParametersAtomicallyPubSubTypes.h"
#include "rcl_interfaces/srv/SetParametersPubSubTypes.h"
#include "transport_impl.hpp"

#include <fastdds/rtps/common/WriteParams.h>

namespace omni::core {

QosProfile services_qos() {
  QosProfile q;
  q.reliability = QosProfile::Reliability::Reliable;
  q.durability = QosProfile::Durability::Volatile;
  q.depth = 10;
  q.payloads_on_demand = true;
  return q;
}

ServiceTopics dds_service_topics(const std::string& service_name) {
  if (service_name.empty() || service_name.front() != '/')
    throw std::invalid_argument("omni::core: service name '" + service_name + "' is not absolute (/ns/node/name)");
  // dds_topic_name validates the ROS name; "rt/omni/x" -> "/omni/x".
  const std::string path = dds_topic_name("/", service_name).substr(2);
  return {"rq" + path + "Request", "rr" + path + "Reply"};
}

namespace detail {
namespace {

template <class S>
struct SrvTypes;
#define OMNI_CORE_SRV_TYPES(pkg, Srv)                                \
  template <>                                                        \
  struct SrvTypes<srv::Srv> {                                        \
    using RequestType = pkg::srv::Srv##_RequestPubSubType;           \
    using ResponseType = pkg::srv::Srv##_ResponsePubSubType;         \
  };
OMNI_CORE_SERVICE_TYPES(OMNI_CORE_SRV_TYPES)
#undef OMNI_CORE_SRV_TYPES

rtps::GUID_t guid_of(const Gid& g) {
  rtps::GUID_t guid;
  for (size_t i = 0; i < 12; ++i) guid.guidPrefix.value[i] = g[i];
  for (size_t i = 0; i < 4; ++i) guid.entityId.value[i] = g[12 + i];
  return guid;
}

int64_t sequence_of(const rtps::SequenceNumber_t& sn) {
  return (static_cast<int64_t>(sn.high) << 32) | static_cast<int64_t>(sn.low);
}

// RTPS 9.3.1.2: the entity kind of a reader has bit 0x04 set, a writer's does not; rmw
// tells the client's reply reader from its request writer so.
bool is_reader(const rtps::GUID_t& guid) { return (guid.entityId.value[3] & 0x04) != 0; }

rtps::GUID_t guid_from_handle(const rtps::InstanceHandle_t& handle) {
  rtps::GUID_t guid;
  rtps::iHandle2GUID(guid, handle);
  return guid;
}

}  // namespace

// A DataWriter and a DataReader on two topics, created and deleted together: what a service
// and a client each own.
class EndpointPair : public EndpointBase, public dds::DataWriterListener, public dds::DataReaderListener {
 public:
  EndpointPair(std::shared_ptr<ContextCore> core, std::string name, const std::string& write_topic,
               dds::TypeSupport write_type, const std::string& read_topic, dds::TypeSupport read_type,
               const QosProfile& qos)
      : core_(std::move(core)), name_(std::move(name)), write_topic_(write_topic), read_topic_(read_topic) {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    if (core_->participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& wt = core_->acquire_topic_locked(write_topic_, write_type);
    TopicEntry* rt = nullptr;
    try {
      rt = &core_->acquire_topic_locked(read_topic_, read_type);
    } catch (...) {
      core_->release_topic_locked(write_topic_);
      throw;
    }
    writer_ = core_->publisher->create_datawriter(wt.topic, make_writer_qos(core_->publisher, qos), this,
                                                 dds::StatusMask::publication_matched());
    if (writer_ != nullptr)
      reader_ = core_->subscriber->create_datareader(rt->topic, make_reader_qos(core_->subscriber, qos), this,
                                                     dds::StatusMask::data_available() << dds::StatusMask::subscription_matched());
    if (writer_ == nullptr || reader_ == nullptr) {
      if (writer_ != nullptr) core_->publisher->delete_datawriter(writer_);
      writer_ = nullptr;
      core_->release_topic_locked(write_topic_);
      core_->release_topic_locked(read_topic_);
      throw std::runtime_error("omni::core: cannot create the endpoints of " + name_ + " (" + write_topic_ + ", " +
                               read_topic_ + ")" + core_->security_note);
    }
    writer_guid_ = writer_->guid();
    reader_guid_ = reader_->guid();
    core_->endpoints.insert(this);
    core_->notify_graph_change();
  }
  ~EndpointPair() override {
    std::lock_guard<std::mutex> lk(core_->entity_mutex);
    detach_locked();
    core_->endpoints.erase(this);
  }
  void detach_locked() override {
    dds::DataReader* reader = nullptr;
    dds::DataWriter* writer = nullptr;
    {
      std::lock_guard<std::mutex> tl(io_mutex_);
      reader = reader_;
      writer = writer_;
      reader_ = nullptr;
      writer_ = nullptr;
    }
    if (reader == nullptr && writer == nullptr) return;
    // Not under io_mutex_: Fast DDS calls the listeners with its own locks held, and deleting
    // an entity takes them (see RawSubscriptionImpl::detach_locked).
    if (reader != nullptr) {
      reader->set_listener(nullptr);
      core_->subscriber->delete_datareader(reader);
    }
    if (writer != nullptr) {
      writer->set_listener(nullptr);
      core_->publisher->delete_datawriter(writer);
    }
    core_->release_topic_locked(write_topic_);
    core_->release_topic_locked(read_topic_);
    core_->notify_graph_change();
  }

  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    {
      std::lock_guard<std::mutex> lk(match_mutex_);
      const rtps::GUID_t reader = guid_from_handle(status.last_subscription_handle);
      if (status.current_count_change > 0) matched_readers_.insert(reader);
      if (status.current_count_change < 0) matched_readers_.erase(reader);
      writer_matches_ = status.current_count;
    }
    core_->notify_graph_change();
    on_reader_matched();
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    {
      std::lock_guard<std::mutex> lk(match_mutex_);
      reader_matches_ = status.current_count;
    }
    core_->notify_graph_change();
  }
  bool reader_matched(const rtps::GUID_t& reader) const {
    std::lock_guard<std::mutex> lk(match_mutex_);
    return matched_readers_.count(reader) != 0;
  }
  bool both_matched() const {
    std::lock_guard<std::mutex> lk(match_mutex_);
    return writer_matches_ > 0 && reader_matches_ > 0;
  }

  const std::string& name() const { return name_; }
  Gid writer_gid() const { return gid_of(writer_guid_); }
  Gid reader_gid() const { return gid_of(reader_guid_); }
  const std::shared_ptr<ContextCore>& core() const { return core_; }

 protected:
  virtual void on_reader_matched() {}

  std::shared_ptr<ContextCore> core_;
  const std::string name_, write_topic_, read_topic_;
  std::mutex io_mutex_;  // writes and takes vs detach
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  rtps::GUID_t writer_guid_, reader_guid_;
  mutable std::mutex match_mutex_;  // leaf lock
  std::set<rtps::GUID_t> matched_readers_;
  int writer_matches_ = 0, reader_matches_ = 0;
};

template <class S>
class ServiceImpl : public EndpointPair, public std::enable_shared_from_this<ServiceImpl<S>> {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  ServiceImpl(std::shared_ptr<ContextCore> core, const std::string& name, typename Service<S>::Handler handler,
              const QosProfile& qos)
      : EndpointPair(std::move(core), name, dds_service_topics(name).reply,
                     dds::TypeSupport(new typename SrvTypes<S>::ResponseType()), dds_service_topics(name).request,
                     dds::TypeSupport(new typename SrvTypes<S>::RequestType()), qos),
        handler_(std::move(handler)) {
    if (!handler_) throw std::invalid_argument("omni::core: empty handler for service " + name);
  }

  // Once owned by its shared_ptr: requests that came meanwhile are taken now.
  void start() {
    started_.store(true);
    on_data_available(nullptr);
  }

  // Fast DDS's thread: take the requests, answer each on the executor.
  void on_data_available(dds::DataReader*) override {
    if (!started_.load()) return;
    for (;;) {
      auto request = std::make_shared<Request>();
      dds::SampleInfo info;
      {
        std::lock_guard<std::mutex> tl(io_mutex_);
        if (reader_ == nullptr || reader_->take_next_sample(request.get(), &info) != ReturnCode_t::RETCODE_OK) return;
      }
      if (!info.valid_data) continue;
      requests_.fetch_add(1, std::memory_order_relaxed);
      // Answer to the client's reply reader when the request names it, else to its writer.
      RequestId id;
      rtps::GUID_t target = info.related_sample_identity.writer_guid();
      if (target == rtps::GUID_t::unknown()) target = info.sample_identity.writer_guid();
      id.writer_guid = gid_of(target);
      id.sequence_number = sequence_of(info.sample_identity.sequence_number());
      id.request_writer = gid_of(info.sample_identity.writer_guid());
      std::weak_ptr<ServiceImpl> self = this->shared_from_this();
      core_->post([self, request, id] {
        if (auto s = self.lock()) s->answer(*request, id);
      }, /*executor_thread=*/true);  // a handler may create DDS entities (lifecycle transitions)
    }
  }

  void answer(const Request& request, const RequestId& id) {
    auto response = std::make_shared<Response>();
    handler_(request, *response, id);
    const rtps::GUID_t target = guid_of(id.writer_guid);
    if (is_reader(target) && !reader_matched(target)) {
      std::lock_guard<std::mutex> lk(pending_mutex_);
      pending_.push_back(Pending{id, response, std::chrono::steady_clock::now() + kReplyMatchWait});
    } else {
      write(*response, id);
    }
    flush_pending();
  }

  // Writes the held replies whose reader has matched since; drops those past their wait.
  void flush_pending() {
    std::vector<Pending> ready;
    {
      std::lock_guard<std::mutex> lk(pending_mutex_);
      const auto now = std::chrono::steady_clock::now();
      for (auto it = pending_.begin(); it != pending_.end();) {
        if (reader_matched(guid_of(it->id.writer_guid))) {
          ready.push_back(std::move(*it));
          it = pending_.erase(it);
        } else if (now >= it->deadline) {
          unmatched_.fetch_add(1, std::memory_order_relaxed);
          it = pending_.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (const auto& p : ready) write(*p.response, p.id);
  }

  void write(const Response& response, const RequestId& id) {
    rtps::WriteParams wparams;
    wparams.related_sample_identity().writer_guid() = guid_of(id.writer_guid);
    wparams.related_sample_identity().sequence_number().high = static_cast<int32_t>(id.sequence_number >> 32);
    wparams.related_sample_identity().sequence_number().low = static_cast<uint32_t>(id.sequence_number & 0xFFFFFFFF);
    std::lock_guard<std::mutex> tl(io_mutex_);
    if (writer_ == nullptr) return;
    if (writer_->write(const_cast<Response*>(&response), wparams)) replies_.fetch_add(1, std::memory_order_relaxed);
  }

  uint64_t requests() const { return requests_.load(); }
  uint64_t replies() const { return replies_.load(); }
  uint64_t unmatched() const { return unmatched_.load(); }

 protected:
  void on_reader_matched() override {
    bool any = false;
    {
      std::lock_guard<std::mutex> lk(pending_mutex_);
      any = !pending_.empty();
    }
    if (!any) return;
    // Written from the executor: never from inside Fast DDS's matching callback.
    std::weak_ptr<ServiceImpl> self = this->weak_from_this();
    core_->post([self] {
      if (auto s = self.lock()) s->flush_pending();
    });
  }

 private:
  struct Pending {
    RequestId id;
    std::shared_ptr<Response> response;
    std::chrono::steady_clock::time_point deadline;
  };
  const typename Service<S>::Handler handler_;
  std::atomic<bool> started_{false};
  std::mutex pending_mutex_;
  std::vector<Pending> pending_;
  std::atomic<uint64_t> requests_{0}, replies_{0}, unmatched_{0};
};

template <class S>
class ClientImpl : public EndpointPair {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  ClientImpl(std::shared_ptr<ContextCore> core, const std::string& name, const QosProfile& qos)
      : EndpointPair(std::move(core), name, dds_service_topics(name).request,
                     dds::TypeSupport(new typename SrvTypes<S>::RequestType()), dds_service_topics(name).reply,
                     dds::TypeSupport(new typename SrvTypes<S>::ResponseType()), qos) {}

  int64_t send(const Request& request, typename Client<S>::Callback callback) {
    rtps::WriteParams wparams;
    wparams.related_sample_identity().writer_guid() = reader_guid_;
    std::lock_guard<std::mutex> tl(io_mutex_);
    if (writer_ == nullptr) throw std::logic_error("omni::core: client " + name_ + " outlived its Context");
    // The callback is registered before the write, under io_mutex_ (which the reply's take
    // also holds): a reply cannot be taken before its request is known.
    std::lock_guard<std::mutex> pl(pending_mutex_);
    if (!writer_->write(const_cast<Request*>(&request), wparams))
      throw std::runtime_error("omni::core: cannot write a request on " + write_topic_);
    const int64_t seq = sequence_of(wparams.sample_identity().sequence_number());
    pending_[seq] = std::move(callback);
    return seq;
  }

  void on_data_available(dds::DataReader*) override {
    std::lock_guard<std::mutex> tl(io_mutex_);
    if (reader_ == nullptr) return;
    Response response;
    dds::SampleInfo info;
    while (reader_->take_next_sample(&response, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const rtps::GUID_t& to = info.related_sample_identity.writer_guid();
      typename Client<S>::Callback callback;
      if (to == reader_guid_ || to == writer_guid_) {
        std::lock_guard<std::mutex> pl(pending_mutex_);
        auto it = pending_.find(sequence_of(info.related_sample_identity.sequence_number()));
        if (it != pending_.end()) {
          callback = std::move(it->second);
          pending_.erase(it);
        }
      }
      if (!callback) {
        ignored_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      callback(response);
    }
  }
  uint64_t ignored() const { return ignored_.load(); }

 private:
  std::mutex pending_mutex_;
  std::map<int64_t, typename Client<S>::Callback> pending_;
  std::atomic<uint64_t> ignored_{0};
};

}  // namespace detail

// --- public wrappers -----------------------------------------------------------

template <class S>
Service<S>::Service(std::shared_ptr<detail::ServiceImpl<S>> impl) : impl_(std::move(impl)) {}
template <class S>
Service<S>::~Service() = default;
template <class S>
const std::string& Service<S>::name() const { return impl_->name(); }
template <class S>
uint64_t Service<S>::requests() const { return impl_->requests(); }
template <class S>
uint64_t Service<S>::replies() const { return impl_->replies(); }
template <class S>
uint64_t Service<S>::replies_unmatched() const { return impl_->unmatched(); }
template <class S>
Gid Service<S>::request_reader_gid() const { return impl_->reader_gid(); }
template <class S>
Gid Service<S>::reply_writer_gid() const { return impl_->writer_gid(); }

template <class S>
Client<S>::Client(std::shared_ptr<detail::ClientImpl<S>> impl) : impl_(std::move(impl)) {}
template <class S>
Client<S>::~Client() = default;
template <class S>
bool Client<S>::service_is_ready() const { return impl_->both_matched(); }
template <class S>
bool Client<S>::wait_for_service(std::chrono::milliseconds timeout) const {
  return impl_->core()->wait_graph(timeout, [&] { return impl_->both_matched(); });
}
template <class S>
int64_t Client<S>::async_send_request(const Request& request, Callback callback) {
  return impl_->send(request, std::move(callback));
}
template <class S>
bool Client<S>::call(const Request& request, Response& response, std::chrono::milliseconds timeout) {
  struct Wait {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    Response r;
  };
  auto w = std::make_shared<Wait>();
  impl_->send(request, [w](const Response& r) {
    std::lock_guard<std::mutex> lk(w->m);
    w->r = r;
    w->done = true;
    w->cv.notify_all();
  });
  std::unique_lock<std::mutex> lk(w->m);
  if (!w->cv.wait_for(lk, timeout, [&] { return w->done; })) return false;
  response = std::move(w->r);
  return true;
}
template <class S>
const std::string& Client<S>::name() const { return impl_->name(); }
template <class S>
uint64_t Client<S>::replies_ignored() const { return impl_->ignored(); }
template <class S>
Gid Client<S>::request_writer_gid() const { return impl_->writer_gid(); }
template <class S>
Gid Client<S>::reply_reader_gid() const { return impl_->reader_gid(); }

template <class S>
std::shared_ptr<Service<S>> Context::create_service(
    const std::string& service_name,
    std::function<void(const typename S::Request&, typename S::Response&, const RequestId&)> handler,
    const QosProfile& qos) {
  auto impl = std::make_shared<detail::ServiceImpl<S>>(core_, service_name, std::move(handler), qos);
  impl->start();
  return std::shared_ptr<Service<S>>(new Service<S>(std::move(impl)));
}
template <class S>
std::shared_ptr<Client<S>> Context::create_client(const std::string& service_name, const QosProfile& qos) {
  auto impl = std::make_shared<detail::ClientImpl<S>>(core_, service_name, qos);
  return std::shared_ptr<Client<S>>(new Client<S>(std::move(impl)));
}

#define OMNI_CORE_INSTANTIATE_SERVICE(pkg, Srv)                                                              \
  template class Service<srv::Srv>;                                                                          \
  template class Client<srv::Srv>;                                                                           \
  template std::shared_ptr<Service<srv::Srv>> Context::create_service<srv::Srv>(                             \
      const std::string&,                                                                                    \
      std::function<void(const srv::Srv::Request&, srv::Srv::Response&, const RequestId&)>, const QosProfile&);                            \
  template std::shared_ptr<Client<srv::Srv>> Context::create_client<srv::Srv>(const std::string&, const QosProfile&);
OMNI_CORE_SERVICE_TYPES(OMNI_CORE_INSTANTIATE_SERVICE)
#undef OMNI_CORE_INSTANTIATE_SERVICE

}  // namespace omni::core
