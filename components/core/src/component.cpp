#include "omni/core/component.hpp"

#include <condition_variable>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

namespace omni::core {

const char* state_name(LifecycleState s) {
  switch (s) {
    case LifecycleState::Unconfigured: return "unconfigured";
    case LifecycleState::Inactive: return "inactive";
    case LifecycleState::Active: return "active";
    case LifecycleState::Finalized: return "finalized";
  }
  return "?";
}

Node::Node(Context& context, TimerService& timers, std::string name, std::string ns, params::ParameterSet params,
           NodeOptions options)
    : context_(context), timers_(timers), name_(std::move(name)), ns_(std::move(ns)), params_(std::move(params)),
      options_(std::move(options)) {
  // Announce the node on ros_discovery_info, so ROS 2 tools list it (ros2 node list).
  context_.add_ros_node(ns_, name_);
}

std::string Node::fully_qualified_name() const {
  if (ns_.empty() || ns_ == "/") return "/" + name_;
  return ns_ + "/" + name_;
}

std::string Node::resolve(const std::string& topic) const {
  if (!topic.empty() && topic[0] == '/') return topic;
  if (ns_.empty() || ns_ == "/") return "/" + topic;
  return ns_ + "/" + topic;
}

void Node::post_after(std::chrono::nanoseconds delay, std::function<void()> task) {
  timers_.post_after(delay, std::move(task));
}

void Node::post_at(std::chrono::steady_clock::time_point when, std::function<void()> task) {
  timers_.post_at(when, std::move(task));
}

struct TimerService::Impl {
  Context& context;
  std::mutex mutex;
  std::condition_variable wake;
  std::multimap<std::chrono::steady_clock::time_point, std::function<void()>> due;
  bool stopping = false;
  std::thread thread;
  explicit Impl(Context& c) : context(c) {
    thread = std::thread([this] { run(); });
  }
  void run() {
    std::unique_lock<std::mutex> lock(mutex);
    while (!stopping) {
      if (due.empty()) {
        wake.wait(lock);
        continue;
      }
      auto first = due.begin();
      if (wake.wait_until(lock, first->first) == std::cv_status::timeout || first->first <= std::chrono::steady_clock::now()) {
        if (stopping) break;
        // Every task that is due, in deadline order.
        std::vector<std::function<void()>> ready;
        const auto now = std::chrono::steady_clock::now();
        for (auto it = due.begin(); it != due.end() && it->first <= now; it = due.erase(it)) ready.push_back(std::move(it->second));
        lock.unlock();
        for (auto& task : ready) context.post(std::move(task));
        lock.lock();
      }
    }
  }
};

TimerService::TimerService(Context& context) : impl_(std::make_unique<Impl>(context)) {}
TimerService::~TimerService() { stop(); }

void TimerService::post_after(std::chrono::nanoseconds delay, std::function<void()> task) {
  post_at(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(delay),
          std::move(task));
}

void TimerService::post_at(std::chrono::steady_clock::time_point when, std::function<void()> task) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->stopping) return;
  // The thread sleeps until the earliest deadline: wake it only when this one is earlier
  // (a fleet container posts a retransmission timer per robot per step, each later than
  // the ones already waiting; waking the thread for each cost a context switch).
  const bool earliest = impl_->due.empty() || when < impl_->due.begin()->first;
  impl_->due.emplace(when, std::move(task));
  if (earliest) impl_->wake.notify_all();
}

void TimerService::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->stopping) return;
    impl_->stopping = true;
    impl_->wake.notify_all();
  }
  if (impl_->thread.joinable()) impl_->thread.join();
}

void Node::finished() {
  if (finished_) return;
  finished_ = true;
  // The acknowledgement wait runs as an executor task, never inside the callback that
  // called this: with dispatch on receive that callback runs on Fast DDS's receive thread,
  // the thread that would have to take in the very ACKNACKs waited for (the wait then ran
  // into its 2 s timeout in every process of a lockstep graph over UDP or shared memory).
  context_.post_blocking([this] {
    for (const auto& wait : raw_publishers_) {
      const std::string late = wait(std::chrono::milliseconds(2000));
      if (!late.empty())
        std::fprintf(stderr, "%s: warning: %s not acknowledged by every remote reader within 2 s of the run's end\n",
                     fully_qualified_name().c_str(), late.c_str());
    }
    if (on_finished_) on_finished_();
  });
}

std::map<std::string, ComponentInfo>& component_registry() {
  static std::map<std::string, ComponentInfo> registry;
  return registry;
}

const ComponentInfo* find_component(const std::string& name) {
  auto& r = component_registry();
  auto it = r.find(name);
  return it == r.end() ? nullptr : &it->second;
}

namespace detail {
RegistrationScope*& registration_scope() {
  static RegistrationScope* scope = nullptr;
  return scope;
}
}  // namespace detail

ComponentRegistrar::ComponentRegistrar(ComponentInfo info) {
  // While a component library loads (component_library.cpp), its registrations are recorded;
  // a name that is taken is refused there, never silently replaced.
  if (detail::RegistrationScope* scope = detail::registration_scope()) {
    if (component_registry().count(info.name) != 0) {
      scope->duplicates.push_back(info.name);
      return;
    }
    scope->registered.push_back(info.name);
  }
  params::declare_node_name(info.default_node_name);  // a section a parameter file may hold
  component_registry()[info.name] = std::move(info);
}

ComponentTopicsRegistrar::ComponentTopicsRegistrar(const std::string& plugin,
                                                   std::function<ComponentTopics(const params::ParameterSet&)> topics) {
  if (const detail::RegistrationScope* scope = detail::registration_scope())
    for (const auto& d : scope->duplicates)
      if (d == plugin) return;  // refused: the registered one keeps its own
  auto it = component_registry().find(plugin);
  if (it != component_registry().end()) it->second.topics = std::move(topics);
}

}  // namespace omni::core
