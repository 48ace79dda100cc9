// ros_adapter: the robot's state in standard ROS 2 messages, for RViz, Foxglove,
// nav2 tooling and rosbag2 (DESIGN.md: "standard ROS 2 types where ROS 2 has one").
//
//   state_estimate -> nav_msgs/msg/Odometry    on <ns>/odom
//                  -> tf2_msgs/msg/TFMessage    on /tf  (<prefix>odom -> <prefix>base_link)
//   reference      -> nav_msgs/msg/Path         on <ns>/reference_path (the desired path so far)
//
// Frames follow REP 105: the pose is in the odom frame (the paper's inertial
// frame), the twist in the child frame base_link (ROS convention for
// Odometry), so the inertial-frame velocity (x_dot, y_dot) is rotated by -phi.
// Frame names get the namespace as prefix ("/omni" -> "omni/odom") so that
// several robots share one /tf. It only listens: it is not part of the
// lockstep loop and cannot slow the control path down.
#include <cmath>
#include <string>

#include "omni/scenario/scenario.hpp"
#include "omni/core/component.hpp"

namespace omni::components {
namespace {

std::string default_prefix(const std::string& ns) {
  std::string p = ns;
  while (!p.empty() && p.front() == '/') p.erase(p.begin());
  return p.empty() ? std::string() : p + "/";
}

geometry_msgs::msg::Quaternion yaw_quaternion(double phi) {
  geometry_msgs::msg::Quaternion q;
  q.x(0.0);
  q.y(0.0);
  q.z(std::sin(0.5 * phi));
  q.w(std::cos(0.5 * phi));
  return q;
}

struct Frames {
  std::string odom, base;
};

Frames load_frames(const params::ParameterSet& p, const std::string& ns) {
  const std::string prefix = p.get_string("frame_prefix", {}, default_prefix(ns));
  return Frames{prefix + p.get_string("odom_frame", {}, "odom"), prefix + p.get_string("base_frame", {}, "base_link")};
}

// Everything the adapter reads, for on_configure and the validator alike.
struct Config {
  sim::RunParams run;
  Frames frames;
  int path_every = 10;
  int path_max = 10000;
};

Config load_config(const params::ParameterSet& p, const std::string& ns) {
  Config c{scenario::load_run(p), load_frames(p, ns),
           p.get_int("path_every", params::Range::closed(1, 1000000), 10),
           p.get_int("path_max_poses", params::Range::closed(1, 1000000), 10000)};
  p.check_all_used();
  return c;
}

class RosAdapter final : public core::Component {
 public:
  void on_configure(core::Node& node) override {
    node_ = &node;
    const Config c = load_config(node.params(), node.ns());
    run_ = c.run;
    frames_ = c.frames;
    path_every_ = c.path_every;
    path_max_ = c.path_max;

    odom_pub_ = node.create_publisher<nav_msgs::msg::Odometry>("odom");
    tf_pub_ = node.create_publisher<tf2_msgs::msg::TFMessage>("/tf");
    // A Path grows with the run: keep only a few in the writer's history.
    core::QosProfile path_qos = core::control_path_qos();
    path_qos.depth = 10;
    path_pub_ = node.create_publisher<nav_msgs::msg::Path>("reference_path", path_qos);
    path_.header().frame_id(frames_.odom);

    estimate_sub_ = node.create_subscription<omni_msgs::msg::StateEstimate>(
        "state_estimate", [this](const omni_msgs::msg::StateEstimate& m) { on_estimate(m); });
    reference_sub_ = node.create_subscription<omni_msgs::msg::Reference>(
        "reference", [this](const omni_msgs::msg::Reference& m) { on_reference(m); });
  }

 private:
  void on_estimate(const omni_msgs::msg::StateEstimate& m) {
    if (node_->is_finished()) return;
    if (static_cast<long>(m.seq()) <= last_estimate_ && last_estimate_ >= 0) return;  // retransmission
    last_estimate_ = static_cast<long>(m.seq());
    const double x = m.q()[0], y = m.q()[1], phi = m.q()[2];
    const double xd = m.q_dot()[0], yd = m.q_dot()[1], phid = m.q_dot()[2];

    nav_msgs::msg::Odometry odom;
    odom.header().stamp(m.stamp());
    odom.header().frame_id(frames_.odom);
    odom.child_frame_id(frames_.base);
    odom.pose().pose().position().x(x);
    odom.pose().pose().position().y(y);
    odom.pose().pose().position().z(0.0);
    odom.pose().pose().orientation(yaw_quaternion(phi));
    // Twist in base_link: R(phi)^T (x_dot, y_dot).
    const double c = std::cos(phi), s = std::sin(phi);
    odom.twist().twist().linear().x(c * xd + s * yd);
    odom.twist().twist().linear().y(-s * xd + c * yd);
    odom.twist().twist().linear().z(0.0);
    odom.twist().twist().angular().z(phid);
    odom_pub_->publish(odom);

    geometry_msgs::msg::TransformStamped tf;
    tf.header(odom.header());
    tf.child_frame_id(frames_.base);
    tf.transform().translation().x(x);
    tf.transform().translation().y(y);
    tf.transform().rotation(odom.pose().pose().orientation());
    tf2_msgs::msg::TFMessage tfm;
    tfm.transforms().push_back(tf);
    tf_pub_->publish(tfm);

    if (static_cast<long>(m.seq()) >= run_.steps()) {  // the end of the run (see the observer)
      path_pub_->publish(path_);
      node_->finished();
    }
  }

  void on_reference(const omni_msgs::msg::Reference& r) {
    if (static_cast<long>(r.seq()) <= last_reference_ && last_reference_ >= 0) return;
    last_reference_ = static_cast<long>(r.seq());
    geometry_msgs::msg::PoseStamped p;
    p.header().stamp(r.stamp());
    p.header().frame_id(frames_.odom);
    p.pose().position().x(r.q()[0]);
    p.pose().position().y(r.q()[1]);
    p.pose().orientation(yaw_quaternion(r.q()[2]));
    auto& poses = path_.poses();
    if (static_cast<int>(poses.size()) >= path_max_) poses.erase(poses.begin());
    poses.push_back(p);
    path_.header().stamp(r.stamp());
    if (++references_ % path_every_ == 0) path_pub_->publish(path_);
  }

  core::Node* node_ = nullptr;
  sim::RunParams run_;
  Frames frames_;
  int path_every_ = 10, path_max_ = 10000;
  long last_estimate_ = -1, last_reference_ = -1;
  uint64_t references_ = 0;
  nav_msgs::msg::Path path_;
  std::shared_ptr<core::LifecyclePublisher<nav_msgs::msg::Odometry>> odom_pub_;
  std::shared_ptr<core::LifecyclePublisher<tf2_msgs::msg::TFMessage>> tf_pub_;
  std::shared_ptr<core::LifecyclePublisher<nav_msgs::msg::Path>> path_pub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::StateEstimate>> estimate_sub_;
  std::shared_ptr<core::Subscription<omni_msgs::msg::Reference>> reference_sub_;
};

void validate(const params::ParameterSet& p) { load_config(p, "/omni"); }

// A monitor: it republishes what comes (teleoperation has no reference), so it requires no input.
core::ComponentTopics topics(const params::ParameterSet&) {
  return {{}, {"odom", "/tf", "reference_path"}};
}

}  // namespace

OMNI_REGISTER_COMPONENT(RosAdapter, "ros_adapter", "ros_adapter",
                        "standard ROS 2 messages: state_estimate -> nav_msgs/Odometry (odom) + /tf, "
                        "reference -> nav_msgs/Path (reference_path)",
                        validate);
OMNI_REGISTER_COMPONENT_TOPICS("ros_adapter", topics);

}  // namespace omni::components
