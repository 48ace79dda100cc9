// Components: the thin adapters of layer 3 and what they see of the middleware.
//
// A component (like an rclcpp_components node) is registered by name with one line,
//   OMNI_REGISTER_COMPONENT(omni::components::Controller, "controller", "controller");
// and loaded by a container process. It gets a Node: its name and namespace, its
// parameters (ROS 2 params YAML, overrides), publishers and subscriptions by ROS topic
// name, a way to post work, and a managed lifecycle in the spirit of ROS 2 managed nodes:
//
//   unconfigured --configure--> inactive --activate--> active
//   active --deactivate--> inactive;  any --shutdown--> finalized
//
// Publishers created through the Node publish only while the component is active
// (a configured but inactive component publishes nothing); subscriptions always deliver,
// and the component decides what an inactive state means for its input.
// No Fast DDS header is reachable from here.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "omni/scenario/params.hpp"
#include "omni/core/transport.hpp"

namespace omni::core {

// ROS 2 lifecycle_msgs/State ids.
enum class LifecycleState : uint8_t { Unconfigured = 1, Inactive = 2, Active = 3, Finalized = 4 };
const char* state_name(LifecycleState s);

class Node;

// A publisher that is silent unless its component is active.
template <class T>
class LifecyclePublisher {
 public:
  LifecyclePublisher(std::shared_ptr<Publisher<T>> pub, const std::atomic<LifecycleState>* state)
      : pub_(std::move(pub)), state_(state) {}
  // Returns false (and counts) when the component is not active.
  bool publish(const T& msg) {
    if (state_->load() != LifecycleState::Active) {
      ++suppressed_;
      return false;
    }
    pub_->publish(msg);
    return true;
  }
  // The same, marked as the end of the run (Publisher::publish_end_of_run).
  bool publish_end_of_run(const T& msg) {
    if (state_->load() != LifecycleState::Active) {
      ++suppressed_;
      return false;
    }
    pub_->publish_end_of_run(msg);
    return true;
  }
  Publisher<T>& raw() { return *pub_; }
  uint64_t suppressed() const { return suppressed_; }

 private:
  std::shared_ptr<Publisher<T>> pub_;
  const std::atomic<LifecycleState>* state_;
  uint64_t suppressed_ = 0;
};

struct NodeOptions {
  std::string log_dir;  // where the component that owns the run log writes it ("" = none)
  // Parameters of another node of the same graph from the same files and overrides (the
  // plant starts on the trajectory's reference, so it reads the trajectory's section).
  std::function<params::ParameterSet(const std::string& node_name)> sibling_params;
};

// Delayed tasks for the executor: one thread per container sleeps until the next deadline
// and posts the task to the Context, so callbacks still run one at a time. Stopped (and
// joined) by the container before the Context goes away.
class TimerService {
 public:
  explicit TimerService(Context& context);
  ~TimerService();
  void post_after(std::chrono::nanoseconds delay, std::function<void()> task);
  void post_at(std::chrono::steady_clock::time_point when, std::function<void()> task);
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class Node {
 public:
  Node(Context& context, TimerService& timers, std::string name, std::string ns, params::ParameterSet params,
       NodeOptions options);
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  const std::string& ns() const { return ns_; }
  // "/omni/controller"
  std::string fully_qualified_name() const;
  params::ParameterSet& params() { return params_; }
  const NodeOptions& options() const { return options_; }
  Context& context() { return context_; }

  // ROS topic names: relative ones resolve in the node's namespace ("reference" ->
  // "/omni/reference" -> DDS "rt/omni/reference"); absolute ones stay ("/clock").
  std::string resolve(const std::string& topic) const;

  template <class T>
  std::shared_ptr<LifecyclePublisher<T>> create_publisher(const std::string& topic,
                                                          const QosProfile& qos = control_path_qos()) {
    auto pub = context_.create_publisher<T>(dds_topic_name(ns_, topic), qos);
    // ros2 node info: listed while its DDS writer exists (with writers on demand, from the
    // writer's creation on).
    context_.add_ros_node_publisher(ns_, name_, *pub);
    raw_publishers_.push_back([p = pub.get()](std::chrono::milliseconds t) {
      return p->wait_for_acknowledgments(t) ? std::string() : p->topic();
    });
    return std::make_shared<LifecyclePublisher<T>>(std::move(pub), &state_);
  }

  template <class T>
  std::shared_ptr<Subscription<T>> create_subscription(const std::string& topic, std::function<void(const T&)> callback,
                                                       const QosProfile& qos = control_path_qos(),
                                                       const SubscriptionEvents& events = {}) {
    auto sub = context_.create_subscription<T>(
        dds_topic_name(ns_, topic), [cb = std::move(callback)](const T& msg, const MessageInfo&) { cb(msg); }, qos,
        events);
    context_.add_ros_node_endpoint(ns_, name_, sub->gid(), /*is_writer=*/false);
    inputs_.push_back([w = std::weak_ptr<Subscription<T>>(sub), ros_name = resolve(topic)] {
      const auto s = w.lock();
      return s ? InputStatus{ros_name, s->matched_publishers(), s->received()} : InputStatus{ros_name, 0, 0};
    });
    return sub;
  }
  // The same with the sample's MessageInfo (its writer, its end-of-run marker).
  template <class T>
  std::shared_ptr<Subscription<T>> create_subscription(const std::string& topic,
                                                       std::function<void(const T&, const MessageInfo&)> callback,
                                                       const QosProfile& qos = control_path_qos(),
                                                       const SubscriptionEvents& events = {}) {
    auto sub = context_.create_subscription<T>(dds_topic_name(ns_, topic), std::move(callback), qos, events);
    context_.add_ros_node_endpoint(ns_, name_, sub->gid(), /*is_writer=*/false);
    return sub;
  }

  // The node's subscriptions as they stand: ROS name, matched publishers, samples received
  // (the container's "waiting for" notice).
  struct InputStatus {
    std::string topic;
    size_t publishers = 0;
    uint64_t received = 0;
  };
  std::vector<InputStatus> inputs() const {
    std::vector<InputStatus> out;
    for (const auto& f : inputs_) out.push_back(f());
    return out;
  }

  // Runs `task` on the executor thread after `delay` (wall clock). Used for retransmission
  // timers and realtime loops; the task is dropped when the context shuts down.
  void post_after(std::chrono::nanoseconds delay, std::function<void()> task);
  void post_at(std::chrono::steady_clock::time_point when, std::function<void()> task);
  void post(std::function<void()> task) { context_.post(std::move(task)); }

  // The component's run is complete (lockstep: the last step is done): wait until the
  // remote readers acknowledged what was published, then tell the container.
  void finished();
  bool is_finished() const { return finished_; }

  LifecycleState state() const { return state_.load(); }
  bool active() const { return state_.load() == LifecycleState::Active; }

  // --- parameters that change at run time (served by node_services.hpp) ---
  // The keys of this node that may change while it runs, and what applies them. `apply` runs
  // on the executor at the component's period boundary (apply_parameter_changes), with the
  // node's parameters as they are from then on and the keys that changed. Every other key is
  // read-only (read at configure time only).
  using ParameterApply = std::function<void(const params::ParameterSet& now, const std::vector<std::string>& changed)>;
  void declare_runtime_parameters(std::vector<std::string> keys, ParameterApply apply);
  bool runtime_parameter(const std::string& key) const;
  const std::vector<std::string>& runtime_parameters() const { return runtime_keys_; }
  // The component, at each period boundary, before the step: a change waits to take effect at
  // `step`. A cheap test (two members); the work is in apply_parameter_changes.
  bool parameter_change_due(long step) const { return change_pending_ || step >= next_scripted_step_; }
  // Applies what is due at `step` (of time `t`): the live changes made since the last boundary
  // and the scripted ones (--set-at) of steps up to `step`, in that order. Each change is
  // printed, written with its step to the sidecar file `<log_dir>/<ns>.<node>.params.log`
  // (beside the run log), and reported to on_parameters_changed (the /parameter_events
  // publisher).
  void apply_parameter_changes(long step, double t);
  // The parameters as they will be once the queued changes apply: what a new change is
  // validated against.
  const params::ParameterSet& next_parameters() const { return pending_params_ ? *pending_params_ : params_; }
  // A validated live change (the node's parameters with it applied, and the keys it sets).
  void queue_parameter_change(params::ParameterSet next, std::vector<std::string> keys, std::string origin);
  // A scripted change (--set-at STEP node.key=value), validated by the caller; in step order.
  void schedule_parameter_change(long step, params::ParameterSet next, std::vector<std::string> keys);
  void set_on_parameters_changed(std::function<void(const std::vector<std::string>& keys)> f) {
    on_parameters_changed_ = std::move(f);
  }
  uint64_t parameter_changes_applied() const { return changes_applied_; }

  // Set by the container.
  void set_state(LifecycleState s) { state_.store(s); }
  void set_on_finished(std::function<void()> f) { on_finished_ = std::move(f); }

 private:
  Context& context_;
  TimerService& timers_;
  std::string name_, ns_;
  params::ParameterSet params_;
  NodeOptions options_;
  std::atomic<LifecycleState> state_{LifecycleState::Unconfigured};
  // Per publisher: waits for its remote readers' acknowledgements; its DDS topic if they
  // did not all come within the time, else empty.
  std::vector<std::function<std::string(std::chrono::milliseconds)>> raw_publishers_;
  std::vector<std::function<InputStatus()>> inputs_;
  bool finished_ = false;
  std::function<void()> on_finished_;
  // Run-time parameters (executor thread only).
  std::vector<std::string> runtime_keys_;
  ParameterApply apply_;
  bool change_pending_ = false;
  long next_scripted_step_ = std::numeric_limits<long>::max();
  std::unique_ptr<params::ParameterSet> pending_params_;
  std::vector<std::pair<std::vector<std::string>, std::string>> pending_changes_;  // keys, origin
  struct Scripted {
    long step;
    std::shared_ptr<params::ParameterSet> next;
    std::vector<std::string> keys;
  };
  std::vector<Scripted> scripted_;  // by step
  std::function<void(const std::vector<std::string>&)> on_parameters_changed_;
  uint64_t changes_applied_ = 0;
  std::FILE* params_log_ = nullptr;
  void record_change(long step, double t, const std::vector<std::string>& keys, const std::string& origin);

 public:
  ~Node();
};

class Component {
 public:
  virtual ~Component() = default;
  // Read parameters (throwing params::ConfigError on mistakes), create endpoints.
  virtual void on_configure(Node& node) = 0;
  virtual void on_activate() {}
  virtual void on_deactivate() {}
  virtual void on_shutdown() {}
};

// ---------------------------------------------------------------- registry
struct ComponentTopics {
  std::vector<std::string> inputs, outputs;
};

struct ComponentInfo {
  std::string name;               // plugin name used by containers and launch files
  std::string default_node_name;  // its section in the params file
  std::string summary;
  std::function<std::unique_ptr<Component>()> create;
  // Validates a parameter set exactly as on_configure would (without any DDS), so that
  // `omni launch --check` can refuse bad parameters before anything starts.
  std::function<void(const params::ParameterSet&)> validate;
  // The topics the component waits for to compute its steps (inputs) and those it publishes
  // (outputs), for its parameters; relative names resolve in the node's namespace. `omni
  // launch --check` refuses a launch in which an input has no publisher. Empty: not declared.
  std::function<ComponentTopics(const params::ParameterSet&)> topics;
};

std::map<std::string, ComponentInfo>& component_registry();
const ComponentInfo* find_component(const std::string& name);

struct ComponentRegistrar {
  explicit ComponentRegistrar(ComponentInfo info);
};

namespace detail {
// The registrations made while a component library loads (component_library.hpp).
struct RegistrationScope {
  std::vector<std::string> registered, duplicates;
};
RegistrationScope*& registration_scope();
}  // namespace detail

// Declares the topics of a component registered earlier in the same file.
struct ComponentTopicsRegistrar {
  ComponentTopicsRegistrar(const std::string& plugin, std::function<ComponentTopics(const params::ParameterSet&)> topics);
};

#define OMNI_REGISTER_COMPONENT_CONCAT2(a, b) a##b
#define OMNI_REGISTER_COMPONENT_CONCAT(a, b) OMNI_REGISTER_COMPONENT_CONCAT2(a, b)
// One line per component: class, plugin name, default node name, summary, validator.
#define OMNI_REGISTER_COMPONENT(Class, plugin, node, summary, validator)                          \
  static const ::omni::core::ComponentRegistrar OMNI_REGISTER_COMPONENT_CONCAT(omni_registrar_, __LINE__)( \
      ::omni::core::ComponentInfo{plugin, node, summary, [] { return std::make_unique<Class>(); }, validator, {}})

// After OMNI_REGISTER_COMPONENT in the same file: its input and output topics.
#define OMNI_REGISTER_COMPONENT_TOPICS(plugin, topics)                                                  \
  static const ::omni::core::ComponentTopicsRegistrar OMNI_REGISTER_COMPONENT_CONCAT(omni_topics_, __LINE__)( \
      plugin, topics)

}  // namespace omni::core
