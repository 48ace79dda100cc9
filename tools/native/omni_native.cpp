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
#include <vector>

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

class Graph {
 public:
  Graph(int domain_id, const std::string& profile) {
    ContextOptions o;
    o.domain_id = domain_id;
    o.profile_file = profile;
    o.participant_name = "omni_native";
    o.intra_process = false;
    ctx_ = std::make_unique<Context>(o);
    spinner_ = std::thread([this] { ctx_->spin(); });
  }
  ~Graph() { close(); }
  void close() {
    if (!ctx_) return;
    ctx_->shutdown();
    if (spinner_.joinable()) spinner_.join();
    subs_.clear();
    ctx_.reset();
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

 private:
  std::unique_ptr<Context> ctx_;
  std::thread spinner_;
  std::vector<std::shared_ptr<Sub>> subs_;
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
  py::class_<Graph>(m, "Graph")
      .def(py::init<int, const std::string&>(), py::arg("domain_id") = -1, py::arg("profile") = "")
      .def("subscribe", &Graph::subscribe, py::arg("topic"), py::arg("best_effort") = false)
      .def("wait_for_publishers", &Graph::wait_for_publishers, py::arg("timeout"))
      .def("domain_id", &Graph::domain_id)
      .def("close", &Graph::close);
  m.def("type_for", &type_for, "the ROS type of a topic name");
}
