// Teleoperation: the realtime plant simulator follows geometry_msgs/Twist on /<ns>/cmd_vel
// (REP 103 robot frame) and stops when the teleoperator goes quiet. The test is the
// teleoperator: it publishes Twist by the simulation time it sees on ground_truth, so
// the phases do not depend on how loaded the machine is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <regex>
#include <vector>

#include "../support/child.hpp"
#include "../support/domain.hpp"
#include "../support/run_command.hpp"
#include "omni/core/transport.hpp"

using omni::test::Child;
using omni::test::run_command;

namespace {
struct Sample {
  double t;
  double q[3], q_dot[3];
};

// Robot-frame velocity (vx, vy, omega) of a ground-truth sample: R(-phi) q_dot.
void body_velocity(const Sample& s, double v[3]) {
  const double c = std::cos(s.q[2]), sn = std::sin(s.q[2]);
  v[0] = c * s.q_dot[0] + sn * s.q_dot[1];
  v[1] = -sn * s.q_dot[0] + c * s.q_dot[1];
  v[2] = s.q_dot[2];
}

geometry_msgs::msg::Twist twist(double vx, double vy, double wz) {
  geometry_msgs::msg::Twist t;
  t.linear().x(vx);
  t.linear().y(vy);
  t.angular().z(wz);
  return t;
}
}  // namespace

class Teleop : public ::testing::TestWithParam<const char*> {};

TEST_P(Teleop, PlantFollowsCmdVelAndStopsWhenItGoesQuiet) {
  const std::string model = GetParam();
  const std::string dir = ::testing::TempDir() + "omni_teleop_" + model + "_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const int domain = omni::test::claim_domain();
  const std::string env = "OMNI_FASTDDS_PROFILE='" + std::string(OMNI_LOOPBACK_PROFILE) + "' ROS_DOMAIN_ID=" +
                          std::to_string(domain) + " ";
  // 24 s of robot time at 4x: 6 s of wall time.
  Child plant(env + OMNI_BIN + " run plant --params " + OMNI_SOURCE_DIR + "/config/paper_scenario.yaml --set '*.duration=24'"
                  " --set '*.time_mode=realtime' --set '*.time_scale=4' --set plant.model=" + model +
                  " --set plant.teleop.enabled=true --set plant.teleop.timeout=0.5",
              dir + "/plant.txt");

  omni::core::ContextOptions options;
  options.domain_id = domain;
  options.profile_file = OMNI_LOOPBACK_PROFILE;
  options.participant_name = "teleop_test";
  omni::core::Context ctx(options);
  auto cmd_vel = ctx.create_publisher<geometry_msgs::msg::Twist>(omni::core::dds_topic_name("/omni", "cmd_vel"));
  std::mutex mutex;
  std::vector<Sample> samples;
  auto truth = ctx.create_subscription<omni_msgs::msg::GroundTruth>(
      omni::core::dds_topic_name("/omni", "ground_truth"),
      [&](const omni_msgs::msg::GroundTruth& g, const omni::core::MessageInfo&) {
        Sample s{g.stamp().sec() + 1e-9 * g.stamp().nanosec(), {}, {}};
        for (int i = 0; i < 3; ++i) {
          s.q[i] = g.q()[i];
          s.q_dot[i] = g.q_dot()[i];
        }
        std::lock_guard<std::mutex> lock(mutex);
        samples.push_back(s);
      });
  // Phases by robot time: 1-9 s drive (0.2, 0.1) m/s with a NaN Twist now and then;
  // 9-16 s turn on the spot at 0.5 rad/s; 16-18 s ask for 2 m/s (limited to 0.5);
  // from 18 s nothing: the plant must stop the robot by itself.
  double last_twist_t = 0.0;
  int nan_sent = 0;
  auto next = std::chrono::steady_clock::now();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    ctx.spin_once(std::chrono::milliseconds(10));
    double t = -1.0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!samples.empty()) t = samples.back().t;
    }
    if (t >= 23.9) break;
    if (t < 1.0 || t >= 18.0) continue;
    if (std::chrono::steady_clock::now() < next) continue;
    next = std::chrono::steady_clock::now() + std::chrono::milliseconds(12);  // ~20 Hz in robot time
    if (t < 9.0) {
      if (static_cast<int>(t * 10) % 20 == 5 && nan_sent < 10) {
        cmd_vel->publish(twist(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
        ++nan_sent;
      }
      cmd_vel->publish(twist(0.2, 0.1, 0.0));
    } else if (t < 16.0) {
      cmd_vel->publish(twist(0.0, 0.0, 0.5));
    } else {
      cmd_vel->publish(twist(2.0, 0.0, 0.0));
    }
    last_twist_t = t;
  }
  ASSERT_EQ(plant.wait(std::chrono::seconds(30)), 0) << plant.output();
  ASSERT_GT(nan_sent, 0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GT(samples.size(), 200u) << plant.output();
  // The torque plant's velocity servo has the plant's friction as feed-forward: it holds
  // the speed asked for. The wheel-speed plant is the robot's own speed loops, which
  // reject only part of the load friction (sim/plant.hpp): up to ~11 % slower, as measured.
  const double relative = model == "torque" ? 0.0 : 0.12;
  auto check = [&](double from, double to, double vx, double vy, double wz, double abs_tol, const char* what) {
    const double tol = abs_tol + relative * std::max({std::fabs(vx), std::fabs(vy), std::fabs(wz)});
    int n = 0;
    for (const Sample& s : samples) {
      if (s.t < from || s.t > to) continue;
      double v[3];
      body_velocity(s, v);
      EXPECT_NEAR(v[0], vx, tol) << what << " at t = " << s.t;
      EXPECT_NEAR(v[1], vy, tol) << what << " at t = " << s.t;
      EXPECT_NEAR(v[2], wz, 2 * tol) << what << " at t = " << s.t;
      ++n;
    }
    EXPECT_GE(n, 8) << what;
  };
  check(4.0, 8.8, 0.2, 0.1, 0.0, 0.02, "driving");
  check(12.0, 15.8, 0.0, 0.0, 0.5, 0.02, "turning");
  check(17.0, 17.9, 0.5, 0.0, 0.0, 0.02, "limited to 0.5 m/s");
  // Quiet from last_twist_t: stopped within the 0.5 s timeout plus the braking.
  check(last_twist_t + 2.5, 24.0, 0.0, 0.0, 0.0, 0.01, "stopped");
  const std::string out = plant.output();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("cmd_vel: ([0-9]+) accepted, non_finite ([0-9]+), limited ([0-9]+)")))
      << out;
  EXPECT_GT(std::stoi(m[1]), 100) << out;
  EXPECT_GT(std::stoi(m[2]), 0) << out;  // every NaN Twist dropped and counted
  EXPECT_GT(std::stoi(m[3]), 0) << out;
  EXPECT_NE(out.find("stopped 1 times"), std::string::npos) << out;
}

INSTANTIATE_TEST_SUITE_P(Models, Teleop, ::testing::Values("torque", "wheel_speed"));

TEST(TeleopConfig, LockstepTeleoperationIsRefusedNamingTheKey) {
  const auto r = run_command(std::string(OMNI_BIN) + " container --params " + OMNI_SOURCE_DIR +
                             "/config/paper_scenario.yaml --component plant --set plant.teleop.enabled=true");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("teleop.enabled"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("realtime"), std::string::npos) << r.output;
  const auto bad = run_command(std::string(OMNI_BIN) + " container --params " + OMNI_SOURCE_DIR +
                               "/config/paper_scenario.yaml --component plant --set '*.time_mode=realtime'"
                               " --set plant.teleop.enabled=true --set plant.teleop.max_linear_speed=-1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("teleop.max_linear_speed"), std::string::npos) << bad.output;
}
