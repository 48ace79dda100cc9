// omni_native: the Python tools' fallback backend when rclpy is not importable.
// pybind11 over the project's own middleware (omni::core::Context), so a
// Python process joins the DDS graph as one more participant, with the same
// wire types, topic names and QoS as the components.
//
//   import omni_native
//   g = omni_native.Graph()                       # domain: ROS_DOMAIN_ID; profile: OMNI_FASTDDS_PROFILE
//   s = g.subscribe("/omni/controller_status")    # ROS name -> rt/omni/controller_status
//   g.wait_for_publishers(10.0)                   # every subscription matched
//   g.subscribe("/clock")                         # last: the lockstep plant waits for clock readers
//   for msg in s.take(): ...                      # dicts, one per sample, in arrival order
//
// Any topic of the domain, whatever its type (omni-echo, omni-topic):
//   g.endpoints()                                 # DDS discovery: topic, type, QoS of each endpoint
//   r = g.subscribe_raw("rt/tf", "tf2_msgs/msg/TFMessage")
//   r.wait(1.0); r.take()                         # [(cdr bytes, source stamp ns), ...]
//   omni_native.idl_texts()                       # {"tf2_msgs/msg/TFMessage": IDL text, ...}
//
// DDS callbacks run on the Context's executor thread (started here) and only
// append C++ structs to a locked queue; take() converts to Python with the GIL
// held, so no callback ever needs the GIL.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <limits>
#include <vector>

#include <condition_variable>
#include <cstdio>
#include <map>

#include "omni/core/interfaces.hpp"
#include "omni/core/service.hpp"
#include "omni/core/transport.hpp"

namespace py = pybind11;
using namespace omni::core;

namespace {

py::list list3(const std::array<double, 3>& a) { return py::cast(std::vector<double>(a.begin(), a.end())); }
double seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }
py::dict header(const builtin_interfaces::msg::Time& t, uint64_t seq) {
  py::dict d;
  d["stamp"] = seconds(t);
  d["seq"] = seq;
  return d;
}

py::dict to_py(const omni_msgs::msg::Reference& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["t"] = m.t();
  d["q"] = list3(m.q());
  d["q_dot"] = list3(m.q_dot());
  d["q_ddot"] = list3(m.q_ddot());
  return d;
}
py::dict to_py(const omni_msgs::msg::MeasuredPose& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["q"] = list3(m.q());
  return d;
}
py::dict to_py(const omni_msgs::msg::StateEstimate& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["q"] = list3(m.q());
  d["q_dot"] = list3(m.q_dot());
  return d;
}
py::dict to_py(const omni_msgs::msg::WheelCommand& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["torque"] = list3(m.torque());
  d["wheel_speed_rpm"] = list3(m.wheel_speed_rpm());
  d["mode"] = m.mode();
  return d;
}
py::dict to_py(const omni_msgs::msg::ControllerStatus& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["t"] = m.t();
  d["q_err"] = list3(m.q_err());
  d["q_err_dot"] = list3(m.q_err_dot());
  d["s"] = list3(m.s());
  d["d_hat"] = list3(m.d_hat());
  d["weight_norm"] = list3(m.weight_norm());
  d["mode"] = m.mode();
  d["fault"] = m.fault();
  d["deadline_misses"] = m.deadline_misses();
  d["dropped_samples"] = m.dropped_samples();
  d["hardware_fault"] = m.hardware_fault();
  d["hardware_errors"] = m.hardware_errors();
  return d;
}
py::dict to_py(const omni_msgs::msg::GroundTruth& m) {
  py::dict d = header(m.stamp(), m.seq());
  d["q"] = list3(m.q());
  d["q_dot"] = list3(m.q_dot());
  d["disturbance"] = list3(m.disturbance());
  return d;
}
py::dict to_py(const rosgraph_msgs::msg::Clock& m) {
  py::dict d;
  d["clock"] = seconds(m.clock());
  return d;
}

using Sample = std::variant<omni_msgs::msg::Reference, omni_msgs::msg::MeasuredPose, omni_msgs::msg::StateEstimate,
                            omni_msgs::msg::WheelCommand, omni_msgs::msg::ControllerStatus,
                            omni_msgs::msg::GroundTruth, rosgraph_msgs::msg::Clock>;

// The type of a topic, from its last name token (the contract of DESIGN.md).
std::string type_for(const std::string& ros_name) {
  const std::string leaf = ros_name.substr(ros_name.find_last_of('/') + 1);
  if (leaf == "reference") return "omni_msgs/msg/Reference";
  if (leaf == "measured_pose") return "omni_msgs/msg/MeasuredPose";
  if (leaf == "state_estimate") return "omni_msgs/msg/StateEstimate";
  if (leaf == "wheel_command") return "omni_msgs/msg/WheelCommand";
  if (leaf == "controller_status") return "omni_msgs/msg/ControllerStatus";
  if (leaf == "ground_truth") return "omni_msgs/msg/GroundTruth";
  if (leaf == "clock") return "rosgraph_msgs/msg/Clock";
  throw std::invalid_argument("omni_native: no known type for topic '" + ros_name +
                              "' (reference, measured_pose, state_estimate, wheel_command, controller_status, "
                              "ground_truth, clock)");
}

class Sub {
 public:
  Sub(std::string topic, std::string type) : topic_(std::move(topic)), type_(std::move(type)) {}
  void push(Sample s) {
    std::lock_guard<std::mutex> lk(m_);
    q_.push_back(std::move(s));
    ++received_;
  }
  py::list take() {
    std::deque<Sample> out;
    {
      std::lock_guard<std::mutex> lk(m_);
      out.swap(q_);
    }
    py::list l;
    for (auto& s : out) l.append(std::visit([](const auto& m) { return to_py(m); }, s));
    return l;
  }
  uint64_t received() const {
    std::lock_guard<std::mutex> lk(m_);
    return received_;
  }
  std::function<size_t()> matched;
  const std::string topic_, type_;
  std::shared_ptr<void> keep;  // the Subscription<T>

 private:
  mutable std::mutex m_;
  std::deque<Sample> q_;
  uint64_t received_ = 0;
};

// A raw (CDR) subscription: samples exactly as on the wire, for decoding in Python. The
// callback runs on a Fast DDS listener thread and only queues the bytes.
class RawSub {
 public:
  RawSub(std::string topic, std::string type) : topic_(std::move(topic)), type_(std::move(type)) {}
  void push(const std::vector<uint8_t>& cdr, const MessageInfo& info) {
    {
      std::lock_guard<std::mutex> lk(m_);
      q_.emplace_back(cdr, info.source_timestamp_ns);
      ++received_;
    }
    cv_.notify_all();
  }
  // True when a sample is waiting (returns at once if one is), false after `timeout_s`.
  bool wait(double timeout_s) {
    py::gil_scoped_release nogil;
    std::unique_lock<std::mutex> lk(m_);
    return cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [this] { return !q_.empty() || closed_; }) &&
           !q_.empty();
  }
  py::list take() {
    std::deque<std::pair<std::vector<uint8_t>, int64_t>> out;
    {
      std::lock_guard<std::mutex> lk(m_);
      out.swap(q_);
    }
    py::list l;
    for (auto& [bytes, stamp] : out)
      l.append(py::make_tuple(py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size()), stamp));
    return l;
  }
  void close() {
    {
      std::lock_guard<std::mutex> lk(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  uint64_t received() const {
    std::lock_guard<std::mutex> lk(m_);
    return received_;
  }
  std::shared_ptr<RawSubscription> sub;
  const std::string topic_, type_;

 private:
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::pair<std::vector<uint8_t>, int64_t>> q_;
  uint64_t received_ = 0;
  bool closed_ = false;
};

std::string hex(const Gid& g) {
  std::string s;
  char b[3];
  for (size_t i = 0; i < g.size(); ++i) {
    std::snprintf(b, sizeof b, "%02x", g[i]);
    s += b;
    if (i == 3 || i == 7 || i == 11) s += '.';
  }
  return s;
}

double seconds_or_inf(std::chrono::nanoseconds d) {
  return d.count() == 0 ? std::numeric_limits<double>::infinity() : 1e-9 * static_cast<double>(d.count());
}

// The ROS 2 parameter and lifecycle services of one node (omni/core/node_services.hpp), as
// omni-param and omni-lifecycle call them. Values are Python bool, int, float, str or lists.
namespace PT = rcl_interfaces::msg::ParameterType_Constants;
py::object value_to_py(const rcl_interfaces::msg::ParameterValue& v) {
  switch (v.type()) {
    case PT::PARAMETER_BOOL: return py::bool_(v.bool_value());
    case PT::PARAMETER_INTEGER: return py::int_(v.integer_value());
    case PT::PARAMETER_DOUBLE: return py::float_(v.double_value());
    case PT::PARAMETER_STRING: return py::str(v.string_value());
    case PT::PARAMETER_BYTE_ARRAY: return py::cast(v.byte_array_value());
    case PT::PARAMETER_BOOL_ARRAY: return py::cast(v.bool_array_value());
    case PT::PARAMETER_INTEGER_ARRAY: return py::cast(v.integer_array_value());
    case PT::PARAMETER_DOUBLE_ARRAY: return py::cast(v.double_array_value());
    case PT::PARAMETER_STRING_ARRAY: return py::cast(v.string_array_value());
  }
  return py::none();
}
rcl_interfaces::msg::ParameterValue value_from_py(const py::handle& o) {
  rcl_interfaces::msg::ParameterValue v;
  if (py::isinstance<py::bool_>(o)) {
    v.type(PT::PARAMETER_BOOL);
    v.bool_value(o.cast<bool>());
  } else if (py::isinstance<py::int_>(o)) {
    v.type(PT::PARAMETER_INTEGER);
    v.integer_value(o.cast<int64_t>());
  } else if (py::isinstance<py::float_>(o)) {
    v.type(PT::PARAMETER_DOUBLE);
    v.double_value(o.cast<double>());
  } else if (py::isinstance<py::str>(o)) {
    v.type(PT::PARAMETER_STRING);
    v.string_value(o.cast<std::string>());
  } else if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
    bool all_int = true;
    for (auto e : o) all_int = all_int && py::isinstance<py::int_>(e) && !py::isinstance<py::bool_>(e);
    if (all_int) {
      v.type(PT::PARAMETER_INTEGER_ARRAY);
      for (auto e : o) v.integer_array_value().push_back(e.cast<int64_t>());
    } else {
      v.type(PT::PARAMETER_DOUBLE_ARRAY);
      for (auto e : o) v.double_array_value().push_back(e.cast<double>());
    }
  } else {
    throw std::invalid_argument("omni_native: a parameter value is a bool, int, float, str or a list of numbers");
  }
  return v;
}

class NodeClient {
 public:
  NodeClient(Context& ctx, const std::string& node, double timeout)
      : node_(node), timeout_(std::chrono::milliseconds(static_cast<long>(timeout * 1000))) {
    const QosProfile q = services_qos();
    describe_ = ctx.create_client<srv::DescribeParameters>(node + "/describe_parameters", q);
    get_ = ctx.create_client<srv::GetParameters>(node + "/get_parameters", q);
    list_ = ctx.create_client<srv::ListParameters>(node + "/list_parameters", q);
    set_ = ctx.create_client<srv::SetParameters>(node + "/set_parameters", q);
    atomic_ = ctx.create_client<srv::SetParametersAtomically>(node + "/set_parameters_atomically", q);
    get_state_ = ctx.create_client<srv::GetState>(node + "/get_state", q);
    change_state_ = ctx.create_client<srv::ChangeState>(node + "/change_state", q);
    transitions_ = ctx.create_client<srv::GetAvailableTransitions>(node + "/get_available_transitions", q);
  }
  template <class C, class Rq, class Rs>
  void call(C& client, const Rq& rq, Rs& rs) {
    py::gil_scoped_release unlocked;
    if (!client->wait_for_service(timeout_)) throw std::runtime_error(client->name() + ": no such service (is the node running?)");
    if (!client->call(rq, rs, timeout_)) throw std::runtime_error(client->name() + ": no reply");
  }
  std::vector<std::string> list() {
    srv::ListParameters::Request rq;
    srv::ListParameters::Response rs;
    call(list_, rq, rs);
    return rs.result().names();
  }
  py::list get(const std::vector<std::string>& names) {
    srv::GetParameters::Request rq;
    rq.names(names);
    srv::GetParameters::Response rs;
    call(get_, rq, rs);
    if (rs.values().size() != names.size()) throw std::runtime_error(node_ + ": a parameter of " + py::str(py::cast(names)).cast<std::string>() + " is not declared");
    py::list out;
    for (const auto& v : rs.values()) out.append(value_to_py(v));
    return out;
  }
  py::list describe(const std::vector<std::string>& names) {
    srv::DescribeParameters::Request rq;
    rq.names(names);
    srv::DescribeParameters::Response rs;
    call(describe_, rq, rs);
    if (rs.descriptors().size() != names.size()) throw std::runtime_error(node_ + ": a parameter is not declared");
    py::list out;
    for (const auto& d : rs.descriptors()) {
      py::dict x;
      x["name"] = d.name();
      x["type"] = d.type();
      x["description"] = d.description();
      x["additional_constraints"] = d.additional_constraints();
      x["read_only"] = d.read_only();
      if (!d.floating_point_range().empty())
        x["range"] = py::make_tuple(d.floating_point_range()[0].from_value(), d.floating_point_range()[0].to_value());
      if (!d.integer_range().empty())
        x["range"] = py::make_tuple(d.integer_range()[0].from_value(), d.integer_range()[0].to_value());
      out.append(x);
    }
    return out;
  }
  std::pair<bool, std::string> set(const std::string& name, const py::object& value) {
    srv::SetParameters::Request rq;
    rcl_interfaces::msg::Parameter p;
    p.name(name);
    p.value(value_from_py(value));
    rq.parameters().push_back(p);
    srv::SetParameters::Response rs;
    call(set_, rq, rs);
    if (rs.results().size() != 1) throw std::runtime_error(node_ + ": set_parameters answered " + std::to_string(rs.results().size()) + " results");
    return {rs.results()[0].successful(), rs.results()[0].reason()};
  }
  std::pair<bool, std::string> set_atomically(const py::dict& values) {
    srv::SetParametersAtomically::Request rq;
    for (auto [k, v] : values) {
      rcl_interfaces::msg::Parameter p;
      p.name(k.cast<std::string>());
      p.value(value_from_py(py::reinterpret_borrow<py::object>(v)));
      rq.parameters().push_back(p);
    }
    srv::SetParametersAtomically::Response rs;
    call(atomic_, rq, rs);
    return {rs.result().successful(), rs.result().reason()};
  }
  std::pair<int, std::string> state() {
    srv::GetState::Request rq;
    srv::GetState::Response rs;
    call(get_state_, rq, rs);
    return {rs.current_state().id(), rs.current_state().label()};
  }
  std::vector<std::tuple<int, std::string, std::string>> transitions() {
    srv::GetAvailableTransitions::Request rq;
    srv::GetAvailableTransitions::Response rs;
    call(transitions_, rq, rs);
    std::vector<std::tuple<int, std::string, std::string>> out;
    for (const auto& t : rs.available_transitions())
      out.emplace_back(t.transition().id(), t.transition().label(), t.goal_state().label());
    return out;
  }
  bool change_state(const std::string& label, int id) {
    srv::ChangeState::Request rq;
    rq.transition().id(static_cast<uint8_t>(id));
    rq.transition().label(label);
    srv::ChangeState::Response rs;
    call(change_state_, rq, rs);
    return rs.success();
  }

 private:
  std::string node_;
  std::chrono::milliseconds timeout_;
  std::shared_ptr<Client<srv::DescribeParameters>> describe_;
  std::shared_ptr<Client<srv::GetParameters>> get_;
  std::shared_ptr<Client<srv::ListParameters>> list_;
  std::shared_ptr<Client<srv::SetParameters>> set_;
  std::shared_ptr<Client<srv::SetParametersAtomically>> atomic_;
  std::shared_ptr<Client<srv::GetState>> get_state_;
  std::shared_ptr<Client<srv::ChangeState>> change_state_;
  std::shared_ptr<Client<srv::GetAvailableTransitions>> transitions_;
};

class Graph {
 public:
  Graph(int domain_id, const std::string& profile) {
    ContextOptions o;
    o.domain_id = domain_id;
    o.profile_file = profile;
    o.participant_name = "omni_native";
    o.intra_process = false;
    o.observe_graph = true;
    ctx_ = std::make_unique<Context>(o);
    spinner_ = std::thread([this] { ctx_->spin(); });
  }
  ~Graph() { close(); }
  void close() {
    if (!ctx_) return;
    for (auto& r : raw_) {
      r->close();
      r->sub.reset();  // no callback runs after this
    }
    raw_.clear();
    ctx_->shutdown();
    if (spinner_.joinable()) spinner_.join();
    subs_.clear();
    ctx_.reset();
  }

  std::shared_ptr<NodeClient> node(const std::string& name, double timeout) {
    if (!ctx_) throw std::runtime_error("omni_native: Graph is closed");
    if (name.empty() || name[0] != '/') throw std::invalid_argument("omni_native: a node is named in full: /omni/controller");
    return std::make_shared<NodeClient>(*ctx_, name, timeout);
  }

  std::shared_ptr<Sub> subscribe(const std::string& ros_name, bool best_effort) {
    if (!ctx_) throw std::runtime_error("omni_native: Graph is closed");
    const std::string type = type_for(ros_name);
    const std::string dds = dds_topic_name("", ros_name[0] == '/' ? ros_name : "/" + ros_name);
    QosProfile qos = control_path_qos();
    if (best_effort) qos = sensor_qos();
    auto sub = std::make_shared<Sub>(ros_name, type);
    Sub* raw = sub.get();
    auto make = [&](auto tag) {
      using T = decltype(tag);
      auto s = ctx_->create_subscription<T>(dds, [raw](const T& m, const MessageInfo&) { raw->push(m); }, qos);
      raw->matched = [s] { return s->matched_publishers(); };
      raw->keep = s;
    };
    if (type == "omni_msgs/msg/Reference") make(omni_msgs::msg::Reference{});
    else if (type == "omni_msgs/msg/MeasuredPose") make(omni_msgs::msg::MeasuredPose{});
    else if (type == "omni_msgs/msg/StateEstimate") make(omni_msgs::msg::StateEstimate{});
    else if (type == "omni_msgs/msg/WheelCommand") make(omni_msgs::msg::WheelCommand{});
    else if (type == "omni_msgs/msg/ControllerStatus") make(omni_msgs::msg::ControllerStatus{});
    else if (type == "omni_msgs/msg/GroundTruth") make(omni_msgs::msg::GroundTruth{});
    else make(rosgraph_msgs::msg::Clock{});
    subs_.push_back(sub);
    return sub;
  }

  // True when every subscription so far has a publisher (polls; GIL released).
  bool wait_for_publishers(double timeout_s) {
    py::gil_scoped_release nogil;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      bool all = true;
      for (const auto& s : subs_) all = all && s->matched() > 0;
      if (all) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  int domain_id() const { return ctx_ ? ctx_->domain_id() : -1; }

  // Every endpoint of the other participants that discovery reported, as dicts.
  py::list endpoints() const {
    if (!ctx_) throw std::runtime_error("omni_native: Graph is closed");
    std::vector<DiscoveredEndpoint> eps;
    {
      py::gil_scoped_release nogil;
      eps = ctx_->discovered_endpoints();
    }
    py::list l;
    for (const auto& e : eps) {
      py::dict d;
      d["dds_topic"] = e.dds_topic;
      d["dds_type"] = e.dds_type;
      d["is_writer"] = e.is_writer;
      d["gid"] = hex(e.gid);
      d["participant"] = hex(e.participant);
      d["reliability"] = e.qos.reliability == QosProfile::Reliability::Reliable ? "RELIABLE" : "BEST_EFFORT";
      d["durability"] = e.qos.durability == QosProfile::Durability::Volatile ? "VOLATILE" : "TRANSIENT_LOCAL";
      d["deadline"] = seconds_or_inf(e.qos.deadline);
      d["liveliness"] = e.qos.liveliness == QosProfile::Liveliness::Automatic ? "AUTOMATIC" : "MANUAL_BY_TOPIC";
      d["liveliness_lease_duration"] = seconds_or_inf(e.qos.liveliness_lease);
      l.append(d);
    }
    return l;
  }

  // A subscription that hands over each sample's CDR bytes; `ros_type` must be a wire type.
  std::shared_ptr<RawSub> subscribe_raw(const std::string& dds_topic, const std::string& ros_type, bool reliable,
                                        bool transient_local, int depth) {
    if (!ctx_) throw std::runtime_error("omni_native: Graph is closed");
    if (find_wire_type(ros_type) == nullptr)
      throw std::invalid_argument("omni_native: cannot decode type '" + ros_type + "': not one of this build's " +
                                  std::to_string(wire_types().size()) + " wire types");
    QosProfile qos = control_path_qos();
    qos.reliability = reliable ? QosProfile::Reliability::Reliable : QosProfile::Reliability::BestEffort;
    qos.durability = transient_local ? QosProfile::Durability::TransientLocal : QosProfile::Durability::Volatile;
    qos.depth = depth;
    qos.payloads_on_demand = true;  // unbounded types (/diagnostics, /tf) reserve no megabytes
    auto r = std::make_shared<RawSub>(dds_topic, ros_type);
    RawSub* raw = r.get();
    r->sub = ctx_->create_raw_subscription(
        dds_topic, ros_type, [raw](const std::vector<uint8_t>& cdr, const MessageInfo& info) { raw->push(cdr, info); },
        qos);
    raw_.push_back(r);
    return r;
  }

 private:
  std::unique_ptr<Context> ctx_;
  std::thread spinner_;
  std::vector<std::shared_ptr<Sub>> subs_;
  std::vector<std::shared_ptr<RawSub>> raw_;
};

}  // namespace

PYBIND11_MODULE(omni_native, m) {
  m.doc() = "omni-rbf middleware (Fast DDS) for the Python tools when rclpy is not available";
  py::class_<Sub, std::shared_ptr<Sub>>(m, "Subscription")
      .def("take", &Sub::take, "samples received since the last take(), as dicts")
      .def("received", &Sub::received)
      .def("matched_publishers", [](const Sub& s) { return s.matched(); })
      .def_readonly("topic", &Sub::topic_)
      .def_readonly("type", &Sub::type_);
  py::class_<RawSub, std::shared_ptr<RawSub>>(m, "RawSubscription")
      .def("take", &RawSub::take, "[(cdr bytes, source timestamp ns), ...] received since the last take()")
      .def("wait", &RawSub::wait, py::arg("timeout"), "True once a sample waits; False after timeout seconds")
      .def("received", &RawSub::received)
      .def("matched_publishers", [](const RawSub& s) { return s.sub ? s.sub->matched_publishers() : 0; })
      .def_readonly("topic", &RawSub::topic_)
      .def_readonly("type", &RawSub::type_);
  py::class_<NodeClient, std::shared_ptr<NodeClient>>(m, "NodeClient")
      .def("list", &NodeClient::list, "list_parameters: every parameter name")
      .def("get", &NodeClient::get, py::arg("names"), "get_parameters: their values")
      .def("describe", &NodeClient::describe, py::arg("names"), "describe_parameters: dicts")
      .def("set", &NodeClient::set, py::arg("name"), py::arg("value"), "set_parameters: (successful, reason)")
      .def("set_atomically", &NodeClient::set_atomically, py::arg("values"), "(successful, reason)")
      .def("state", &NodeClient::state, "get_state: (id, label)")
      .def("transitions", &NodeClient::transitions, "get_available_transitions: [(id, label, goal label)]")
      .def("change_state", &NodeClient::change_state, py::arg("label"), py::arg("id") = 0,
           "change_state by label (or id): success");
  py::class_<Graph>(m, "Graph")
      .def("node", &Graph::node, py::arg("name"), py::arg("timeout") = 5.0,
           "the parameter and lifecycle services of a node (/omni/controller)")
      .def(py::init<int, const std::string&>(), py::arg("domain_id") = -1, py::arg("profile") = "")
      .def("subscribe", &Graph::subscribe, py::arg("topic"), py::arg("best_effort") = false)
      .def("wait_for_publishers", &Graph::wait_for_publishers, py::arg("timeout"))
      .def("domain_id", &Graph::domain_id)
      .def("endpoints", &Graph::endpoints, "endpoints of other participants, from DDS discovery")
      .def("subscribe_raw", &Graph::subscribe_raw, py::arg("dds_topic"), py::arg("ros_type"),
           py::arg("reliable") = true, py::arg("transient_local") = false, py::arg("depth") = 1000)
      .def("close", &Graph::close);
  m.def("type_for", &type_for, "the ROS type of a topic name");
  m.def("idl_texts", [] { return omni::core::idl_texts(); }, "the IDL of every type of idl/: name -> text");
  m.def("wire_types", [] {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& w : wire_types()) out.emplace_back(w.ros_name, w.dds_name);
    return out;
  }, "(ROS name, DDS name) of every type this build can receive");
}
