// The Context's core: the participant and its entities, the executor, writers on demand,
// ROS 2 graph presence, the observed graph, the QoS conversions.
#pragma once

#include "endpoint.hpp"

namespace omni::core::detail {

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
  // need a second wake-up from the unlock.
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

}  // namespace omni::core::detail
