// ROS 2 services on the wire, laid out as rmw_fastrtps_cpp lays them out (Humble, Jazzy):
//
//   service /<ns>/<node>/<name>   request topic  rq/<ns>/<node>/<name>Request
//                                 reply topic    rr/<ns>/<node>/<name>Reply
//   types                         <pkg>::srv::dds_::<Srv>_Request_ / <Srv>_Response_
//   QoS                           services_qos(): RELIABLE, VOLATILE, KEEP_LAST 10
//
// Correlation goes through the DDS sample identity:
//   * a client writes every request with its related sample identity's writer GUID set to
//     the GUID of its reply reader;
//   * the service answers to that GUID when it is set, else to the request writer's GUID;
//     the reply's related sample identity is {that GUID, the request's sequence number};
//   * when that GUID is a reader's, the reply waits (bounded: kReplyMatchWait) until the
//     service's reply writer is matched with that reader, then goes out; a reply whose reader
//     does not match in time is dropped and counted (Service::replies_unmatched). The wait
//     never blocks the executor: the reply is held and written when the match is reported.
//   * a client takes a reply whose related identity names its reply reader or its request
//     writer, and the sequence number of a request it sent.
//
// A service's request reader and reply writer, a client's request writer and reply reader,
// are listed as its node's endpoints in ros_discovery_info (Context::add_ros_node_endpoint),
// as rmw lists them, so `ros2 service list` and `ros2 node info` show the service.
//
// No Fast DDS header is reachable from here; the types are the fastddsgen-generated structs of
// idl/rcl_interfaces/srv and idl/lifecycle_msgs/srv.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "lifecycle_msgs/msg/TransitionEvent.h"
#include "lifecycle_msgs/srv/ChangeState.h"
#include "lifecycle_msgs/srv/GetAvailableStates.h"
#include "lifecycle_msgs/srv/GetAvailableTransitions.h"
#include "lifecycle_msgs/srv/GetState.h"
#include "omni/core/transport.hpp"
#include "rcl_interfaces/msg/ParameterEvent.h"
#include "rcl_interfaces/msg/ParameterType.h"
#include "rcl_interfaces/srv/DescribeParameters.h"
#include "rcl_interfaces/srv/GetParameterTypes.h"
#include "rcl_interfaces/srv/GetParameters.h"
#include "rcl_interfaces/srv/ListParameters.h"
#include "rcl_interfaces/srv/SetParameters.h"
#include "rcl_interfaces/srv/SetParametersAtomically.h"

// X(package, Srv): the request is package::srv::Srv_Request, the reply package::srv::Srv_Response.
#define OMNI_CORE_SERVICE_TYPES(X)              \
  X(rcl_interfaces, DescribeParameters)         \
  X(rcl_interfaces, GetParameters)              \
  X(rcl_interfaces, GetParameterTypes)          \
  X(rcl_interfaces, ListParameters)             \
  X(rcl_interfaces, SetParameters)              \
  X(rcl_interfaces, SetParametersAtomically)    \
  X(lifecycle_msgs, ChangeState)                \
  X(lifecycle_msgs, GetState)                   \
  X(lifecycle_msgs, GetAvailableStates)         \
  X(lifecycle_msgs, GetAvailableTransitions)

namespace omni::core {

// The service types, one tag each: omni::core::srv::GetParameters::Request is
// rcl_interfaces::srv::GetParameters_Request.
namespace srv {
#define OMNI_CORE_DECLARE_SERVICE_TAG(pkg, Srv)                         \
  struct Srv {                                                          \
    using Request = pkg::srv::Srv##_Request;                            \
    using Response = pkg::srv::Srv##_Response;                          \
    static constexpr const char* ros_type = #pkg "/srv/" #Srv;          \
  };
OMNI_CORE_SERVICE_TYPES(OMNI_CORE_DECLARE_SERVICE_TAG)
#undef OMNI_CORE_DECLARE_SERVICE_TAG
}  // namespace srv

// rmw_qos_profile_services_default: RELIABLE, VOLATILE, KEEP_LAST 10 (payloads sized to the
// sample: the types are unbounded).
QosProfile services_qos();

// How long a reply waits for the service's reply writer to match the client's reply reader.
inline constexpr std::chrono::milliseconds kReplyMatchWait{1000};

// "/omni/controller/get_parameters" -> {"rq/omni/controller/get_parametersRequest",
// "rr/omni/controller/get_parametersReply"}. Throws std::invalid_argument if the name is not
// an absolute, valid ROS name.
struct ServiceTopics {
  std::string request, reply;
};
ServiceTopics dds_service_topics(const std::string& service_name);

// Who sent a request, as rmw_request_id_t carries it: the GUID the reply is addressed to
// (the client's reply reader, or its request writer) and the request's sequence number.
struct RequestId {
  Gid writer_guid{};
  int64_t sequence_number = 0;
  Gid request_writer{};  // the request's own writer (its participant: the first 12 bytes)
};

namespace detail {
template <class S> class ServiceImpl;
template <class S> class ClientImpl;
}  // namespace detail

template <class S>
class Service {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  // Runs on the executor thread, one call at a time with every callback; fills `response`
  // (default constructed), which is then sent.
  using Handler = std::function<void(const Request&, Response&, const RequestId&)>;

  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;
  ~Service();

  const std::string& name() const;
  uint64_t requests() const;           // requests taken
  uint64_t replies() const;            // replies written
  uint64_t replies_unmatched() const;  // replies dropped: the client's reader did not match within kReplyMatchWait
  Gid request_reader_gid() const;
  Gid reply_writer_gid() const;

 private:
  friend class Context;
  explicit Service(std::shared_ptr<detail::ServiceImpl<S>> impl);
  std::shared_ptr<detail::ServiceImpl<S>> impl_;
};

template <class S>
class Client {
 public:
  using Request = typename S::Request;
  using Response = typename S::Response;
  // Runs on a Fast DDS listener thread (like a raw subscription's callback): a client
  // serves tools and tests, which need no executor.
  using Callback = std::function<void(const Response&)>;

  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client();  // no callback runs after it returns

  // True once the request writer and the reply reader are each matched with the service.
  bool service_is_ready() const;
  bool wait_for_service(std::chrono::milliseconds timeout) const;
  // Sends the request; `callback` gets its reply. Returns the request's sequence number.
  int64_t async_send_request(const Request& request, Callback callback);
  // Sends and waits at most `timeout` for the reply; false on timeout. Not on the executor
  // thread of this Context if the service lives in it (that thread answers).
  bool call(const Request& request, Response& response, std::chrono::milliseconds timeout);
  const std::string& name() const;
  uint64_t replies_ignored() const;  // replies not addressed to this client or to no pending request
  Gid request_writer_gid() const;
  Gid reply_reader_gid() const;

 private:
  friend class Context;
  explicit Client(std::shared_ptr<detail::ClientImpl<S>> impl);
  std::shared_ptr<detail::ClientImpl<S>> impl_;
};

}  // namespace omni::core
