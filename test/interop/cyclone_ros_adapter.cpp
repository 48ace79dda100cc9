// The ros_adapter's standard ROS 2 messages, read by a second DDS
// implementation as a ROS 2 tool (RViz, Foxglove, ros2 topic echo) on
// rmw_cyclonedds would: nav_msgs/Odometry on rt/<ns>/odom, tf2_msgs/TFMessage
// on rt/tf, nav_msgs/Path on rt/<ns>/reference_path, Cyclone types generated
// by idlc from the same idl/ files. Values are checked against the
// controller's 34-column log.
//
// usage: cyclone_ros_adapter NAMESPACE LOG_FILE READY_FILE
#include <dds/dds.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/Path.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace {
using Clock = std::chrono::steady_clock;
using Row = std::vector<double>;
int failures = 0;
void fail(const std::string& what) {
  if (failures < 30) std::fprintf(stderr, "FAIL: %s\n", what.c_str());
  ++failures;
}
void check(dds_return_t rc, const char* what) {
  if (rc < 0) {
    std::fprintf(stderr, "ERROR: %s: %s\n", what, dds_strretcode(rc));
    std::exit(2);
  }
}
dds_entity_t reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const std::string& name) {
  const dds_entity_t tp = dds_create_topic(pp, desc, name.c_str(), nullptr, nullptr);
  check(tp, name.c_str());
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t rd = dds_create_reader(pp, tp, q, nullptr);
  dds_delete_qos(q);
  check(rd, "dds_create_reader");
  return rd;
}
uint32_t matched(dds_entity_t rd) {
  dds_subscription_matched_status_t st;
  check(dds_get_subscription_matched_status(rd, &st), "matched");
  return st.current_count;
}
// Takes everything (loaned, the types hold strings and sequences) into `fn`.
template <class T, class Fn>
size_t take_all(dds_entity_t rd, Fn fn) {
  size_t got = 0;
  for (;;) {
    void* samples[32] = {nullptr};
    dds_sample_info_t infos[32];
    const dds_return_t n = dds_take(rd, samples, infos, 32, 32);
    check(n, "dds_take");
    if (n == 0) return got;
    for (dds_return_t i = 0; i < n; ++i)
      if (infos[i].valid_data) {
        fn(*static_cast<const T*>(samples[i]));
        ++got;
      }
    dds_return_loan(rd, samples, n);
  }
}
bool near(double a, double b) { return std::fabs(a - b) <= 1e-12 * (1.0 + std::fabs(b)); }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s NAMESPACE LOG_FILE READY_FILE\n", argv[0]);
    return 2;
  }
  const std::string ns = argv[1], log_path = argv[2], ready = argv[3];
  const std::string prefix = ns.substr(1) + "/";  // "/omni" -> "omni/"
  const char* dom = std::getenv("ROS_DOMAIN_ID");
  const dds_entity_t pp = dds_create_participant(dom ? std::atoi(dom) : 0, nullptr, nullptr);
  check(pp, "dds_create_participant");
  const dds_entity_t odom_rd = reader(pp, &nav_msgs_msg_dds__Odometry__desc, "rt" + ns + "/odom");
  const dds_entity_t tf_rd = reader(pp, &tf2_msgs_msg_dds__TFMessage__desc, "rt/tf");
  const dds_entity_t path_rd = reader(pp, &nav_msgs_msg_dds__Path__desc, "rt" + ns + "/reference_path");
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (!(matched(odom_rd) && matched(tf_rd) && matched(path_rd))) {
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "ERROR: ros_adapter writers not discovered in 20 s (odom %u tf %u path %u)\n",
                   matched(odom_rd), matched(tf_rd), matched(path_rd));
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  reader(pp, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock");  // the lockstep plant waits for it
  std::ofstream(ready) << "ready\n";

  struct Pose2 {
    double x, y, qz, qw, vx, vy, wz;
    std::string frame, child;
  };
  std::map<long, Pose2> odom, tf;  // by step k = stamp / period
  std::vector<Pose2> path;         // poses of the last Path
  size_t paths = 0;
  const double period = 0.1;       // config/paper_scenario.yaml: control_rate 10 Hz
  auto step_of = [&](const builtin_interfaces_msg_dds__Time_& t) {
    return std::lround((t.sec + 1e-9 * t.nanosec) / period);
  };
  auto last = Clock::now();
  bool any = false;
  while (Clock::now() < deadline + std::chrono::seconds(40)) {
    size_t n = take_all<nav_msgs_msg_dds__Odometry_>(odom_rd, [&](const auto& m) {
      const auto& p = m.pose.pose;
      const auto& v = m.twist.twist;
      odom[step_of(m.header.stamp)] = Pose2{p.position.x, p.position.y, p.orientation.z, p.orientation.w,
                                            v.linear.x, v.linear.y, v.angular.z, m.header.frame_id, m.child_frame_id};
    });
    n += take_all<tf2_msgs_msg_dds__TFMessage_>(tf_rd, [&](const auto& m) {
      if (m.transforms._length != 1) fail("a TFMessage with " + std::to_string(m.transforms._length) + " transforms");
      for (uint32_t i = 0; i < m.transforms._length; ++i) {
        const auto& t = m.transforms._buffer[i];
        tf[step_of(t.header.stamp)] = Pose2{t.transform.translation.x, t.transform.translation.y,
                                            t.transform.rotation.z, t.transform.rotation.w, 0, 0, 0,
                                            t.header.frame_id, t.child_frame_id};
      }
    });
    n += take_all<nav_msgs_msg_dds__Path_>(path_rd, [&](const auto& m) {
      ++paths;
      path.clear();
      for (uint32_t i = 0; i < m.poses._length; ++i) {
        const auto& p = m.poses._buffer[i].pose;
        path.push_back(Pose2{p.position.x, p.position.y, p.orientation.z, p.orientation.w, 0, 0, 0,
                             m.poses._buffer[i].header.frame_id, m.header.frame_id});
      }
    });
    if (n) {
      any = true;
      last = Clock::now();
    } else if (any && Clock::now() - last > std::chrono::seconds(2)) {
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  const auto log_deadline = Clock::now() + std::chrono::seconds(20);
  while (!std::ifstream(log_path).good() && Clock::now() < log_deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::vector<Row> rows;
  {
    std::ifstream in(log_path);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      Row r;
      double v;
      while (ls >> v) r.push_back(v);
      if (r.size() == 34) rows.push_back(r);
    }
  }
  std::printf("log %zu rows; odom %zu steps, tf %zu steps, %zu paths (last with %zu poses)\n", rows.size(),
              odom.size(), tf.size(), paths, path.size());
  if (rows.empty()) fail("no log " + log_path);

  for (size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const double x = r[1], y = r[2], phi = r[3], xd = r[4], yd = r[5], phid = r[6];
    const double c = std::cos(phi), s = std::sin(phi);
    for (auto* m : {&odom, &tf}) {
      const char* what = m == &odom ? "odom" : "tf";
      auto it = m->find(static_cast<long>(k));
      if (it == m->end()) {
        fail(std::string(what) + ": no sample for step " + std::to_string(k));
        continue;
      }
      const Pose2& p = it->second;
      if (p.x != x || p.y != y) fail(std::string(what) + " position differs from the log at step " + std::to_string(k));
      if (!near(p.qz, std::sin(0.5 * phi)) || !near(p.qw, std::cos(0.5 * phi)))
        fail(std::string(what) + " orientation is not yaw phi at step " + std::to_string(k));
      if (p.frame != prefix + "odom" || p.child != prefix + "base_link")
        fail(std::string(what) + " frames " + p.frame + " -> " + p.child);
      if (m == &odom && (!near(p.vx, c * xd + s * yd) || !near(p.vy, -s * xd + c * yd) || !near(p.wz, phid)))
        fail("odom twist is not the estimate's velocity in base_link at step " + std::to_string(k));
    }
  }
  if (path.size() != rows.size()) fail("last Path has " + std::to_string(path.size()) + " poses, log " +
                                       std::to_string(rows.size()) + " rows");
  for (size_t k = 0; k < path.size() && k < rows.size(); ++k) {
    if (path[k].x != rows[k][7] || path[k].y != rows[k][8] || !near(path[k].qz, std::sin(0.5 * rows[k][9])))
      fail("Path pose " + std::to_string(k) + " is not the reference q_d");
    if (path[k].frame != prefix + "odom" || path[k].child != prefix + "odom") fail("Path frame ids");
  }
  dds_delete(pp);
  if (failures) return 1;
  std::printf("odom, /tf and reference_path decoded by Cyclone DDS equal the controller's log\n");
  return 0;
}
