// A node's parameter and lifecycle services (omni/core/node_services.hpp).
#include "omni/core/node_services.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

namespace omni::core {

namespace {

namespace PT = rcl_interfaces::msg::ParameterType_Constants;
using Kind = params::ParameterSet::Declaration::Kind;
using Declaration = params::ParameterSet::Declaration;

// lifecycle_msgs/msg/State and Transition ids.
enum : uint8_t {
  kUnknown = 0, kUnconfigured = 1, kInactive = 2, kActive = 3, kFinalized = 4,
  kConfiguring = 10, kCleaningUp = 11, kShuttingDown = 12, kActivating = 13, kDeactivating = 14,
  kErrorProcessing = 15,
};

uint8_t type_of(Kind k) {
  switch (k) {
    case Kind::Double: return PT::PARAMETER_DOUBLE;
    case Kind::Int: return PT::PARAMETER_INTEGER;
    case Kind::Bool: return PT::PARAMETER_BOOL;
    case Kind::String: return PT::PARAMETER_STRING;
    case Kind::Doubles: return PT::PARAMETER_DOUBLE_ARRAY;
  }
  return PT::PARAMETER_NOT_SET;
}

const char* type_name(uint8_t t) {
  switch (t) {
    case PT::PARAMETER_NOT_SET: return "not set";
    case PT::PARAMETER_BOOL: return "bool";
    case PT::PARAMETER_INTEGER: return "integer";
    case PT::PARAMETER_DOUBLE: return "double";
    case PT::PARAMETER_STRING: return "string";
    case PT::PARAMETER_BYTE_ARRAY: return "byte_array";
    case PT::PARAMETER_BOOL_ARRAY: return "bool_array";
    case PT::PARAMETER_INTEGER_ARRAY: return "integer_array";
    case PT::PARAMETER_DOUBLE_ARRAY: return "double_array";
    case PT::PARAMETER_STRING_ARRAY: return "string_array";
  }
  return "unknown";
}

double to_number(const YAML::Node& n) {
  try {
    return std::stod(n.Scalar());
  } catch (...) {
    return std::nan("");
  }
}

rcl_interfaces::msg::ParameterValue value_of(const Declaration& d) {
  rcl_interfaces::msg::ParameterValue v;
  v.type(type_of(d.kind));
  switch (d.kind) {
    case Kind::Double: v.double_value(to_number(d.value)); break;
    case Kind::Int: v.integer_value(static_cast<int64_t>(to_number(d.value))); break;
    case Kind::Bool: v.bool_value(d.value.Scalar() == "true"); break;
    case Kind::String: v.string_value(d.value.Scalar()); break;
    case Kind::Doubles:
      for (const auto& e : d.value) v.double_array_value().push_back(to_number(e));
      break;
  }
  return v;
}

// The number exactly (17 significant digits), as the loader reads it back; non-finite values
// as the text YAML has for them, which the loader refuses with its own message.
std::string number_text(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// A ParameterValue as the YAML value a parameter file would hold for a key of kind `k`; ""
// and *why when its type is not the key's (integers are taken for doubles).
bool yaml_of(const rcl_interfaces::msg::ParameterValue& v, Kind k, const std::string& name, uint8_t declared,
             YAML::Node& out, std::string* why, bool* non_finite) {
  const auto wrong = [&] {
    *why = "Wrong parameter type, parameter {" + name + "} is of type {" + type_name(declared) +
           "}, setting it to {" + type_name(v.type()) + "} is not allowed.";
    return false;
  };
  switch (k) {
    case Kind::Double:
      if (v.type() == PT::PARAMETER_DOUBLE) {
        *non_finite = !std::isfinite(v.double_value());
        out = YAML::Node(number_text(v.double_value()));
      } else if (v.type() == PT::PARAMETER_INTEGER) {
        out = YAML::Node(std::to_string(v.integer_value()));
      } else {
        return wrong();
      }
      return true;
    case Kind::Int:
      if (v.type() != PT::PARAMETER_INTEGER) return wrong();
      out = YAML::Node(std::to_string(v.integer_value()));
      return true;
    case Kind::Bool:
      if (v.type() != PT::PARAMETER_BOOL) return wrong();
      out = YAML::Node(v.bool_value() ? "true" : "false");
      return true;
    case Kind::String:
      if (v.type() != PT::PARAMETER_STRING) return wrong();
      out = YAML::Node(v.string_value());
      return true;
    case Kind::Doubles: {
      out = YAML::Node(YAML::NodeType::Sequence);
      if (v.type() == PT::PARAMETER_DOUBLE_ARRAY) {
        for (double x : v.double_array_value()) {
          *non_finite = *non_finite || !std::isfinite(x);
          out.push_back(number_text(x));
        }
      } else if (v.type() == PT::PARAMETER_INTEGER_ARRAY) {
        for (int64_t x : v.integer_array_value()) out.push_back(std::to_string(x));
      } else {
        return wrong();
      }
      return true;
    }
  }
  return wrong();
}

std::string description_text(const Declaration& d, bool runtime) {
  std::string what;
  switch (d.kind) {
    case Kind::Double: what = "a number in " + d.range.describe(); break;
    case Kind::Int: what = "an integer in " + d.range.describe(); break;
    case Kind::Bool: what = "true or false"; break;
    case Kind::String: {
      what = "a string";
      if (!d.allowed.empty()) {
        what += ", one of ";
        for (size_t i = 0; i < d.allowed.size(); ++i) what += (i ? "|" : "") + d.allowed[i];
      }
      break;
    }
    case Kind::Doubles:
      what = (d.size < 0 ? std::string("a list of numbers") : "a list of " + std::to_string(d.size) + " numbers") +
             ", each in " + d.range.describe();
      break;
  }
  return what + (runtime ? "; changeable at run time, takes effect at the next control period"
                         : "; read-only: read at configure time");
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const char* lifecycle_state_label(uint8_t id) {
  switch (id) {
    case kUnknown: return "unknown";
    case kUnconfigured: return "unconfigured";
    case kInactive: return "inactive";
    case kActive: return "active";
    case kFinalized: return "finalized";
    case kConfiguring: return "configuring";
    case kCleaningUp: return "cleaningup";
    case kShuttingDown: return "shuttingdown";
    case kActivating: return "activating";
    case kDeactivating: return "deactivating";
    case kErrorProcessing: return "errorprocessing";
  }
  return "unknown";
}

const char* lifecycle_transition_label(uint8_t id) {
  switch (id) {
    case 1: return "configure";
    case 2: return "cleanup";
    case 3: return "activate";
    case 4: return "deactivate";
    case 5: case 6: case 7: return "shutdown";
  }
  switch (id % 10) {
    case 0: return "transition_success";
    case 1: return "transition_failure";
    case 2: return "transition_error";
  }
  return "";
}

const std::vector<LifecycleTransition>& lifecycle_transition_graph() {
  // rcl_lifecycle's default state machine, in its registration order.
  static const std::vector<LifecycleTransition> g = {
      {1, kUnconfigured, kConfiguring},  {10, kConfiguring, kInactive},      {11, kConfiguring, kUnconfigured},
      {12, kConfiguring, kErrorProcessing}, {2, kInactive, kCleaningUp},    {20, kCleaningUp, kUnconfigured},
      {21, kCleaningUp, kInactive},      {22, kCleaningUp, kErrorProcessing}, {3, kInactive, kActivating},
      {30, kActivating, kActive},        {31, kActivating, kInactive},     {32, kActivating, kErrorProcessing},
      {4, kActive, kDeactivating},       {40, kDeactivating, kInactive},   {41, kDeactivating, kActive},
      {42, kDeactivating, kErrorProcessing}, {5, kUnconfigured, kShuttingDown}, {6, kInactive, kShuttingDown},
      {7, kActive, kShuttingDown},       {50, kShuttingDown, kFinalized},  {51, kShuttingDown, kFinalized},
      {52, kShuttingDown, kErrorProcessing}, {60, kErrorProcessing, kUnconfigured}, {61, kErrorProcessing, kFinalized},
      {62, kErrorProcessing, kFinalized},
  };
  return g;
}

struct NodeServices::Impl {
  Node& node;
  NodeServicesHooks hooks;
  std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> events;
  std::shared_ptr<Publisher<lifecycle_msgs::msg::TransitionEvent>> transition_events;
  std::shared_ptr<Service<srv::DescribeParameters>> describe;
  std::shared_ptr<Service<srv::GetParameters>> get;
  std::shared_ptr<Service<srv::GetParameterTypes>> get_types;
  std::shared_ptr<Service<srv::ListParameters>> list;
  std::shared_ptr<Service<srv::SetParameters>> set;
  std::shared_ptr<Service<srv::SetParametersAtomically>> set_atomically;
  std::shared_ptr<Service<srv::ChangeState>> change_state;
  std::shared_ptr<Service<srv::GetState>> get_state;
  std::shared_ptr<Service<srv::GetAvailableStates>> available_states;
  std::shared_ptr<Service<srv::GetAvailableTransitions>> available_transitions, transition_graph;
  std::atomic<uint64_t> bad{0}, refused{0};

  Impl(Node& n, NodeServicesHooks h, std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> e)
      : node(n), hooks(std::move(h)), events(std::move(e)) {}

  std::string name(const char* service) const { return node.fully_qualified_name() + "/" + service; }

  template <class S, class F>
  std::shared_ptr<Service<S>> serve(const char* service, F&& handler) {
    auto s = node.context().create_service<S>(name(service), std::forward<F>(handler), services_qos());
    node.context().add_ros_node_endpoint(node.ns(), node.name(), s->request_reader_gid(), /*is_writer=*/false);
    node.context().add_ros_node_endpoint(node.ns(), node.name(), s->reply_writer_gid(), /*is_writer=*/true);
    return s;
  }

  // One parameter onto `next` (validated with everything else set in it by the caller).
  // Returns "" or the reason it is refused.
  std::string stage(params::ParameterSet& next, const rcl_interfaces::msg::Parameter& p) {
    const auto& decl = next.declarations();
    const auto it = decl.find(p.name());
    if (it == decl.end()) {
      ++bad;
      return "parameter '" + p.name() + "' is not declared by " + node.fully_qualified_name();
    }
    YAML::Node value;
    std::string why;
    bool non_finite = false;
    if (!yaml_of(p.value(), it->second.kind, p.name(), type_of(it->second.kind), value, &why, &non_finite)) {
      ++bad;
      return why;
    }
    if (!node.runtime_parameter(p.name()))
      return "parameter '" + p.name() + "' is read-only: " + node.fully_qualified_name() +
             " reads it at configure time only (changeable at run time: " +
             (node.runtime_parameters().empty() ? std::string("none") : join(node.runtime_parameters())) + ")";
    if (non_finite) ++bad;  // the validator gives the loader's reason
    next.set(p.name(), value, "parameter service");
    return "";
  }

  // The component's validator over the staged set: "" or the loader's text.
  std::string validate(params::ParameterSet& next) {
    try {
      if (hooks.validate) hooks.validate(next);
      return "";
    } catch (const std::exception& e) {
      return e.what();
    }
  }

  void on_set(const srv::SetParameters::Request& rq, srv::SetParameters::Response& rs) {
    for (const auto& p : rq.parameters()) {
      rcl_interfaces::msg::SetParametersResult r;
      params::ParameterSet next = node.next_parameters();
      std::string why = stage(next, p);
      if (why.empty()) why = validate(next);
      r.successful(why.empty());
      r.reason(why);
      if (why.empty()) {
        node.queue_parameter_change(std::move(next), {p.name()}, "parameter service");
      } else {
        ++refused;
        std::fprintf(stderr, "%s: set_parameters %s refused: %s\n", node.fully_qualified_name().c_str(),
                     p.name().c_str(), why.c_str());
      }
      rs.results().push_back(r);
    }
  }

  void on_set_atomically(const srv::SetParametersAtomically::Request& rq, srv::SetParametersAtomically::Response& rs) {
    params::ParameterSet next = node.next_parameters();
    std::string why;
    std::vector<std::string> keys;
    for (const auto& p : rq.parameters()) {
      why = stage(next, p);
      if (!why.empty()) break;
      keys.push_back(p.name());
    }
    if (why.empty()) why = validate(next);
    rs.result().successful(why.empty());
    rs.result().reason(why);
    if (why.empty() && !keys.empty()) {
      node.queue_parameter_change(std::move(next), keys, "parameter service, atomically");
    } else if (!why.empty()) {
      ++refused;
      std::fprintf(stderr, "%s: set_parameters_atomically refused (nothing changed): %s\n",
                   node.fully_qualified_name().c_str(), why.c_str());
    }
  }

  void on_get(const srv::GetParameters::Request& rq, srv::GetParameters::Response& rs) {
    const auto& decl = node.next_parameters().declarations();
    for (const auto& n : rq.names()) {
      const auto it = decl.find(n);
      if (it == decl.end()) {  // rclcpp: an undeclared name makes the whole reply empty
        ++bad;
        rs.values().clear();
        return;
      }
      rs.values().push_back(value_of(it->second));
    }
  }

  void on_get_types(const srv::GetParameterTypes::Request& rq, srv::GetParameterTypes::Response& rs) {
    const auto& decl = node.next_parameters().declarations();
    for (const auto& n : rq.names()) {
      const auto it = decl.find(n);
      if (it == decl.end()) ++bad;
      rs.types().push_back(it == decl.end() ? PT::PARAMETER_NOT_SET : type_of(it->second.kind));
    }
  }

  void on_describe(const srv::DescribeParameters::Request& rq, srv::DescribeParameters::Response& rs) {
    const auto& decl = node.next_parameters().declarations();
    for (const auto& n : rq.names()) {
      const auto it = decl.find(n);
      if (it == decl.end()) {  // rclcpp: ParameterNotDeclaredException, an empty reply
        ++bad;
        rs.descriptors().clear();
        return;
      }
      const Declaration& d = it->second;
      rcl_interfaces::msg::ParameterDescriptor pd;
      const bool runtime = node.runtime_parameter(n);
      pd.name(n);
      pd.type(type_of(d.kind));
      pd.description(description_text(d, runtime));
      pd.read_only(!runtime);
      pd.dynamic_typing(false);
      const bool bounded = d.range.min > -1e308 || d.range.max < 1e308;
      if (bounded && (d.kind == Kind::Double || d.kind == Kind::Doubles)) {
        rcl_interfaces::msg::FloatingPointRange r;
        r.from_value(d.range.min);
        r.to_value(d.range.max);
        r.step(0.0);
        pd.floating_point_range().push_back(r);
      } else if (bounded && d.kind == Kind::Int) {
        rcl_interfaces::msg::IntegerRange r;
        r.from_value(static_cast<int64_t>(std::max(d.range.min, -9.2e18)));
        r.to_value(static_cast<int64_t>(std::min(d.range.max, 9.2e18)));
        r.step(1);
        pd.integer_range().push_back(r);
      }
      // ROS ranges are inclusive: an open end is stated here, as the loader states it.
      if (bounded) pd.additional_constraints("range " + d.range.describe());
      if (d.kind == Kind::String && !d.allowed.empty()) {
        std::string one_of;
        for (const auto& a : d.allowed) one_of += (one_of.empty() ? "" : "|") + a;
        pd.additional_constraints("one of " + one_of);
      }
      rs.descriptors().push_back(pd);
    }
  }

  // rclcpp's list_parameters: names under the prefixes (all with none) within `depth`
  // levels (0: any), and the prefixes of the names found.
  void on_list(const srv::ListParameters::Request& rq, srv::ListParameters::Response& rs) {
    const uint64_t depth = rq.depth();
    const auto levels = [](const std::string& s) { return static_cast<uint64_t>(std::count(s.begin(), s.end(), '.')); };
    for (const auto& [n, d] : node.next_parameters().declarations()) {
      bool take = rq.prefixes().empty() && (depth == 0 || levels(n) < depth);
      for (const auto& p : rq.prefixes()) {
        if (n == p) take = true;
        else if (n.size() > p.size() + 1 && n.compare(0, p.size(), p) == 0 && n[p.size()] == '.' &&
                 (depth == 0 || levels(n.substr(p.size() + 1)) < depth))
          take = true;
      }
      if (!take) continue;
      rs.result().names().push_back(n);
      const auto dot = n.rfind('.');
      if (dot != std::string::npos) {
        const std::string prefix = n.substr(0, dot);
        auto& prefixes = rs.result().prefixes();
        if (std::find(prefixes.begin(), prefixes.end(), prefix) == prefixes.end()) prefixes.push_back(prefix);
      }
    }
  }

  uint8_t state_id() const { return static_cast<uint8_t>(node.state()); }

  static lifecycle_msgs::msg::State state_msg(uint8_t id) {
    lifecycle_msgs::msg::State s;
    s.id(id);
    s.label(lifecycle_state_label(id));
    return s;
  }
  static lifecycle_msgs::msg::TransitionDescription description(const LifecycleTransition& t) {
    lifecycle_msgs::msg::TransitionDescription d;
    d.transition().id(t.id);
    d.transition().label(lifecycle_transition_label(t.id));
    d.start_state(state_msg(t.start));
    d.goal_state(state_msg(t.goal));
    return d;
  }

  void publish_event(uint8_t id, uint8_t start, uint8_t goal) {
    if (!transition_events) return;
    lifecycle_msgs::msg::TransitionEvent e;
    e.timestamp(static_cast<uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count()));
    e.transition().id(id);
    e.transition().label(lifecycle_transition_label(id));
    e.start_state(state_msg(start));
    e.goal_state(state_msg(goal));
    transition_events->publish(e);
  }
  // Both events of a transition: primary -> transition state, transition state -> goal.
  void publish_transition(uint8_t id, uint8_t start, uint8_t goal) {
    for (const auto& t : lifecycle_transition_graph()) {
      if (t.id != id || t.start != start) continue;
      publish_event(id, start, t.goal);
      for (const auto& u : lifecycle_transition_graph())
        if (u.start == t.goal && u.goal == goal && u.id % 10 == 0) {
          publish_event(u.id, t.goal, goal);
          return;
        }
      return;
    }
  }

  void on_change_state(const srv::ChangeState::Request& rq, srv::ChangeState::Response& rs) {
    const uint8_t from = state_id();
    uint8_t id = rq.transition().id();
    // rclcpp_lifecycle: a label takes precedence over the id.
    const LifecycleTransition* t = nullptr;
    for (const auto& c : lifecycle_transition_graph()) {
      if (c.start != from || c.id >= 10) continue;
      if (rq.transition().label().empty() ? c.id == id : rq.transition().label() == lifecycle_transition_label(c.id)) t = &c;
    }
    std::string error;
    if (t == nullptr) {
      error = std::string("transition ") + std::to_string(id) +
              (rq.transition().label().empty() ? "" : " '" + rq.transition().label() + "'") + " is not available from " +
              lifecycle_state_label(from);
    } else {
      id = t->id;
      if (hooks.transition && hooks.transition(id, &error)) {
        publish_transition(id, from, state_id());
        std::fprintf(stderr, "%s: lifecycle %s: now %s\n", node.fully_qualified_name().c_str(),
                     lifecycle_transition_label(id), lifecycle_state_label(state_id()));
        rs.success(true);
        return;
      }
    }
    std::fprintf(stderr, "%s: lifecycle transition refused: %s\n", node.fully_qualified_name().c_str(), error.c_str());
    rs.success(false);
  }
};

NodeServices::NodeServices(Node& node, NodeServicesHooks hooks,
                           std::shared_ptr<Publisher<rcl_interfaces::msg::ParameterEvent>> events)
    : impl_(std::make_unique<Impl>(node, std::move(hooks), std::move(events))) {
  Impl& m = *impl_;
  using namespace std::placeholders;
  m.describe = m.serve<srv::DescribeParameters>("describe_parameters", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_describe(rq, rs); });
  m.get = m.serve<srv::GetParameters>("get_parameters", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_get(rq, rs); });
  m.get_types = m.serve<srv::GetParameterTypes>("get_parameter_types", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_get_types(rq, rs); });
  m.list = m.serve<srv::ListParameters>("list_parameters", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_list(rq, rs); });
  m.set = m.serve<srv::SetParameters>("set_parameters", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_set(rq, rs); });
  m.set_atomically = m.serve<srv::SetParametersAtomically>(
      "set_parameters_atomically", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_set_atomically(rq, rs); });
  m.change_state = m.serve<srv::ChangeState>("change_state", [&m](const auto& rq, auto& rs, const RequestId&) { m.on_change_state(rq, rs); });
  m.get_state = m.serve<srv::GetState>("get_state", [&m](const auto&, auto& rs, const RequestId&) {
    rs.current_state(Impl::state_msg(m.state_id()));
  });
  m.available_states = m.serve<srv::GetAvailableStates>("get_available_states", [](const auto&, auto& rs, const RequestId&) {
    for (uint8_t id : {kUnknown, kUnconfigured, kInactive, kActive, kFinalized, kConfiguring, kCleaningUp,
                       kShuttingDown, kActivating, kDeactivating, kErrorProcessing})
      rs.available_states().push_back(Impl::state_msg(id));
  });
  m.available_transitions = m.serve<srv::GetAvailableTransitions>(
      "get_available_transitions", [&m](const auto&, auto& rs, const RequestId&) {
        for (const auto& t : lifecycle_transition_graph())
          if (t.start == m.state_id()) rs.available_transitions().push_back(Impl::description(t));
      });
  m.transition_graph = m.serve<srv::GetAvailableTransitions>(
      "get_transition_graph", [](const auto&, auto& rs, const RequestId&) {
        for (const auto& t : lifecycle_transition_graph()) rs.available_transitions().push_back(Impl::description(t));
      });
  QosProfile event_qos = control_path_qos();
  event_qos.payloads_on_demand = true;
  m.transition_events = node.context().create_publisher<lifecycle_msgs::msg::TransitionEvent>(
      dds_topic_name(node.ns(), node.name() + "/transition_event"), event_qos);
  node.context().add_ros_node_publisher(node.ns(), node.name(), *m.transition_events);
  if (m.events) node.context().add_ros_node_publisher(node.ns(), node.name(), *m.events);
  node.set_on_parameters_changed([&m](const std::vector<std::string>& keys) {
    if (!m.events) return;
    rcl_interfaces::msg::ParameterEvent e;
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    e.stamp().sec(static_cast<int32_t>(ns / 1000000000));
    e.stamp().nanosec(static_cast<uint32_t>(ns % 1000000000));
    e.node(m.node.fully_qualified_name());
    const auto& decl = m.node.params().declarations();
    std::set<std::string> seen;
    for (const auto& k : keys) {
      if (!seen.insert(k).second) continue;
      const auto it = decl.find(k);
      if (it == decl.end()) continue;
      rcl_interfaces::msg::Parameter p;
      p.name(k);
      p.value(value_of(it->second));
      e.changed_parameters().push_back(p);
    }
    m.events->publish(e);
  });
}

NodeServices::~NodeServices() { impl_->node.set_on_parameters_changed(nullptr); }

params::ParameterSet NodeServices::check_scripted(const params::ParameterSet& base, const std::string& key,
                                                  const std::string& value_text, const std::string& origin) const {
  params::ParameterSet next = base;
  const auto& decl = next.declarations();
  if (decl.find(key) == decl.end())
    throw params::ConfigError(origin, impl_->node.name() + "." + key,
                              "parameter '" + key + "' is not declared by " + impl_->node.fully_qualified_name());
  if (!impl_->node.runtime_parameter(key))
    throw params::ConfigError(origin, impl_->node.name() + "." + key,
                              "read-only: read at configure time only (changeable at run time: " +
                                  (impl_->node.runtime_parameters().empty() ? std::string("none")
                                                                            : join(impl_->node.runtime_parameters())) +
                                  ")");
  next.set(key, YAML::Load(value_text), origin);
  if (impl_->hooks.validate) impl_->hooks.validate(next);  // throws the loader's ConfigError
  return next;
}

void NodeServices::publish_transition(uint8_t id, uint8_t start, uint8_t goal) { impl_->publish_transition(id, start, goal); }
uint64_t NodeServices::bad_requests() const { return impl_->bad.load(); }
uint64_t NodeServices::refused() const { return impl_->refused.load(); }
std::string NodeServices::summary() const {
  if (impl_->refused == 0 && impl_->bad == 0) return "";
  return impl_->node.fully_qualified_name() + ": parameter services: " + std::to_string(impl_->refused.load()) +
         " set(s) refused, " + std::to_string(impl_->bad.load()) + " bad request(s) (unknown name, wrong type, non-finite)";
}

}  // namespace omni::core
