// Explicit instantiation of the endpoint templates for every wire type.
// The list lives in omni/core/messages.hpp (OMNI_CORE_MESSAGE_TYPES); adding
// a type there is all it takes.
#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "omni_msgs/msg/ControllerStatusPubSubTypes.h"
#include "omni_msgs/msg/GroundTruthPubSubTypes.h"
#include "omni_msgs/msg/HardwareStatusPubSubTypes.h"
#include "omni_msgs/msg/MeasuredPosePubSubTypes.h"
#include "omni_msgs/msg/ReferencePubSubTypes.h"
#include "omni_msgs/msg/StateEstimatePubSubTypes.h"
#include "omni_msgs/msg/TriggerPubSubTypes.h"
#include "omni_msgs/msg/WheelCommandPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "lifecycle_msgs/msg/TransitionPubSubTypes.h"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "lifecycle_msgs/msg/TransitionEventPubSubTypes.h"
#include "rcl_interfaces/msg/ParameterEventPubSubTypes.h"
#include "transport_impl.hpp"

#include <cstring>

namespace omni::core {

// --- public wrappers: forward to the pimpl -----------------------------------

template <class T>
Publisher<T>::Publisher(std::shared_ptr<detail::PublisherImpl<T>> impl) : impl_(std::move(impl)) {}
template <class T>
Publisher<T>::~Publisher() = default;
template <class T>
void Publisher<T>::publish(const T& msg) { impl_->publish(msg); }
template <class T>
void Publisher<T>::publish_end_of_run(const T& msg) { impl_->publish(msg, /*end_of_run=*/true); }
template <class T>
void Publisher<T>::set_sender_token(const std::array<uint8_t, 16>& token) { impl_->set_sender_token(token); }
template <class T>
size_t Publisher<T>::matched_subscriptions() const { return impl_->matched_subscriptions(); }
template <class T>
bool Publisher<T>::wait_for_subscriptions(size_t n, std::chrono::milliseconds timeout) const {
  return impl_->wait_for_subscriptions(n, timeout);
}
template <class T>
bool Publisher<T>::wait_for_acknowledgments(std::chrono::milliseconds timeout) const {
  return impl_->wait_for_acknowledgments(timeout);
}
template <class T>
uint64_t Publisher<T>::published() const { return impl_->published(); }
template <class T>
uint64_t Publisher<T>::loaned() const { return impl_->loaned(); }
template <class T>
bool Publisher<T>::loans_samples() const { return impl_->loans_samples(); }
template <class T>
const std::string& Publisher<T>::topic() const { return impl_->topic(); }

template <class T>
Subscription<T>::Subscription(std::shared_ptr<detail::SubscriptionImpl<T>> impl) : impl_(std::move(impl)) {}
template <class T>
Subscription<T>::~Subscription() = default;
template <class T>
size_t Subscription<T>::matched_publishers() const { return impl_->matched_publishers(); }
template <class T>
bool Subscription<T>::wait_for_publishers(size_t n, std::chrono::milliseconds timeout) const {
  return impl_->wait_for_publishers(n, timeout);
}
template <class T>
uint64_t Subscription<T>::received() const { return impl_->received(); }
template <class T>
uint64_t Subscription<T>::dropped() const { return impl_->dropped(); }
template <class T>
uint64_t Subscription<T>::malformed() const { return impl_->malformed(); }
template <class T>
std::shared_ptr<const std::atomic<uint64_t>> Subscription<T>::malformed_counter() const {
  return impl_->malformed_counter();
}
template <class T>
uint64_t Subscription<T>::deadline_misses() const { return impl_->deadline_misses(); }
template <class T>
const std::string& Subscription<T>::topic() const { return impl_->topic(); }

template <class T>
std::shared_ptr<Publisher<T>> Context::create_publisher(const std::string& dds_topic, const QosProfile& qos) {
  auto impl = std::make_shared<detail::PublisherImpl<T>>(core_, dds_topic, qos);
  return std::shared_ptr<Publisher<T>>(new Publisher<T>(std::move(impl)));
}

template <class T>
std::shared_ptr<Subscription<T>> Context::create_subscription(const std::string& dds_topic,
                                                              std::function<void(const T&, const MessageInfo&)> cb,
                                                              const QosProfile& qos, const SubscriptionEvents& events) {
  auto impl = std::make_shared<detail::SubscriptionImpl<T>>(core_, dds_topic, std::move(cb), qos, events);
  impl->start();
  return std::shared_ptr<Subscription<T>>(new Subscription<T>(std::move(impl)));
}

template <class T>
void Context::add_ros_node_publisher(const std::string& ns, const std::string& name, const Publisher<T>& publisher) {
  // ros_graph_mutex is also what the demand thread holds while it creates writers: the
  // writer is listed here if it exists now, else by the demand thread when it is created.
  std::lock_guard<std::mutex> lk(core_->ros_graph_mutex);
  if (!core_->ros_graph_ensure_locked()) return;  // ros_distro "off"
  const bool new_node = core_->ros_graph_node_locked(ns, name);
  if (publisher.impl_->set_ros_node_locked(ns, name) || new_node) core_->ros_graph_announce_locked();
}

// --- one block per type ---------------------------------------------------------

#define OMNI_CORE_INSTANTIATE(pkg, Type)                                                          \
  namespace detail {                                                                               \
  template <>                                                                                      \
  struct PubSubTypeOf<pkg::msg::Type> {                                                            \
    using type = pkg::msg::Type##PubSubType;                                                       \
  };                                                                                               \
  template class PublisherImpl<pkg::msg::Type>;                                                    \
  template class SubscriptionImpl<pkg::msg::Type>;                                                 \
  }                                                                                                \
  template class Publisher<pkg::msg::Type>;                                                        \
  template class Subscription<pkg::msg::Type>;                                                     \
  template std::shared_ptr<Publisher<pkg::msg::Type>> Context::create_publisher<pkg::msg::Type>(  \
      const std::string&, const QosProfile&);                                                      \
  template std::shared_ptr<Subscription<pkg::msg::Type>> Context::create_subscription<pkg::msg::Type>( \
      const std::string&, std::function<void(const pkg::msg::Type&, const MessageInfo&)>, const QosProfile&, \
      const SubscriptionEvents&);                                                                  \
  template void Context::add_ros_node_publisher<pkg::msg::Type>(const std::string&, const std::string&, \
                                                                const Publisher<pkg::msg::Type>&);

OMNI_CORE_MESSAGE_TYPES(OMNI_CORE_INSTANTIATE)
#undef OMNI_CORE_INSTANTIATE

// --- serialized samples and the wire-type table (raw endpoints, recordings) -----

template <class T>
std::vector<uint8_t> to_cdr(const T& msg) {
  typename detail::PubSubTypeOf<T>::type type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  if (!type.serialize(const_cast<T*>(&msg), &payload)) throw std::runtime_error("omni::core: cannot serialise a sample");
  return std::vector<uint8_t>(payload.data, payload.data + payload.length);
}

template <class T>
T from_cdr(const uint8_t* cdr, size_t size) {
  typename detail::PubSubTypeOf<T>::type type;
  if (size < 4 || size > type.m_typeSize) {
    throw std::runtime_error("omni::core: " + std::string(type.getName()) + " sample of " + std::to_string(size) +
                             " bytes (valid: 4.." + std::to_string(type.m_typeSize) + ")");
  }
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  std::memcpy(payload.data, cdr, size);
  payload.length = static_cast<uint32_t>(size);
  T msg;
  // fastcdr throws NotEnoughMemoryException on a truncated sample; the generated
  // deserialize() turns it into false.
  bool ok = false;
  try {
    ok = type.deserialize(&payload, &msg);
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) throw std::runtime_error("omni::core: malformed " + std::string(type.getName()) + " sample");
  return msg;
}

#define OMNI_CORE_INSTANTIATE_CDR(pkg, Type)                                   \
  template std::vector<uint8_t> to_cdr<pkg::msg::Type>(const pkg::msg::Type&); \
  template pkg::msg::Type from_cdr<pkg::msg::Type>(const uint8_t*, size_t);
OMNI_CORE_MESSAGE_TYPES(OMNI_CORE_INSTANTIATE_CDR)
#undef OMNI_CORE_INSTANTIATE_CDR

const std::vector<WireType>& wire_types() {
  static const std::vector<WireType> table = [] {
    std::vector<WireType> t;
#define OMNI_CORE_WIRE_TYPE(pkg, Type)                                            \
  {                                                                               \
    pkg::msg::Type##PubSubType g;                                                 \
    t.push_back(WireType{#pkg "/msg/" #Type, g.getName(), g.m_typeSize});         \
  }
    OMNI_CORE_MESSAGE_TYPES(OMNI_CORE_WIRE_TYPE)
#undef OMNI_CORE_WIRE_TYPE
    return t;
  }();
  return table;
}

const WireType* find_wire_type(const std::string& ros_name) {
  for (const auto& w : wire_types())
    if (w.ros_name == ros_name) return &w;
  return nullptr;
}

}  // namespace omni::core
