// foxglove_bridge: the live graph in Foxglove, over Foxglove's WebSocket protocol
// (omni/foxglove/server.hpp); docs/foxglove.md is the user's page.
//
// Inputs: DDS discovery (every topic of the domain whose type is a wire type, from any writer
// or reader of it, and the wire contract's topics of every robot namespace it shows) and, for
// each channel some client subscribed to, the topic's samples as raw CDR; the clock topic
// (default /clock) always.
// The algorithm: topic -> channel (encoding cdr, schema name pkg/msg/Type, the ros2msg schema
// generated from idl/), advertised when the topic appears and unadvertised when its last
// endpoint goes; a DDS reader per subscribed channel, deleted when its last client leaves.
// Outputs: messageData frames carrying the CDR sample exactly as it came from DDS (with its
// encapsulation header), stamped with the sim time of its step (the stamp it carries when
// that is sim time, else the latest clock, else the reception time; before the first clock
// sample, a stamp years from the wall clock counts as sim time); time frames from the clock.
//
// Separate from the control path: the bridge has a DDS participant of its own
// (omni_foxglove_bridge), whose readers run on Fast DDS's listener threads and only append to
// the clients' bounded send queues, so a container's executor never runs bridge work and no
// reader ever waits for a client; a slow client loses its own oldest messages, counted. Every
// thread of the bridge runs at nice `nice` (default 10) or lower priority, so that on a busy
// machine the graph's threads get the CPU first.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <future>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "omni/core/component.hpp"
#include "omni/core/interfaces.hpp"
#include "omni/core/transport.hpp"
#include "omni/foxglove/server.hpp"

namespace omni::components {
namespace {

struct Config {
  std::string address;
  int port;
  int queue_messages;
  int queue_bytes;
  int max_client_message_bytes;
  std::string clock_topic;  // "" : no time capability
  double graph_period;      // seconds between looks at DDS discovery
  int nice;                 // of the bridge's threads (never raised above the container's)
  double batch_ms;          // frames wait this long to go out together
  bool best_effort;         // the bridge's readers: best effort instead of the writers' offer
};

Config load_config(const params::ParameterSet& p) {
  Config c;
  c.address = p.get_string("address", {}, "127.0.0.1");
  c.port = p.get_int("port", params::Range::closed(0, 65535), 8765);
  c.queue_messages = p.get_int("send_queue_messages", params::Range::closed(1, 10000000), 1000);
  c.queue_bytes = p.get_int("send_queue_bytes", params::Range::closed(1024, 1 << 30), 16 << 20);
  c.max_client_message_bytes = p.get_int("max_client_message_bytes", params::Range::closed(1024, 64 << 20), 64 << 10);
  c.clock_topic = p.get_string("clock_topic", {}, "/clock");
  c.graph_period = p.get_double("graph_period", params::Range::closed(0.01, 10.0), 0.25);
  c.nice = p.get_int("nice", params::Range::closed(0, 19), 10);
  c.batch_ms = p.get_double("send_batch_ms", params::Range::closed(0.0, 100.0), 5.0);
  c.best_effort = p.get_string("reliability", {"auto", "best_effort"}, "auto") == "best_effort";
  if (!foxglove::is_ip_address(c.address))
    throw params::ConfigError(p.origin("address"), "address",
                              "'" + c.address +
                                  "' is not a numeric IP address (127.0.0.1, the default: loopback only; 0.0.0.0: "
                                  "every interface)");
  if (!c.clock_topic.empty()) {
    try {
      core::dds_topic_name("", c.clock_topic);
    } catch (const std::invalid_argument& e) {
      throw params::ConfigError(p.origin("clock_topic"), "clock_topic", e.what());
    }
  }
  return c;
}

constexpr int64_t kYearNs = 365LL * 24 * 3600 * 1000000000LL;

int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class FoxgloveBridge : public core::Component {
 public:
  ~FoxgloveBridge() override { on_shutdown(); }

  void on_configure(core::Node& node) override {
    config_ = load_config(node.params());
    name_ = node.fully_qualified_name();
    clock_dds_ = config_.clock_topic.empty() ? "" : core::dds_topic_name("", config_.clock_topic);
    const int domain = node.context().domain_id();
    // Every thread of the bridge (its socket thread, its participant's Fast DDS threads, this
    // watcher) is created by this thread, below the graph's priority, and inherits its nice
    // value: on a busy machine the control path gets the CPU first.
    std::promise<void> ready;
    auto started = ready.get_future();
    running_ = true;
    graph_thread_ = std::thread([this, domain, &ready] {
      lower_this_thread(config_.nice);
      try {
        start_bridge(domain);
      } catch (...) {
        ready.set_exception(std::current_exception());
        return;
      }
      ready.set_value();
      watch_graph();
    });
    try {
      started.get();
    } catch (...) {
      graph_thread_.join();
      running_ = false;
      server_.reset();
      context_.reset();
      throw;
    }
  }

  void on_shutdown() override {
    if (!context_) return;
    {
      std::lock_guard<std::mutex> lk(wake_mutex_);
      running_ = false;
    }
    wake_.notify_all();
    if (graph_thread_.joinable()) graph_thread_.join();
    server_->stop();
    const auto st = server_->stats();
    {
      std::lock_guard<std::mutex> lk(mutex_);
      for (auto& [name, t] : topics_) t->sub.reset();  // no callback runs after this
    }
    std::string bad;
    for (const auto& [kind, n] : st.bad_input) bad += (bad.empty() ? "" : ", ") + kind + " " + std::to_string(n);
    std::fprintf(stderr,
                 "%s: %llu connections, %llu frames sent, %llu dropped (send queues full); latency DDS receive -> "
                 "WebSocket send p50 %.0f us, p99 %.0f us, max %.0f us over %llu messages; bad input: %s\n",
                 name_.c_str(), (unsigned long long)st.connections, (unsigned long long)st.sent,
                 (unsigned long long)st.dropped, st.latency_p50_us, st.latency_p99_us, st.latency_max_us,
                 (unsigned long long)st.latency_samples, bad.empty() ? "none" : bad.c_str());
    server_.reset();
    topics_.clear();
    context_.reset();
  }

 private:
  void start_bridge(int domain) {
    core::ContextOptions co;
    co.domain_id = domain;
    co.participant_name = "omni_foxglove_bridge";
    co.intra_process = false;  // raw endpoints only
    co.observe_graph = true;   // the topics to advertise
    context_ = std::make_unique<core::Context>(co);

    foxglove::ServerOptions so;
    so.address = config_.address;
    so.port = static_cast<uint16_t>(config_.port);
    so.queue_messages = static_cast<size_t>(config_.queue_messages);
    so.queue_bytes = static_cast<size_t>(config_.queue_bytes);
    so.max_client_message_bytes = static_cast<size_t>(config_.max_client_message_bytes);
    so.time_capability = !clock_dds_.empty();
    so.batch = std::chrono::microseconds(static_cast<int64_t>(config_.batch_ms * 1000.0));
    so.metadata = {{"node", name_}, {"clock_topic", config_.clock_topic}, {"domain_id", std::to_string(co.domain_id)}};
    foxglove::Server::Callbacks cb;
    cb.on_first_subscriber = [this](uint32_t ch) { subscribe_channel(ch); };
    cb.on_last_unsubscribed = [this](uint32_t ch) { unsubscribe_channel(ch); };
    cb.log = [this](const std::string& line) { std::fprintf(stderr, "%s: %s\n", name_.c_str(), line.c_str()); };
    server_ = std::make_unique<foxglove::Server>(so, cb);
    server_->start();
    std::fprintf(stderr, "%s: Foxglove WebSocket server on ws://%s:%u (%s; domain %d)%s\n", name_.c_str(),
                 config_.address.c_str(), static_cast<unsigned>(server_->port()), foxglove::kSubprotocol,
                 context_->domain_id(), config_.address == "127.0.0.1" || config_.address == "::1" ? "" :
                 " - NOT loopback only: anyone who reaches this address can read every topic");
    if (!clock_dds_.empty()) {
      // The time capability follows the clock whether or not a client subscribed to it.
      std::lock_guard<std::mutex> lk(mutex_);
      Topic& t = topic_for(clock_dds_, "rosgraph_msgs/msg/Clock");
      t.keep_subscribed = true;
      ensure_subscribed(t);
    }
  }

  static void lower_this_thread(int nice) {
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    errno = 0;
    const int now = ::getpriority(PRIO_PROCESS, tid);
    if (errno == 0 && now < nice) ::setpriority(PRIO_PROCESS, tid, nice);  // only ever lowers it
  }

  struct Topic {
    std::string dds_topic, ros_name, ros_type;
    uint32_t channel = 0;     // 0: not advertised
    bool keep_subscribed = false;
    bool is_clock = false;
    std::shared_ptr<core::RawSubscription> sub;
    std::atomic<uint32_t> live_channel{0};  // read by the DDS listener thread
    size_t matched_logged = 0;
  };

  // mutex_ held.
  Topic& topic_for(const std::string& dds_topic, const std::string& ros_type) {
    auto& t = topics_[dds_topic];
    if (!t) {
      t = std::make_unique<Topic>();
      t->dds_topic = dds_topic;
      t->ros_name = dds_topic.substr(2);
      t->ros_type = ros_type;
      t->is_clock = dds_topic == clock_dds_;
    }
    return *t;
  }

  // mutex_ held. The DDS reader of a topic, with the QoS its writers offer (as rosbag2 does):
  // best effort if one of them is, transient local if all are.
  void ensure_subscribed(Topic& t) {
    if (t.sub) return;
    core::QosProfile q = core::control_path_qos();
    std::vector<core::DiscoveredEndpoint> writers;
    for (const auto& e : context_->discovered_endpoints())
      if (e.is_writer && e.dds_topic == t.dds_topic) writers.push_back(e);
    if (!writers.empty()) {
      if (std::any_of(writers.begin(), writers.end(),
                      [](const auto& e) { return e.qos.reliability == core::QosProfile::Reliability::BestEffort; }))
        q.reliability = core::QosProfile::Reliability::BestEffort;
      if (std::all_of(writers.begin(), writers.end(), [](const auto& e) {
            return e.qos.durability == core::QosProfile::Durability::TransientLocal;
          }))
        q.durability = core::QosProfile::Durability::TransientLocal;
    }
    // Best effort on request: a reliable reader processes every writer's heartbeats, which
    // Fast DDS 2.9 matches against every reader of the participant (a fleet of 100 robots:
    // 1,200 readers), at the price of retransmissions.
    if (config_.best_effort) q.reliability = core::QosProfile::Reliability::BestEffort;
    const auto* w = core::find_wire_type(t.ros_type);
    if (w != nullptr && w->max_cdr_size > 64 * 1024) q.payloads_on_demand = true;
    Topic* tp = &t;
    try {
      t.sub = context_->create_raw_subscription(
          t.dds_topic, t.ros_type,
          [this, tp](const std::vector<uint8_t>& cdr, const core::MessageInfo& info) { on_sample(*tp, cdr, info); }, q);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: cannot subscribe to %s: %s\n", name_.c_str(), t.ros_name.c_str(), e.what());
    }
  }

  // A DDS listener thread: never waits for anything but the server's queue lock.
  void on_sample(Topic& t, const std::vector<uint8_t>& cdr, const core::MessageInfo& info) {
    const int64_t stamp = core::leading_stamp_ns(t.ros_type, cdr.data(), cdr.size());
    if (t.is_clock && stamp >= 0) {
      int64_t prev = sim_now_.load();
      while (stamp > prev && !sim_now_.compare_exchange_weak(prev, stamp)) {
      }
      if (stamp > prev) server_->send_time(static_cast<uint64_t>(stamp));
    }
    const uint32_t ch = t.live_channel.load();
    if (ch == 0) return;
    const int64_t sim = sim_now_.load();
    const int64_t wall = info.reception_timestamp_ns > 0 ? info.reception_timestamp_ns : wall_ns();
    int64_t ts = wall;
    if (sim >= 0) {
      // A sim-time stamp is nearer the sim clock than the wall clock (by decades).
      ts = stamp >= 0 && std::llabs(stamp - sim) < std::llabs(stamp - wall) ? stamp : sim;
    } else if (stamp >= 0 && !clock_dds_.empty() && std::llabs(wall - stamp) > kYearNs) {
      // No clock sample yet, but one is coming (a sample of step 0 may overtake the clock of
      // step 0: another writer, another path): a stamp years from the wall clock is sim time.
      ts = stamp;
    }
    server_->send_message(ch, static_cast<uint64_t>(ts), cdr.data(), cdr.size());
  }

  void subscribe_channel(uint32_t ch) {
    std::lock_guard<std::mutex> lk(mutex_);
    for (auto& [name, t] : topics_) {
      if (t->channel != ch) continue;
      ensure_subscribed(*t);
      t->live_channel = ch;
    }
  }

  void unsubscribe_channel(uint32_t ch) {
    std::shared_ptr<core::RawSubscription> gone;
    {
      std::lock_guard<std::mutex> lk(mutex_);
      for (auto& [name, t] : topics_) {
        if (t->channel != ch) continue;
        t->live_channel = 0;
        if (!t->keep_subscribed) gone = std::move(t->sub);
      }
    }
    gone.reset();  // outside the lock: waits for a callback in flight
  }

  // Says when the publishers matched with a reader of the bridge change (a client then knows
  // from which message on it sees a topic).
  void log_matches() {
    std::lock_guard<std::mutex> lk(mutex_);
    for (auto& [name, t] : topics_) {
      const size_t n = t->sub ? t->sub->matched_publishers() : 0;
      if (n == t->matched_logged) continue;
      t->matched_logged = n;
      std::fprintf(stderr, "%s: %s: %zu publisher(s) matched\n", name_.c_str(), t->ros_name.c_str(), n);
    }
  }

  // The wire contract's topics of a robot namespace (DESIGN.md) and their types.
  static const std::map<std::string, std::string>& contract_topics() {
    static const std::map<std::string, std::string> topics = {
        {"reference", "omni_msgs/msg/Reference"},       {"measured_pose", "omni_msgs/msg/MeasuredPose"},
        {"state_estimate", "omni_msgs/msg/StateEstimate"}, {"wheel_command", "omni_msgs/msg/WheelCommand"},
        {"controller_status", "omni_msgs/msg/ControllerStatus"}, {"ground_truth", "omni_msgs/msg/GroundTruth"},
        {"clock", "rosgraph_msgs/msg/Clock"}};
    return topics;
  }

  // A graph whose DDS writers are created on demand (bringup/fleet.yaml) has no writer of a
  // topic until a reader in another participant exists, so discovery does not show a topic
  // that only its publisher has (controller_status, or measured_pose beside the ideal
  // observer). Every namespace in which discovery shows one topic of the wire contract (with
  // the contract's type) has all of them: they are advertised too, and the bridge's reader,
  // created when a client subscribes, brings the writer.
  static void add_contract_topics(std::map<std::string, std::string>& present) {
    std::set<std::string> namespaces;
    for (const auto& [dds, type] : present) {
      const auto slash = dds.rfind('/');
      if (slash <= 2) continue;  // rt/<topic>: no namespace
      auto it = contract_topics().find(dds.substr(slash + 1));
      if (it != contract_topics().end() && it->second == type) namespaces.insert(dds.substr(0, slash));
    }
    for (const auto& ns : namespaces)
      for (const auto& [topic, type] : contract_topics()) present.emplace(ns + "/" + topic, type);
  }

  // The bridge's own thread: DDS discovery -> advertise / unadvertise.
  void watch_graph() {
    std::set<std::string> reported;  // topics of a type this build cannot serve, said once
    std::unique_lock<std::mutex> wl(wake_mutex_);
    while (running_) {
      wl.unlock();
      std::map<std::string, std::string> present;  // dds topic -> ros type
      for (const auto& e : context_->discovered_endpoints()) {
        if (e.dds_topic.rfind("rt/", 0) != 0) continue;
        const std::string type = core::ros_type_of_dds(e.dds_type);
        if (type.empty() || core::find_wire_type(type) == nullptr) {
          if (reported.insert(e.dds_topic).second)
            std::fprintf(stderr, "%s: not bridging %s: its type %s is not a wire type of this build\n", name_.c_str(),
                         e.dds_topic.substr(2).c_str(), e.dds_type.c_str());
          continue;
        }
        present.emplace(e.dds_topic, type);
      }
      add_contract_topics(present);
      std::vector<std::shared_ptr<core::RawSubscription>> gone;
      {
        std::lock_guard<std::mutex> lk(mutex_);
        for (const auto& [dds, type] : present) {
          Topic& t = topic_for(dds, type);
          if (t.channel != 0) continue;
          if (t.ros_type != type) {  // the clock placeholder of another type: take the graph's
            if (t.sub) gone.push_back(std::move(t.sub));
            t.ros_type = type;
          }
          t.channel = next_channel_++;
          foxglove::Channel c;
          c.id = t.channel;
          c.topic = t.ros_name;
          c.encoding = "cdr";
          c.schema_name = type;
          c.schema = core::ros2msg_schema(type);
          c.schema_encoding = "ros2msg";
          server_->advertise(c);
          if (t.keep_subscribed) ensure_subscribed(t);
        }
        for (auto it = topics_.begin(); it != topics_.end();) {
          Topic& t = *it->second;
          if (t.channel == 0 || present.count(it->first)) {
            ++it;
            continue;
          }
          server_->unadvertise(t.channel);
          t.live_channel = 0;
          t.channel = 0;
          if (t.keep_subscribed) {
            ++it;
            continue;
          }
          if (t.sub) gone.push_back(std::move(t.sub));
          gone_topics_.push_back(std::move(it->second));  // a callback may still hold it
          it = topics_.erase(it);
        }
      }
      gone.clear();  // outside the lock
      log_matches();
      wl.lock();
      wake_.wait_for(wl, std::chrono::duration<double>(config_.graph_period), [this] { return !running_; });
    }
  }

  Config config_;
  std::string name_, clock_dds_;
  std::unique_ptr<core::Context> context_;
  std::unique_ptr<foxglove::Server> server_;
  std::mutex mutex_;  // topics_, next_channel_
  std::map<std::string, std::unique_ptr<Topic>> topics_;
  std::vector<std::unique_ptr<Topic>> gone_topics_;
  uint32_t next_channel_ = 1;
  std::atomic<int64_t> sim_now_{-1};
  std::thread graph_thread_;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool running_ = false;
};

void validate(const params::ParameterSet& p) { load_config(p); }

// A monitor: it waits for nothing and publishes nothing on DDS.
core::ComponentTopics topics(const params::ParameterSet&) { return {{}, {}}; }

}  // namespace

OMNI_REGISTER_COMPONENT(FoxgloveBridge, "foxglove_bridge", "foxglove_bridge",
                        "Foxglove WebSocket server (foxglove.websocket.v1): every topic of the graph as a cdr channel "
                        "with its ros2msg schema, sim time from /clock",
                        validate);
OMNI_REGISTER_COMPONENT_TOPICS("foxglove_bridge", topics);

}  // namespace omni::components
