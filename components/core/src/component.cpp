#include "omni/core/component.hpp"

#include <algorithm>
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

Node::~Node() {
  if (params_log_ != nullptr) std::fclose(params_log_);
}

void Node::declare_runtime_parameters(std::vector<std::string> keys, ParameterApply apply) {
  runtime_keys_ = std::move(keys);
  apply_ = std::move(apply);
}

bool Node::runtime_parameter(const std::string& key) const {
  for (const auto& k : runtime_keys_) {
    if (k == key) return true;
    if (!k.empty() && k.back() == '.' && key.compare(0, k.size(), k) == 0) return true;  // a prefix "limits."
  }
  return false;
}

void Node::queue_parameter_change(params::ParameterSet next, std::vector<std::string> keys, std::string origin) {
  pending_params_ = std::make_unique<params::ParameterSet>(std::move(next));
  // A key set again before the boundary takes effect once, with its last value.
  for (auto it = pending_changes_.begin(); it != pending_changes_.end();) {
    auto& k = it->first;
    k.erase(std::remove_if(k.begin(), k.end(), [&](const std::string& x) {
              return std::find(keys.begin(), keys.end(), x) != keys.end();
            }), k.end());
    it = k.empty() ? pending_changes_.erase(it) : it + 1;
  }
  pending_changes_.emplace_back(std::move(keys), std::move(origin));
  change_pending_ = true;
}

void Node::schedule_parameter_change(long step, params::ParameterSet next, std::vector<std::string> keys) {
  Scripted sc{step, std::make_shared<params::ParameterSet>(std::move(next)), std::move(keys)};
  auto it = scripted_.begin();
  while (it != scripted_.end() && it->step <= step) ++it;
  scripted_.insert(it, std::move(sc));
  next_scripted_step_ = scripted_.front().step;
}

void Node::apply_parameter_changes(long step, double t) {
  std::vector<std::string> changed;
  if (change_pending_) {
    params_ = std::move(*pending_params_);
    pending_params_.reset();
    for (const auto& [keys, origin] : pending_changes_) {
      record_change(step, t, keys, origin);
      changed.insert(changed.end(), keys.begin(), keys.end());
    }
    pending_changes_.clear();
    change_pending_ = false;
  }
  while (!scripted_.empty() && scripted_.front().step <= step) {
    // A scripted change was validated against the parameters before it; applied on top of
    // the current ones, so a live change in between is kept for the other keys.
    for (const auto& k : scripted_.front().keys) {
      const auto& decl = scripted_.front().next->declarations();
      const auto it = decl.find(k);
      if (it != decl.end()) params_.assign(k, YAML::Clone(it->second.value), "--set-at " + std::to_string(scripted_.front().step));
    }
    record_change(step, t, scripted_.front().keys, "--set-at " + std::to_string(scripted_.front().step));
    changed.insert(changed.end(), scripted_.front().keys.begin(), scripted_.front().keys.end());
    scripted_.erase(scripted_.begin());
  }
  next_scripted_step_ = scripted_.empty() ? std::numeric_limits<long>::max() : scripted_.front().step;
  if (changed.empty()) return;
  // Re-read with the component's own getters: the declarations (values, ranges) follow.
  if (apply_) apply_(params_, changed);
  ++changes_applied_;
  if (on_parameters_changed_) on_parameters_changed_(changed);
}

namespace {
std::string value_text(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}
}  // namespace

void Node::record_change(long step, double t, const std::vector<std::string>& keys, const std::string& origin) {
  for (const auto& k : keys) {
    const auto& decl = params_.declarations();
    const auto it = decl.find(k);
    const std::string v = it != decl.end() ? value_text(it->second.value) : std::string("?");
    char head[96];
    std::snprintf(head, sizeof head, "step=%ld t=%.6f ", step, t);
    const std::string line = std::string(head) + fully_qualified_name() + " " + k + "=" + v + " (" + origin + ")";
    std::fprintf(stderr, "%s: parameter %s = %s from step %ld (%s)\n", fully_qualified_name().c_str(), k.c_str(),
                 v.c_str(), step, origin.c_str());
    if (!options_.log_dir.empty()) {
      if (params_log_ == nullptr) {
        std::string flat;
        for (char c : ns_) flat += c == '/' ? '_' : c;
        while (!flat.empty() && flat.front() == '_') flat.erase(flat.begin());
        const std::string path = options_.log_dir + "/" + (flat.empty() ? std::string("graph") : flat) + "." + name_ +
                                 ".params.log";
        // A respawned component (checkpoint.resume) continues the file of the process before.
        const auto& d = params_.declarations();
        const auto resume = d.find("checkpoint.resume");
        const bool append = resume != d.end() && resume->second.value.IsScalar() && resume->second.value.Scalar() == "true";
        params_log_ = std::fopen(path.c_str(), append ? "a" : "w");
        if (params_log_ == nullptr)
          std::fprintf(stderr, "%s: cannot write %s\n", fully_qualified_name().c_str(), path.c_str());
      }
      if (params_log_ != nullptr) {
        std::fprintf(params_log_, "%s\n", line.c_str());
        std::fflush(params_log_);
      }
    }
  }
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
