// Several commanders (the launch file's `commanders:`, docs/security.md): a safety node
// (plugin teleop, priority 10) over the controller (priority 0) on the realtime robot graph
// of bringup/sim_safety.yaml at 4x. The test is the safety monitor: by the robot time it
// sees on ground_truth, it publishes a zero Twist on /omni/cmd_vel for 12 s, then goes quiet.
// A raw Fast DDS writer (outside the middleware) meanwhile forges 3 N m / 3000 rpm commands
// on every step: they stay foreign whoever commands.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"
#include "omni/core/transport.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

namespace {
struct Sample {
  double t;
  double q[3], q_dot[3];
};
double speed(const Sample& s) { return std::hypot(s.q_dot[0], s.q_dot[1]); }
}  // namespace

TEST(Commanders, ASafetyStopOverTheControllerStopsTheRobotAndHandsItBack) {
  const std::string kOmni = OMNI_BIN;
  const std::string kSrc = OMNI_SOURCE_DIR;
  const std::string dir = ::testing::TempDir() + "omni_commanders_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string env = graph_env();
  const int domain = std::stoi(std::regex_replace(env, std::regex(".*ROS_DOMAIN_ID=([0-9]+).*"), "$1"));
  // 40 s of robot time at 5 Hz (config/robotino.yaml, the wheel-speed robot) at 4x: 10 s.
  Child graph(env + kOmni + " launch " + kSrc + "/bringup/sim_safety.yaml --arg time_scale=4 --arg duration=40 --log-dir " + dir,
              dir + "/graph.txt");

  omni::core::ContextOptions options;
  options.domain_id = domain;
  options.profile_file = OMNI_LOOPBACK_PROFILE;
  options.participant_name = "safety_monitor_test";
  omni::core::Context ctx(options);
  auto cmd_vel = ctx.create_publisher<geometry_msgs::msg::Twist>(omni::core::dds_topic_name("/omni", "cmd_vel"));
  std::mutex mutex;
  std::vector<Sample> samples;
  auto truth = ctx.create_subscription<omni_msgs::msg::GroundTruth>(
      omni::core::dds_topic_name("/omni", "ground_truth"), [&](const omni_msgs::msg::GroundTruth& g, const omni::core::MessageInfo&) {
        Sample s{g.stamp().sec() + 1e-9 * g.stamp().nanosec(), {}, {}};
        for (int i = 0; i < 3; ++i) {
          s.q[i] = g.q()[i];
          s.q_dot[i] = g.q_dot()[i];
        }
        std::lock_guard<std::mutex> lock(mutex);
        samples.push_back(s);
      });
  // The stranger, once the graph's participants exist.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  Child raw(env + std::string(OMNI_RAW_WIRE_WRITER) + " /omni 25 --rate 5 --steps 200 wheel_command:drive@every",
            dir + "/raw.txt");

  // The stop: robot time 10-22 s, a zero Twist every 12 ms of wall clock (about 20 Hz of
  // robot time); from then on nothing.
  const double kStopFrom = 10.0, kStopTo = 22.0;
  double first_stop = -1.0, last_stop = -1.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    ctx.spin_once(std::chrono::milliseconds(5));
    double t = -1.0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!samples.empty()) t = samples.back().t;
    }
    if (t >= 39.5) break;
    if (t < kStopFrom || t >= kStopTo || std::chrono::steady_clock::now() < next) continue;
    next = std::chrono::steady_clock::now() + std::chrono::milliseconds(12);
    cmd_vel->publish(geometry_msgs::msg::Twist{});
    if (first_stop < 0) first_stop = t;
    last_stop = t;
  }
  ASSERT_EQ(graph.wait(std::chrono::seconds(30)), 0) << graph.output();
  raw.wait(std::chrono::seconds(30));
  ASSERT_GE(first_stop, 0.0) << graph.output();
  const std::string out = graph.output();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GT(samples.size(), 150u) << out;

  auto in = [&](double from, double to) {
    std::vector<Sample> v;
    for (const Sample& s : samples)
      if (s.t >= from && s.t <= to) v.push_back(s);
    return v;
  };
  // Before the stop the controller tracks the circle (0.105 m/s).
  for (const Sample& s : in(4.0, kStopFrom - 0.2)) EXPECT_NEAR(speed(s), 0.105, 0.04) << "tracking at t = " << s.t;
  // The safety node brakes the robot within a second and holds it still while the Twists come,
  // the controller's commands preempted and the stranger's foreign.
  const std::vector<Sample> stopped = in(first_stop + 1.0, last_stop);
  ASSERT_GE(stopped.size(), 40u) << out;
  for (const Sample& s : stopped) {
    EXPECT_LT(speed(s), 0.005) << "stopped at t = " << s.t;
    EXPECT_LT(std::fabs(s.q_dot[2]), 0.01) << "stopped at t = " << s.t;
  }
  // Then the controller has the robot again: it moves off and catches up with the circle.
  const std::vector<Sample> after = in(last_stop + 3.0, 40.0);
  ASSERT_GE(after.size(), 40u) << out;
  double moving = 0.0;
  for (const Sample& s : after) moving = std::max(moving, speed(s));
  EXPECT_GT(moving, 0.08) << "the controller did not take the robot back";

  // Said and counted: the takeovers (one each way), every preempted command, the stranger.
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/plant: step [0-9]+: commander 'safety' \\(priority 10\\) drives the robot, after controller")))
      << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/plant: step [0-9]+: commander 'controller' \\(priority 0\\) drives the robot, after safety")))
      << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("/omni/plant commanders controller \\(0\\), safety \\(10\\): preempted ([0-9]+), takeovers ([0-9]+), driving: controller")))
      << out;
  // About (last_stop - first_stop) * 5 Hz controller commands came while the safety node held the robot.
  EXPECT_GE(std::stoi(m[1]), static_cast<int>((last_stop - first_stop) * 5.0 * 0.8)) << m[0];
  EXPECT_EQ(std::stoi(m[2]), 2) << m[0];
  EXPECT_NE(out.find("wheel_command from foreign writer"), std::string::npos) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/wheel_command: [0-9]+ accepted.*foreign_writer [1-9]"))) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/safety input cmd_vel: [0-9]+ accepted, non_finite 0, limited 0; commands [0-9]+ in 1 spells")))
      << out;
  // The plant's last /diagnostics, as the stranger heard it: ERROR for the foreign writer,
  // the commanders' table, the controller driving.
  EXPECT_TRUE(std::regex_search(raw.output(), std::regex("diagnostics /omni/plant level 2 .*wheel_command commanders=controller \\(0\\), safety \\(10\\); wheel_command commander=controller")))
      << raw.output();
}
