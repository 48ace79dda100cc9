#include "omni/core/container.hpp"
#include "omni/core/node_services.hpp"

#include "omni/core/component_library.hpp"
#include "omni/core/security.hpp"

#include <pthread.h>
#include <sched.h>
#include <cstring>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <ctime>
#include <set>
#include <thread>
#include <vector>

namespace omni::core {

const std::string& component_namespace(const ContainerOptions& options, const ComponentSpec& spec) {
  return spec.ns.empty() ? options.ns : spec.ns;
}

std::pair<std::string, std::string> split_override_namespace(const std::string& o) {
  if (o.empty() || o[0] != '/') return {"", o};
  // "/robot_0/trajectory.circle.center=[1.5, 0]": the namespace ends at the last '/' before
  // the first '.' (neither namespaces nor node names hold a '.').
  const auto dot = o.find('.');
  const auto eq = o.find('=');
  const auto slash = dot == std::string::npos ? std::string::npos : o.rfind('/', dot);
  if (dot == std::string::npos || eq == std::string::npos || eq < dot || slash == std::string::npos || slash == 0 ||
      slash + 1 == dot)
    throw params::ConfigError("command line", o,
                              "a namespaced override is /NAMESPACE/node.key=value or /NAMESPACE/*.key=value");
  return {o.substr(0, slash), o.substr(slash + 1)};
}

params::ParameterSet node_parameters(const ContainerOptions& options, const std::string& node_name) {
  return node_parameters(options, options.ns, node_name);
}

params::ParameterSet node_parameters(const ContainerOptions& options, const std::string& ns, const std::string& node_name) {
  params::ParameterSet p = params::ParameterSet::load(options.param_files, node_name, ns);
  // "node.key=value" sets one node's parameter; "*.key=value" every node's (like "/**");
  // either may be scoped to one namespace ("/ns/node.key=value"). More specific wins:
  // *.key, then /ns/*.key, then node.key, then /ns/node.key (each in command-line order).
  const std::string prefix = node_name + ".";
  const std::string& norm_ns = ns.empty() ? std::string("/") : ns;
  for (int pass = 0; pass < 4; ++pass) {
    const bool scoped = pass % 2 == 1, wildcard = pass < 2;
    for (const auto& o : options.overrides) {
      const auto [o_ns, rest] = split_override_namespace(o);
      if (scoped != !o_ns.empty() || (scoped && o_ns != norm_ns)) continue;
      if (wildcard && rest.rfind("*.", 0) == 0) p.set_override(rest.substr(2), "command line", true);
      if (!wildcard && rest.rfind(prefix, 0) == 0) p.set_override(rest.substr(prefix.size()));
    }
  }
  return p;
}

namespace {
std::string node_name_of(const ComponentSpec& spec, const ComponentInfo& info) {
  return spec.node_name.empty() ? info.default_node_name : spec.node_name;
}
std::string qualified(const std::string& ns, const std::string& node) {
  return (ns.empty() || ns == "/" ? "" : ns) + "/" + node;
}
}  // namespace

void load_libraries(const ContainerOptions& options) {
  try {
    for (const auto& l : options.libraries) load_component_library(l);
    for (const auto& spec : options.components) load_indexed_component(spec.plugin);
  } catch (const ComponentLibraryError& e) {
    throw std::invalid_argument(e.what());
  }
}

namespace {
// "node.key=value" or "/ns/node.key=value" -> {ns ("" for any), node, key, value}.
struct ScriptedSet {
  std::string ns, node, key, value;
};
ScriptedSet parse_set_at(const std::string& text) {
  const auto [ns, rest] = split_override_namespace(text);
  const auto eq = rest.find('=');
  const auto dot = rest.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0)
    throw params::ConfigError("command line", text, "--set-at takes STEP node.key=value");
  return {ns, rest.substr(0, dot), rest.substr(dot + 1, eq - dot - 1), rest.substr(eq + 1)};
}
}  // namespace

void check_container(const ContainerOptions& options, std::vector<params::ParameterSet>* validated) {
  if (options.components.empty()) throw std::invalid_argument("the container has no components");
  load_libraries(options);
  std::set<std::string> names, namespaces;
  for (const auto& spec : options.components) {
    const ComponentInfo* info = find_component(spec.plugin);
    if (!info) {
      std::string known;
      for (const auto& kv : component_registry()) known += (known.empty() ? "" : ", ") + kv.first;
      throw std::invalid_argument("unknown component '" + spec.plugin + "' (known: " + known + ")");
    }
    const std::string& ns = component_namespace(options, spec);
    try {
      dds_topic_name(ns, "x");  // the ROS name rules for the namespace
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("component '" + spec.plugin + "': namespace '" + ns + "' is not a valid ROS namespace (" +
                                  e.what() + ")");
    }
    namespaces.insert(ns);
    const std::string node = node_name_of(spec, *info);
    if (!names.insert(qualified(ns, node)).second)
      throw std::invalid_argument("two components named '" + node + "' in namespace " + ns);
  }
  for (const auto& o : options.overrides) {
    const auto [o_ns, rest] = split_override_namespace(o);
    const auto dot = rest.find('.');
    if (dot == std::string::npos || rest.find('=') == std::string::npos || rest.find('=') < dot)
      throw params::ConfigError("command line", o, "an override is node.key=value (or *.key=value for every node)");
    if (!o_ns.empty() && !namespaces.count(o_ns)) {
      std::string list;
      for (const auto& n : namespaces) list += (list.empty() ? "" : ", ") + n;
      throw params::ConfigError("command line", o, "no component of this container runs in namespace " + o_ns +
                                                       " (namespaces: " + list + ")");
    }
  }
  std::vector<params::ParameterSet> sets;
  for (const auto& spec : options.components) {
    const ComponentInfo* info = find_component(spec.plugin);
    sets.push_back(node_parameters(options, component_namespace(options, spec), node_name_of(spec, *info)));
    info->validate(sets.back());
  }
  for (const auto& f : options.param_files) params::ParameterSet::load({f}, "_check_", options.ns);
  for (const auto& [step, text] : options.set_at) {
    const ScriptedSet a = parse_set_at(text);
    if (step < 0) throw params::ConfigError("command line", text, "--set-at needs a step >= 0");
    bool found = false;
    for (size_t i = 0; i < options.components.size(); ++i) {
      const auto& spec = options.components[i];
      const ComponentInfo* info = find_component(spec.plugin);
      const std::string& ns = component_namespace(options, spec);
      if (node_name_of(spec, *info) != a.node || (!a.ns.empty() && a.ns != ns)) continue;
      found = true;
      params::ParameterSet p = node_parameters(options, ns, a.node);
      p.set(a.key, YAML::Load(a.value), "--set-at " + std::to_string(step));
      info->validate(p);  // the loader's text for a bad value
    }
    if (!found) throw params::ConfigError("command line", text, "--set-at names no node of this container");
  }
  // A launch checks sections and "/**" keys over all of its processes (check_launch); a
  // container alone cannot: the other processes of its graph may read them.
  if (validated)
    for (auto& s : sets) validated->push_back(std::move(s));
}

bool apply_transition(Node& node, Component& component, uint8_t id, std::string* error) {
  constexpr uint8_t kActivate = 3, kDeactivate = 4;  // lifecycle_msgs/msg/Transition ids
  const LifecycleState state = node.state();
  const auto refuse = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (node.is_finished()) return refuse("its run is finished");
  if (id == kActivate) {
    if (state != LifecycleState::Inactive) return refuse(std::string("activate needs inactive, it is ") + state_name(state));
    node.set_state(LifecycleState::Active);
    component.on_activate();
    return true;
  }
  if (id == kDeactivate) {
    if (state != LifecycleState::Active) return refuse(std::string("deactivate needs active, it is ") + state_name(state));
    node.set_state(LifecycleState::Inactive);
    component.on_deactivate();
    return true;
  }
  return refuse("transition " + std::to_string(id) + " is not taken at run time (3 activate, 4 deactivate)");
}

namespace {
struct SignalWatcher {
  // SIGINT/SIGTERM are blocked in every thread (so Fast DDS's threads inherit the mask)
  // and taken here by sigwait, which shuts the context down.
  std::atomic<bool> stop{false};
  std::atomic<int> signal{0};
  std::thread thread;
  sigset_t set;
  SignalWatcher() {
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
  }
  void start(Context& ctx) {
    thread = std::thread([this, &ctx] {
      // Blocks until a signal comes; join() wakes it with a SIGTERM of its own (a timed wait
      // woke every process 200 times a second and made the end of every run wait up to 5 ms).
      for (;;) {
        int s = 0;
        if (sigwait(&set, &s) != 0) continue;
        if (stop) return;  // join()
        if (s == SIGINT || s == SIGTERM) {
          signal = s;
          ctx.shutdown();
          return;
        }
      }
    });
  }
  // Joins the thread: after this no ctx.shutdown() call can still be running. The Context
  // is destroyed before this watcher (declared first), so run_container() joins it once the
  // executor returns (ThreadSanitizer: the watcher's shutdown() was still notifying the
  // executor's condition variable while the main thread destroyed it).
  void join() {
    if (!thread.joinable()) return;
    stop = true;
    ::pthread_kill(thread.native_handle(), SIGTERM);  // blocked: only the sigwait() above takes it
    thread.join();
  }
  ~SignalWatcher() { join(); }
};

struct Loaded {
  const ComponentInfo* info;
  std::unique_ptr<Node> node;
  std::unique_ptr<Component> component;
  std::unique_ptr<NodeServices> services;
};

bool node_services_on(const ContainerOptions& options) {
  if (options.node_services >= 0) return options.node_services != 0;
  const char* env = std::getenv("OMNI_NODE_SERVICES");
  if (env == nullptr || *env == '\0' || std::string(env) == "on") return true;
  if (std::string(env) == "off") return false;
  throw params::ConfigError("environment", "OMNI_NODE_SERVICES", std::string("'") + env + "' is not on or off");
}

// A transition asked for through change_state (node_services.hpp): activate and deactivate
// as the topic alias takes them (apply_transition), shutdown from any primary state.
bool service_transition(Node& node, Component& component, uint8_t id, std::string* error) {
  if (id == 3 || id == 4) return apply_transition(node, component, id, error);
  if (id == 5 || id == 6 || id == 7) {
    if (node.state() == LifecycleState::Active) component.on_deactivate();
    node.set_state(LifecycleState::Finalized);
    component.on_shutdown();
    return true;
  }
  *error = std::string("transition ") + std::to_string(id) + " is not taken at run time: a container configures its "
           "components once, at start (it takes activate, deactivate and shutdown)";
  return false;
}


}  // namespace

// OMNI_SCHED_FIFO_PRIORITY=N (set by omni launch from a process's scheduling.fifo_priority):
// this thread, the executor that runs every callback (the control path), switches to
// SCHED_FIFO at priority N. Called once the participant exists, so Fast DDS's own threads
// (created with it) keep the normal policy. Not permitted (no CAP_SYS_NICE, RLIMIT_RTPRIO
// too low): a warning, and the run goes on at normal priority.
static void apply_control_path_priority(const std::string& who, bool dispatch_on_receive) {
  const char* env = std::getenv("OMNI_SCHED_FIFO_PRIORITY");
  if (!env || !*env) return;
  char* end = nullptr;
  const long prio = std::strtol(env, &end, 10);
  if (*end != '\0' || prio < 1 || prio > 99)
    throw params::ConfigError("environment", "OMNI_SCHED_FIFO_PRIORITY",
                              std::string("'") + env + "' is not an integer in [1, 99]");
  sched_param sp{};
  sp.sched_priority = static_cast<int>(prio);
  const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0)
    std::fprintf(stderr, "%s: warning: SCHED_FIFO priority %ld for the executor thread not permitted (%s; needs "
                 "CAP_SYS_NICE or RLIMIT_RTPRIO >= %ld): running at normal priority\n",
                 who.c_str(), prio, std::strerror(rc), prio);
  else
    std::fprintf(stderr, "%s: executor thread (the control path) runs SCHED_FIFO priority %ld%s\n", who.c_str(), prio,
                 dispatch_on_receive ? "; samples from other processes run their callbacks on Fast DDS's receive "
                                       "threads (OMNI_DISPATCH=receive)"
                                     : "; every callback runs on it (dispatch: executor)");
}

namespace {
// run_container's callers (omni container, omni foxglove-bridge, a launch's child) exit when
// it returns; a detached thread ends the process if that has not happened after the limit.
void guard_teardown(const std::string& name, int code) {
  static constexpr int kLimitS = 30;
  std::thread([name, code] {
    std::this_thread::sleep_for(std::chrono::seconds(kLimitS));
    std::fprintf(stderr,
                 "%s: the DDS teardown has not finished after %d s (a Fast DDS 2.9.1 deadlock, docs/design.md): "
                 "exiting with %d\n",
                 name.c_str(), kLimitS, code);
    std::fflush(nullptr);
    std::_Exit(code);
  }).detach();
}
}  // namespace

int run_container(const ContainerOptions& options) {
  const auto t_entry = std::chrono::steady_clock::now();  // OMNI_DEBUG_COUNTERS timing
  check_container(options);  // refuse bad input before any DDS entity exists
  SignalWatcher signals;
  ContextOptions co;
  co.participant_name = options.name;
  // The executor thread alone under SCHED_FIFO (launch `scheduling: {threads: executor}`:
  // the priority is in the environment, this process's threads run the normal policy):
  // callbacks run on the executor, at its priority, not on Fast DDS's receive threads.
  // OMNI_DISPATCH, when set, decides.
  if (const char* prio = std::getenv("OMNI_SCHED_FIFO_PRIORITY"); prio != nullptr && *prio != '\0') {
    const char* d = std::getenv("OMNI_DISPATCH");
    if ((d == nullptr || *d == '\0') && ::sched_getscheduler(0) != SCHED_FIFO) co.dispatch_on_receive = 0;
  }
  co.profile_file = options.profile_file;
  {
    // DDS Security: the enclave this process uses unless ROS_SECURITY_ENCLAVE_OVERRIDE
    // names one (omni launch --secure always does): security::default_enclave().
    std::vector<std::string> nodes;
    for (const auto& spec : options.components) nodes.push_back(node_name_of(spec, *find_component(spec.plugin)));
    // One component: /<its ns>/<node>; several: /<container ns>/<process name>.
    co.security_enclave = security::default_enclave(
        nodes.size() == 1 ? component_namespace(options, options.components.front()) : options.ns, options.name, nodes);
  }
  Context context(co);
  TimerService timers(context);
  signals.start(context);

  std::vector<Loaded> loaded;
  loaded.reserve(options.components.size());
  size_t finished = 0;
  // ros_discovery_info is announced once for the whole container, not once per endpoint
  // (a fleet container has thousands).
  context.hold_ros_graph_announcements(true);
  for (const auto& spec : options.components) {
    const ComponentInfo* info = find_component(spec.plugin);
    const std::string node_name = node_name_of(spec, *info);
    const std::string& ns = component_namespace(options, spec);
    NodeOptions no;
    no.log_dir = options.log_dir;
    no.sibling_params = [&options, ns](const std::string& n) { return node_parameters(options, ns, n); };
    Loaded l{info, std::make_unique<Node>(context, timers, node_name, ns, node_parameters(options, ns, node_name), no),
             info->create()};
    l.node->set_on_finished([&finished, &context, &loaded] {
      if (++finished == loaded.size()) context.shutdown();
    });
    loaded.push_back(std::move(l));
  }
  for (auto& l : loaded) {
    l.component->on_configure(*l.node);
    l.node->set_state(LifecycleState::Inactive);
  }
  // ROS 2's parameter and lifecycle services of every node (node_services.hpp), and the
  // scripted changes (--set-at), validated as a live set is.
  std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> parameter_events;
  if (node_services_on(options)) {
    QosProfile events_qos = control_path_qos();
    events_qos.payloads_on_demand = true;
    try {
      parameter_events = context.create_publisher<rcl_interfaces::msg::ParameterEvent>(
          dds_topic_name("/", "/parameter_events"), events_qos);
      for (auto& l : loaded) {
        Loaded* target = &l;
        NodeServicesHooks hooks;
        hooks.validate = l.info->validate;
        hooks.transition = [target](uint8_t id, std::string* error) {
          return service_transition(*target->node, *target->component, id, error);
        };
        l.services = std::make_unique<NodeServices>(*l.node, std::move(hooks), parameter_events);
      }
    } catch (const std::runtime_error& e) {
      // An enclave whose permissions predate the services (omni security): the graph runs
      // without them.
      std::fprintf(stderr, "%s: warning: ROS 2 parameter and lifecycle services not available: %s\n",
                   options.name.c_str(), e.what());
      for (auto& l : loaded) l.services.reset();
      parameter_events.reset();
    }
  }
  for (const auto& [step, text] : options.set_at) {
    const ScriptedSet a = parse_set_at(text);
    for (auto& l : loaded) {
      if (l.node->name() != a.node || (!a.ns.empty() && a.ns != l.node->ns())) continue;
      if (!l.services)
        throw params::ConfigError("command line", text, "--set-at needs the node services (OMNI_NODE_SERVICES=on)");
      params::ParameterSet next = l.services->check_scripted(l.node->next_parameters(), a.key, a.value,
                                                             "--set-at " + std::to_string(step));
      l.node->schedule_parameter_change(step, std::move(next), {a.key});
    }
  }
  std::vector<size_t> inputs_after_configure;
  for (auto& l : loaded) inputs_after_configure.push_back(l.node->inputs().size());
  // Lifecycle transitions over DDS: /<ns>/<node>/lifecycle (apply_transition).
  std::vector<std::shared_ptr<Subscription<lifecycle_msgs::msg::Transition>>> lifecycle_subs;
  for (auto& l : loaded) {
    Loaded* target = &l;  // `loaded` does not change size from here on
    lifecycle_subs.push_back(l.node->create_subscription<lifecycle_msgs::msg::Transition>(
        l.node->name() + "/lifecycle", [target, &context](const lifecycle_msgs::msg::Transition& t) {
          // On the executor thread in any case: a transition creates and deletes DDS
          // entities and may talk to hardware, neither of which may happen on a Fast DDS
          // receive thread (dispatch on receive runs callbacks there).
          context.post_blocking([target, id = t.id()] {
            std::string error;
            const std::string who = target->node->fully_qualified_name();
            if (apply_transition(*target->node, *target->component, id, &error))
              std::fprintf(stderr, "%s: lifecycle transition %u: now %s\n", who.c_str(), unsigned(id),
                           state_name(target->node->state()));
            else
              std::fprintf(stderr, "%s: lifecycle transition %u refused: %s\n", who.c_str(), unsigned(id), error.c_str());
          });
        }));
  }
  context.hold_ros_graph_announcements(false);
  if (options.autostart) {
    // Activation runs on the executor so that it is ordered with the callbacks.
    context.post([&loaded] {
      for (auto& l : loaded) {
        l.node->set_state(LifecycleState::Active);
        l.component->on_activate();
      }
    });
  }
  // What a component waits for, when its inputs do not come (ContainerOptions::wait_notice):
  // checked every 200 ms on the executor until every component has had an input.
  struct Waiting {
    size_t inputs = 0;  // its own subscriptions (configured before the lifecycle ones)
    bool noticed = false, done = false;
    std::chrono::steady_clock::time_point next_notice;
  };
  std::vector<Waiting> waiting(loaded.size());
  const auto activated = std::chrono::steady_clock::now();
  for (size_t i = 0; i < loaded.size(); ++i) {
    waiting[i].inputs = inputs_after_configure[i];
    waiting[i].next_notice = activated + options.wait_notice;
  }
  std::function<void()> check_inputs;
  check_inputs = [&] {
    bool again = false;
    const auto now = std::chrono::steady_clock::now();
    for (size_t i = 0; i < loaded.size(); ++i) {
      Waiting& w = waiting[i];
      if (w.done || w.inputs == 0 || loaded[i].node->is_finished()) continue;
      auto inputs = loaded[i].node->inputs();
      inputs.resize(std::min(inputs.size(), w.inputs));
      bool received = false;
      for (const auto& in : inputs) received = received || in.received > 0;
      const std::string who = loaded[i].node->fully_qualified_name();
      if (received) {
        if (w.noticed) std::fprintf(stderr, "%s: its inputs arrived; running\n", who.c_str());
        w.done = true;
        continue;
      }
      again = true;
      if (now < w.next_notice) continue;
      std::string list;
      for (const auto& in : inputs)
        list += (list.empty() ? "" : ", ") + in.topic +
                (in.publishers == 0 ? " (no publisher yet)"
                                    : " (" + std::to_string(in.publishers) + " publisher" +
                                          (in.publishers > 1 ? "s" : "") + ", no sample yet)");
      std::fprintf(stderr, "%s: waiting for %s\n", who.c_str(), list.c_str());
      w.noticed = true;
      w.next_notice = now + std::min(10 * options.wait_notice, std::chrono::milliseconds(10000));
    }
    if (again) loaded.front().node->post_after(std::chrono::milliseconds(200), [&check_inputs] { check_inputs(); });
  };
  if (options.wait_notice.count() > 0 && !loaded.empty())
    loaded.front().node->post_after(std::chrono::milliseconds(200), [&check_inputs] { check_inputs(); });
  apply_control_path_priority(options.name, context.dispatch_on_receive());
  const auto t_spin = std::chrono::steady_clock::now();
  context.spin();
  signals.join();
  const auto t_spin_end = std::chrono::steady_clock::now();
  timers.stop();
  // The run is over: the writers that go with the components from here on are not taken
  // out of ros_discovery_info one sample at a time (a fleet container has thousands, and
  // its participant, record and all, leaves with the Context).
  context.hold_ros_graph_announcements(true);
  if (const uint64_t refused = context.refused_participants(); refused > 0)
    std::fprintf(stderr, "%s: DDS Security refused %llu participant(s): none of their samples or requests was taken\n",
                 options.name.c_str(), static_cast<unsigned long long>(refused));
  for (auto& l : loaded) {
    if (l.services && !l.services->summary().empty()) std::fprintf(stderr, "%s\n", l.services->summary().c_str());
    if (l.node->state() == LifecycleState::Finalized) continue;  // shut down through change_state
    if (l.node->state() == LifecycleState::Active) l.component->on_deactivate();
    l.component->on_shutdown();
    l.node->set_state(LifecycleState::Finalized);
  }
  // OMNI_DEBUG_COUNTERS=1: what the middleware did with every published sample
  // (loaned DDS writes, serialisations, intra-process only), for zero-copy checks.
  if (const char* dbg = std::getenv("OMNI_DEBUG_COUNTERS"); dbg != nullptr && std::string(dbg) == "1") {
    std::fprintf(stderr, "%s", debug::format_counters().c_str());
    // Where the wall time goes: entry -> spin (Context + components), spin ->
    // first publish (discovery / matching wait), first -> last publish (the
    // run), last publish -> spin end (acknowledgment waits), spin end -> here.
    const auto ms = [](std::chrono::steady_clock::time_point a, int64_t b_ns) {
      return b_ns == 0 ? -1.0 : (static_cast<double>(b_ns) - static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(a.time_since_epoch()).count())) / 1e6;
    };
    const auto ns_of = [](std::chrono::steady_clock::time_point t) {
      return static_cast<int64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
    };
    const int64_t first = debug::first_publish_steady_ns(), last = debug::last_publish_steady_ns();
    std::fprintf(stderr,
                 "omni-timing %s setup_ms=%.1f wait_first_publish_ms=%.1f run_ms=%.1f after_last_publish_ms=%.1f "
                 "shutdown_ms=%.1f entry_steady_ms=%.3f first_publish_steady_ms=%.3f\n",
                 options.name.c_str(), ms(t_entry, ns_of(t_spin)), ms(t_spin, first), first ? (last - first) / 1e6 : -1.0,
                 ms(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(last)), ns_of(t_spin_end)),
                 ms(t_spin_end, ns_of(std::chrono::steady_clock::now())),
                 // CLOCK_MONOTONIC, the same in every process: a launcher can line its processes up.
                 ns_of(t_entry) / 1e6, first / 1e6);
  }
  const int sig = signals.signal.load();
  // Every component has shut down and written what it owes: what is left is deleting the
  // DDS entities and the participant, which Fast DDS 2.9.1 can deadlock in (docs/design.md,
  // "Known Fast DDS 2.9.1 issues"). A teardown that hangs ends the process with its code.
  guard_teardown(options.name, sig != 0 ? 128 + sig : 0);
  if (sig != 0) {
    std::fprintf(stderr, "%s: stopped by %s after %zu of %zu components finished\n", options.name.c_str(),
                 sig == SIGINT ? "SIGINT" : "SIGTERM", finished, loaded.size());
    return 128 + sig;
  }
  return 0;
}

}  // namespace omni::core
