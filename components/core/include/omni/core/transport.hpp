// omni::core transport: the one small layer over Fast DDS (DESIGN.md, layer 2).
//
// Everything above this layer talks to DDS through these types only; no Fast
// DDS header is reachable from here (the implementation lives behind pimpl in
// components/core/src/). Message types are the fastddsgen-generated structs
// listed in messages.hpp.
//
// Model (ROS 2-like, simplified):
//   * one Context per process = one DomainParticipant + one executor;
//   * every subscription callback and every posted task runs on the thread
//     that calls spin()/spin_once(), one at a time, in arrival order (one
//     FIFO queue per Context), so components need no locks and lockstep
//     simulation runs are deterministic;
//   * intra-process: a publish() on a topic with subscriptions in the same
//     Context hands the message to them without CDR serialisation, and writes
//     to DDS only when a reader in another participant is matched;
//   * zero copy between processes: every wire type is plain (its memory layout
//     is its CDR encoding, checked at run time), so a DDS write borrows a
//     sample from the writer's pool (DataWriter::loan_sample), copies the
//     message into it and writes the loan; with Fast DDS data sharing on
//     (config/fastdds_datasharing.xml) that pool is shared memory the reader
//     in the other process reads directly.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "omni/core/messages.hpp"

namespace omni::core {

// ---------------------------------------------------------------------------
// QoS

struct QosProfile {
  enum class Reliability { Reliable, BestEffort };
  enum class Durability { Volatile, TransientLocal };
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  int depth = 1000;  // KEEP_LAST depth (DDS history and the executor queue per subscription)

  // DDS DEADLINE: a writer offers to write, a reader requests to receive, at least one
  // sample every `deadline` (0: infinite, the DDS default). Requested-vs-offered is
  // checked at matching (a reader requesting a shorter deadline than the writer offers
  // does not match), so both ends of a topic set it. A reader that misses it gets
  // SubscriptionEvents::deadline_missed. Wall clock: only for realtime graphs.
  std::chrono::nanoseconds deadline{0};

  // DDS LIVELINESS: how a writer shows it is alive, and how long a reader waits
  // (`liveliness_lease`, 0: infinite) before declaring it not alive
  // (SubscriptionEvents::liveliness_changed). Automatic: the participant asserts it
  // for the writer (every lease / 4, on Fast DDS's liveliness thread), so it is lost when
  // the process dies or hangs; ManualByTopic: only writing a sample asserts it, so it
  // is lost when the writer stops publishing. A reader with a finite lease matches only
  // writers with a lease no longer than its own.
  enum class Liveliness { Automatic, ManualByTopic };
  Liveliness liveliness = Liveliness::Automatic;
  std::chrono::nanoseconds liveliness_lease{0};

  // DDS payload memory. false: the profile's history memory policy, which (Fast DDS's
  // default and config/fastdds_realtime.xml alike) reserves payloads of the type's maximum
  // serialized size up front, `depth` of them. true: each payload is sized to the sample
  // written and reused (DYNAMIC_REUSABLE): for unbounded types off the control path, whose
  // maximum (fastddsgen's default bounds) is megabytes per sample, e.g. /diagnostics.
  bool payloads_on_demand = false;
};

// Events of a subscription besides its data, dispatched like data: on the executor
// thread, one at a time, in arrival order with the samples. Fields are those of the
// DDS statuses (RequestedDeadlineMissedStatus, LivelinessChangedStatus).
struct DeadlineMissedStatus {
  uint64_t total_count = 0;  // deadline misses of this subscription so far
  // steady_clock time (ns since its epoch) of the last sample received, on either
  // path (0: none yet).
  int64_t last_sample_steady_ns = 0;
};
struct LivelinessChangedStatus {
  int alive_count = 0;        // matched writers currently alive
  int not_alive_count = 0;    // matched writers that lost liveliness (still matched)
  int alive_count_change = 0;
  int not_alive_count_change = 0;
};
struct SubscriptionEvents {
  // QosProfile::deadline passed without a sample. Intra-process samples count too (a
  // miss is reported only if none arrived on either path within the deadline).
  std::function<void(const DeadlineMissedStatus&)> deadline_missed;
  // A matched writer became alive or not alive, or was matched/unmatched while alive.
  std::function<void(const LivelinessChangedStatus&)> liveliness_changed;
};

// Control-path topics: RELIABLE, VOLATILE, KEEP_LAST 1000.
// RELIABLE because the controller and the lockstep simulator must see every
// sample (a missing wheel command stalls lockstep). The deep history is
// cheap for these small, bounded messages and means a monitor (or an
// executor) that falls behind for a burst of a few seconds at 400 Hz loses
// nothing, instead of the writer overwriting unacknowledged samples. A
// RELIABLE writer still matches rclpy's defaults (RELIABLE, depth 10) and
// `ros2 topic echo` (BEST_EFFORT).
QosProfile control_path_qos();

// Sensor-style streams where only the newest samples matter: BEST_EFFORT,
// VOLATILE, KEEP_LAST 10 (like rclcpp::SensorDataQoS).
QosProfile sensor_qos();

// Control-path QoS for a realtime graph: control_path_qos() with a DEADLINE of
// `deadline` (both ends of a topic must use the same value) and, for the writers the
// plant side must watch (wheel_command), AUTOMATIC liveliness with a lease of
// `liveliness_lease` (0: infinite).
QosProfile realtime_qos(std::chrono::nanoseconds deadline, std::chrono::nanoseconds liveliness_lease = {});

// Default liveliness lease of the wheel_command writer: 0.1 s (a dead controller is
// noticed by the plant side within 0.1 s plus Fast DDS's check).
inline constexpr std::chrono::milliseconds kCommandLivelinessLease{100};

// ---------------------------------------------------------------------------
// Names

// ROS name -> DDS topic name, as rmw_fastrtps does it:
//   ("/omni", "reference") -> "rt/omni/reference"
//   ("/omni", "/clock")    -> "rt/clock"      (absolute topic ignores ns)
//   ("", "x")              -> "rt/x"
// Throws std::invalid_argument if the namespace or topic is not a valid ROS
// name (empty topic, relative namespace, empty or digit-leading tokens,
// characters outside [A-Za-z0-9_], trailing '/', '//', '~' or '{}'
// substitutions, or longer than 247 characters).
std::string dds_topic_name(const std::string& ns, const std::string& topic);

// ---------------------------------------------------------------------------
// Endpoints

struct MessageInfo {
  int64_t source_timestamp_ns = 0;     // writer's clock (system_clock, ns since epoch) at publish
  int64_t reception_timestamp_ns = 0;  // this process's clock when the sample arrived
  bool intra_process = false;          // handed over inside this Context, never serialised
  uint64_t publisher_id = 0;           // stable hash of the writer's DDS GUID (same value on both paths;
                                       // with writers on demand, from the writer's creation on)
  // The writer's DDS GUID (16 bytes; on both paths; a writer on demand not created yet has a
  // placeholder of its participant's prefix and entity id 0xff......).
  std::array<uint8_t, 16> publisher_gid{};
  // The sample carries the time owner's explicit end-of-run marker
  // (Publisher::publish_end_of_run): on DDS as the sample's related sample identity
  // (PID_RELATED_SAMPLE_IDENTITY inline QoS, writer = the writer itself, sequence number
  // kEndOfRunMarkerHigh:steps), intra-process as this flag. Readers of other vendors see an
  // ordinary sample.
  bool end_of_run = false;
  // The sender's token (Publisher::set_sender_token), all zero if it carries none: on DDS as
  // the related sample identity (writer = the token, sequence number kSenderTokenHigh:0).
  std::array<uint8_t, 16> sender_token{};
};

// The high word of the related sample identity's sequence number that marks a sample as the
// end of the run ("EOR!").
inline constexpr int32_t kEndOfRunMarkerHigh = 0x454f5221;
// ... and a sender token ("TOK!").
inline constexpr int32_t kSenderTokenHigh = 0x544f4b21;

// DDS GUID of an endpoint or participant (16 bytes: prefix + entity id), as
// ROS 2 lists it in ros_discovery_info.
using Gid = std::array<uint8_t, 16>;

struct ContextOptions {
  int domain_id = -1;                    // -1: ROS_DOMAIN_ID from the environment, else 0
  std::string participant_name = "omni";
  std::string profile_file;              // Fast DDS XML profiles; "" -> env OMNI_FASTDDS_PROFILE, else Fast DDS defaults
  std::string profile_name;              // participant profile in that file; "" -> its default profile
  bool intra_process = true;             // co-located publishers hand messages to local subscriptions without serialisation
  std::string user_data = "enclave=/;";  // participant USER_DATA; ROS 2 (rmw_fastrtps) announces its enclave this way
  // Executor: before blocking for work, poll the queue for up to this many microseconds
  // (yielding the CPU meanwhile), so that a sample from another process reaches its
  // callback without a second thread wake-up. -1: env OMNI_EXECUTOR_SPIN_US, else
  // kDefaultExecutorSpinUs; 0: always block.
  int executor_spin_us = -1;
  // Where a sample from another process meets its callback.
  // true ("receive", the default): while spin() runs and no callback runs or waits in the
  //   executor's queue, Fast DDS's receive thread runs the callback itself, then the work it
  //   queued (intra-process deliveries), holding the executor's callback lock. Callbacks
  //   still run one at a time and in the order their samples arrived, across topics too.
  // false ("executor"): every sample is queued and the thread in spin() runs its callback.
  // Either way, tasks posted with post_blocking() (waits on DDS, lifecycle transitions) run
  // on the thread in spin(), and exceptions are rethrown from spin(). A container whose
  // executor thread alone runs under SCHED_FIFO (launch `scheduling: {threads: executor}`)
  // uses "executor", so that its callbacks run at that priority.
  // -1: env OMNI_DISPATCH ("receive" or "executor"), else true.
  int dispatch_on_receive = -1;
  // When a publisher's DDS writer is created.
  // false ("eager"): with the publisher.
  // true ("on_demand"): once a reader of its topic in another participant has been
  //   discovered; until then (for ever, if none appears) the publisher serves its local
  //   subscriptions intra-process and has no DDS writer. Saves Fast DDS 2.9's pairing of
  //   every new endpoint with every endpoint of the participant (N^2 for N co-located
  //   robots). Readers stay eager. Applies to VOLATILE topics with intra_process on and no
  //   DDS Security; other writers are eager. A created writer stays until its Publisher is
  //   destroyed. For a node's publisher (add_ros_node_publisher) the new writer is listed in
  //   that node's ros_discovery_info entry, published at once (docs/ros2.md).
  // -1: env OMNI_DDS_WRITERS ("eager" or "on_demand"), else false.
  int writers_on_demand = -1;
  // ROS 2 graph presence (ros_discovery_info, see Context::add_ros_node): which
  // distribution's rmw_dds_common layout to publish. "humble" (24-byte Gid;
  // also foxy, galactic), "jazzy" (16-byte Gid; also iron, kilted, rolling), "off".
  // "" -> env OMNI_ROS_DISTRO, else env ROS_DISTRO if it is one of those, else "humble".
  std::string ros_distro;
  // DDS Security (omni/core/security.hpp), as ROS 2 does it: a keystore (SROS2 layout)
  // and the enclave whose identity and permissions this participant uses.
  // security_keystore "" -> env ROS_SECURITY_KEYSTORE when ROS_SECURITY_ENABLE=true,
  // else unsecured; security_enclave "" -> "/" (env ROS_SECURITY_ENCLAVE_OVERRIDE wins,
  // as in rcl). Secured, the default user_data announces "enclave=<enclave>;". Under
  // security, data sharing is off for every endpoint (it would bypass encryption) and
  // the constructor throws security::SecurityError naming a missing, expired or badly
  // signed file before any participant exists.
  std::string security_keystore;
  std::string security_enclave;
  // Keep the participant's discovery listener on and record every endpoint of other
  // participants (Context::discovered_endpoints()): for tools that list the domain's topics
  // with their types and QoS (omni-topic, omni-echo), as ROS 2's graph cache does.
  bool observe_graph = false;
};

// An endpoint of another participant, as DDS discovery announced it.
struct DiscoveredEndpoint {
  std::string dds_topic;  // "rt/omni/reference"
  std::string dds_type;   // "omni_msgs::msg::dds_::Reference_"
  bool is_writer = false;
  Gid gid{};              // the endpoint's GUID
  Gid participant{};      // its participant's GUID
  // Reliability, durability, deadline and liveliness as announced; depth is not announced
  // by DDS discovery (0 here, "UNKNOWN" in ros2 topic info).
  QosProfile qos;
};

// ROS 2 services (omni/core/service.hpp).
template <class S> class Service;
template <class S> class Client;
struct RequestId;

namespace detail {
class ContextCore;
template <class T> class PublisherImpl;
template <class T> class SubscriptionImpl;
}  // namespace detail

template <class T>
class Publisher {
  static_assert(is_message_type_v<T>, "T is not in OMNI_CORE_MESSAGE_TYPES (omni/core/messages.hpp)");

 public:
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;
  ~Publisher();

  // Thread-safe. Delivers to local subscriptions (intra-process) and to
  // remote DDS readers. After the Context is destroyed this is a no-op.
  void publish(const T& msg);
  // The same, marked as the end of the run (MessageInfo::end_of_run): the time owner's last
  // step, and each component's forward of it.
  void publish_end_of_run(const T& msg);
  // Every sample published from now on carries `token` (MessageInfo::sender_token): an
  // identity the launcher hands out (OMNI_COMMAND_TOKEN), which a reader can check. In
  // plain text on an unsecured domain: it detects a stranger, only DDS Security keeps one out.
  void set_sender_token(const std::array<uint8_t, 16>& token);

  // Remote DDS readers + local intra-process subscriptions.
  size_t matched_subscriptions() const;
  bool wait_for_subscriptions(size_t n, std::chrono::milliseconds timeout) const;

  // RELIABLE writers: block until every matched remote reader acknowledged
  // everything published so far (use before a process exits).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) const;

  uint64_t published() const;
  // DDS writes that went through the writer's loan path (loan_sample + write
  // of the loan: no CDR serialisation). See also debug::topic_write_counters().
  uint64_t loaned() const;
  // True if this publisher's DDS writes use loaned samples (the type is plain).
  bool loans_samples() const;
  const std::string& topic() const;
  // The DataWriter's GUID; all zero while a writer on demand does not exist yet.
  Gid gid() const;

 private:
  friend class Context;
  explicit Publisher(std::shared_ptr<detail::PublisherImpl<T>> impl);
  std::shared_ptr<detail::PublisherImpl<T>> impl_;
};

template <class T>
class Subscription {
  static_assert(is_message_type_v<T>, "T is not in OMNI_CORE_MESSAGE_TYPES (omni/core/messages.hpp)");

 public:
  using Callback = std::function<void(const T&, const MessageInfo&)>;

  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  // Stops delivery: messages still queued for this subscription are dropped.
  ~Subscription();

  // Remote DDS writers + local intra-process publishers.
  size_t matched_publishers() const;
  bool wait_for_publishers(size_t n, std::chrono::milliseconds timeout) const;

  uint64_t received() const;  // messages handed to the callback
  uint64_t dropped() const;   // messages discarded because `depth` were already waiting for the executor
  // Samples from other participants that did not decode as T (a wrong encapsulation, too
  // few or too many bytes, a byte fastcdr refuses) or decoded outside T's documented bounds
  // (a stamp's nanosec >= 1e9, a mode or fault code the IDL does not list): dropped, never
  // handed to the callback. The counter is shared: it stays readable after the subscription.
  uint64_t malformed() const;
  std::shared_ptr<const std::atomic<uint64_t>> malformed_counter() const;
  uint64_t deadline_misses() const;  // SubscriptionEvents::deadline_missed reported so far
  const std::string& topic() const;
  Gid gid() const;  // the DataReader's GUID

 private:
  friend class Context;
  explicit Subscription(std::shared_ptr<detail::SubscriptionImpl<T>> impl);
  std::shared_ptr<detail::SubscriptionImpl<T>> impl_;
};

// ---------------------------------------------------------------------------
// Raw (type-erased) endpoints, for tools: recorders and replayers.
//
// A raw endpoint carries the serialized sample exactly as it is on the wire: XCDR1
// (plain CDR) with its 4-byte encapsulation header first, which is also what rosbag2
// stores in a bag. The type is named by its ROS name ("omni_msgs/msg/Reference") and
// must be one of OMNI_CORE_MESSAGE_TYPES (wire_types()); the DDS type name and the
// maximum sample size come from the generated type, so raw endpoints match typed
// ones in other participants.
//
// Differences from Publisher<T>/Subscription<T>, on purpose:
//   * DDS only, no intra-process path: use a Context of its own (a recorder
//     process), since typed publishers of the same Context do not write to DDS for
//     readers of their own participant;
//   * a raw subscription's callback runs on a Fast DDS listener thread (one call at
//     a time per subscription), not on the executor, so a recorder needs no spin
//     thread and a slow executor never backs up the DDS history;
//   * one Context cannot use a type both raw and typed (std::invalid_argument): the
//     participant registers one TopicDataType per type name.
//
// Recording from the first message: a Context whose environment has
// OMNI_WAIT_FOR_READERS=NAME:N waits in its constructor (at most 10 s) until it has
// discovered the participant NAME with at least N readers, so that the writers it creates
// afterwards are matched with them at creation. `omni launch --record` sets it to the
// recorder ("omni_record:<readers>") in every process of the graph.
//
// Starting together: a Context whose environment has OMNI_LAUNCH_BARRIER (set by `omni
// launch` in processes that share a namespace) waits in its constructor, before any
// endpoint exists, until its launch peers know its participant and it knows theirs
// (components/core/src/launch_barrier.cpp).

struct WireType {
  std::string ros_name;   // "omni_msgs/msg/Reference"
  std::string dds_name;   // "omni_msgs::msg::dds_::Reference_"
  size_t max_cdr_size;    // bound of the serialized sample incl. the encapsulation header
};
const std::vector<WireType>& wire_types();
const WireType* find_wire_type(const std::string& ros_name);  // nullptr if unknown

// Serialized sample <-> message struct (same bytes as on the wire).
template <class T>
std::vector<uint8_t> to_cdr(const T& msg);
// Throws std::runtime_error if `cdr` is not a valid sample of T.
template <class T>
T from_cdr(const uint8_t* cdr, size_t size);

namespace detail {
class RawPublisherImpl;
class RawSubscriptionImpl;
}  // namespace detail

class RawPublisher {
 public:
  RawPublisher(const RawPublisher&) = delete;
  RawPublisher& operator=(const RawPublisher&) = delete;
  ~RawPublisher();
  // Thread-safe. `cdr` is one serialized sample (with encapsulation header); throws
  // std::invalid_argument if it is larger than the type's bound or shorter than 4 bytes.
  void publish(const uint8_t* cdr, size_t size);
  size_t matched_subscriptions() const;
  bool wait_for_subscriptions(size_t n, std::chrono::milliseconds timeout) const;
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) const;
  uint64_t published() const;
  const std::string& topic() const;

 private:
  friend class Context;
  explicit RawPublisher(std::shared_ptr<detail::RawPublisherImpl> impl);
  std::shared_ptr<detail::RawPublisherImpl> impl_;
};

class RawSubscription {
 public:
  // `cdr` is valid for the duration of the call.
  using Callback = std::function<void(const std::vector<uint8_t>& cdr, const MessageInfo&)>;
  RawSubscription(const RawSubscription&) = delete;
  RawSubscription& operator=(const RawSubscription&) = delete;
  ~RawSubscription();  // no callback runs after it returns
  size_t matched_publishers() const;
  bool wait_for_publishers(size_t n, std::chrono::milliseconds timeout) const;
  uint64_t received() const;
  // Takes every sample the DDS reader still holds and runs the callback for each, on the
  // calling thread (a recorder calls it before closing its file).
  void drain();
  const std::string& topic() const;

 private:
  friend class Context;
  explicit RawSubscription(std::shared_ptr<detail::RawSubscriptionImpl> impl);
  std::shared_ptr<detail::RawSubscriptionImpl> impl_;
};

// ---------------------------------------------------------------------------
// Context

class Context {
 public:
  // Throws std::runtime_error if the profile file cannot be loaded or the
  // participant cannot be created.
  explicit Context(const ContextOptions& options = {});
  // Shuts the executor down and deletes every DDS entity; publishers and
  // subscriptions that outlive the Context become inert.
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // `dds_topic` is the DDS name (see dds_topic_name()). All endpoints of one
  // topic in a Context must use the same T (std::invalid_argument otherwise).
  template <class T>
  std::shared_ptr<Publisher<T>> create_publisher(const std::string& dds_topic,
                                                 const QosProfile& qos = control_path_qos());

  template <class T>
  std::shared_ptr<Subscription<T>> create_subscription(
      const std::string& dds_topic, std::function<void(const T&, const MessageInfo&)> callback,
      const QosProfile& qos = control_path_qos(), const SubscriptionEvents& events = {});

  // Raw endpoints (see RawPublisher/RawSubscription). `ros_type` is a WireType::ros_name;
  // std::invalid_argument if it is unknown.
  std::shared_ptr<RawPublisher> create_raw_publisher(const std::string& dds_topic, const std::string& ros_type,
                                                     const QosProfile& qos = control_path_qos());
  std::shared_ptr<RawSubscription> create_raw_subscription(const std::string& dds_topic, const std::string& ros_type,
                                                           RawSubscription::Callback callback,
                                                           const QosProfile& qos = control_path_qos());

  // ROS 2 services and clients (omni/core/service.hpp; include it to use these): S is a tag of
  // omni::core::srv (srv::GetParameters), `service_name` the absolute ROS name
  // ("/omni/controller/get_parameters"). The handler runs on the executor. The caller lists the
  // endpoints in its node's ros_discovery_info entry (Node does).
  template <class S>
  std::shared_ptr<Service<S>> create_service(
      const std::string& service_name,
      std::function<void(const typename S::Request&, typename S::Response&, const RequestId&)> handler,
      const QosProfile& qos);
  template <class S>
  std::shared_ptr<Client<S>> create_client(const std::string& service_name, const QosProfile& qos);

  // Executor. Only one thread may spin at a time (std::logic_error otherwise);
  // exceptions thrown by callbacks propagate out of spin()/spin_once().
  void spin();                                       // until shutdown()
  bool spin_once(std::chrono::nanoseconds timeout);  // run at most one queued item; false on timeout or shutdown
  void post(std::function<void()> task);             // thread-safe; dropped after shutdown()
  // The same for a task that may block on DDS (e.g. wait_for_acknowledgments): it runs on
  // the thread in spin(), never inline on a Fast DDS receive thread under dispatch on
  // receive, which would then wait for the very messages it has to take in.
  void post_blocking(std::function<void()> task);
  void shutdown();                                   // thread-safe; spin() returns; final
  bool ok() const;
  bool dispatch_on_receive() const;  // as resolved from ContextOptions::dispatch_on_receive
  // Under DDS Security: the remote participants the handshake refused (identity or
  // permissions), whose samples and service requests never reach this Context.
  uint64_t refused_participants() const;
  // Matching, by event instead of polling: graph_generation() counts the changes of this
  // Context's matched endpoints (a remote reader or writer matched or gone, an endpoint
  // created or deleted). post_on_graph_change(seen, task) posts `task` to the executor at
  // the next change after generation `seen`, at once if there was one already. Read the
  // generation before testing the graph: no change in between can be missed.
  uint64_t graph_generation() const;
  void post_on_graph_change(uint64_t seen, std::function<void()> task);

  // ROS 2 graph presence: like rmw_fastrtps/rmw_cyclonedds, the Context
  // publishes rmw_dds_common/msg/ParticipantEntitiesInfo on the DDS topic
  // "ros_discovery_info" (RELIABLE, TRANSIENT_LOCAL, depth 1) listing its
  // nodes and their readers'/writers' GIDs, so `ros2 node list` / `ros2 node
  // info` show them. The writer is created by the first add_ros_node() (a
  // Context without nodes announces nothing). Thread-safe; re-announces on
  // every change. No-op when ros_distro is "off".
  void add_ros_node(const std::string& ns, const std::string& name);
  // An endpoint of node (ns, name) by its GUID, listed for the life of the Context (an
  // all-zero gid is ignored). For a Publisher use add_ros_node_publisher.
  void add_ros_node_endpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_writer);
  // The DDS writer of `publisher` as a writer of node (ns, name), listed for as long as the
  // writer exists: at once if it exists, else when it is created (writers on demand: once a
  // reader of its topic in another participant is discovered, on the Context's demand
  // thread); removed when it is deleted (the Publisher destroyed while the Context lives).
  // Every change publishes a new sample (collected while held, see below).
  template <class T>
  void add_ros_node_publisher(const std::string& ns, const std::string& name, const Publisher<T>& publisher);
  // While held, changes of nodes and endpoints are collected and announced once when the
  // hold is released (a container of many robots adds thousands of endpoints; announcing
  // the growing list after each one would cost O(endpoints^2)).
  void hold_ros_graph_announcements(bool hold);
  std::string ros_distro() const;  // "humble", "jazzy" or "off" (resolved)
  // The endpoints of other participants discovered so far and not gone, sorted by topic;
  // empty unless ContextOptions::observe_graph. Thread-safe.
  std::vector<DiscoveredEndpoint> discovered_endpoints() const;
  Gid gid() const;                 // the participant's GUID

  int domain_id() const;
  bool intra_process() const;
  size_t queued() const;  // items waiting for the executor (diagnostics)

 private:
  std::shared_ptr<detail::ContextCore> core_;
};

// ---------------------------------------------------------------------------
// Test hooks

namespace debug {
// Process-wide count of CDR serialize()/deserialize() calls made by Fast DDS
// through the middleware's TopicDataTypes (all message types). Tests use it
// to prove that intra-process delivery does not serialise.
uint64_t serialize_calls();
uint64_t deserialize_calls();
// Process-wide count of DDS writes made from a loaned sample (zero copy path).
uint64_t loaned_writes();

// Per DDS topic, accumulated over every typed Publisher of this process (also
// ones already destroyed): what publish() did with the samples.
struct TopicWriteCounters {
  std::string topic;
  uint64_t published = 0;      // publish() calls
  uint64_t dds_loaned = 0;     // written to DDS from a loaned sample (no serialisation)
  uint64_t dds_serialized = 0; // written to DDS through TopicDataType::serialize
  uint64_t intra_only = 0;     // not written to DDS: no reader outside this participant (local ones got it intra-process)
};
std::vector<TopicWriteCounters> topic_write_counters();
// steady_clock (ns since its epoch) of this process's first and latest
// Publisher::publish() call; 0 before the first one. For start-up/run/teardown
// breakdowns (OMNI_DEBUG_COUNTERS=1 in omni container).
int64_t first_publish_steady_ns();
int64_t last_publish_steady_ns();
// One line per topic plus the process totals, for OMNI_DEBUG_COUNTERS=1 prints:
//   "omni-counters topic=rt/omni/reference published=24001 loaned=24001 serialized=0 intra_only=0"
//   "omni-counters total serialize=0 deserialize=48002 loaned=24001"
std::string format_counters();
}  // namespace debug

}  // namespace omni::core
