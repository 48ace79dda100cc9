// Teleoperation algorithms (sim/teleop.hpp): the Twist limits, the wheel-speed inverse
// kinematics of Eq. 10 and the torque plant's velocity servo solved from Eq. 17.
#include <gtest/gtest.h>

#include "omni/sim/robot_model.hpp"
#include "omni/sim/teleop.hpp"

using namespace omni;
using model::Vec3;

TEST(Teleop, LimitKeepsTheDirectionAndClampsTheTurnRate) {
  sim::TeleopLimits l;  // 0.5 m/s, 1.5 rad/s
  bool limited = true;
  EXPECT_TRUE(sim::limit_twist(l, Vec3(0.3, 0.1, -1.0), &limited).isApprox(Vec3(0.3, 0.1, -1.0)));
  EXPECT_FALSE(limited);
  const Vec3 out = sim::limit_twist(l, Vec3(3.0, 4.0, -9.0), &limited);
  EXPECT_TRUE(limited);
  EXPECT_NEAR(out(0), 0.3, 1e-12);
  EXPECT_NEAR(out(1), 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(out(2), -1.5);
}

TEST(Teleop, WheelSpeedSetPointsGiveTheBodyVelocityAtEveryHeading) {
  sim::WheelSpeedPlantParams p;
  const sim::WheelSpeedPlant plant(p);
  const Vec3 v(0.2, -0.1, 0.4);  // robot frame
  const Vec3 rpm = sim::teleop_motor_rpm(plant, v);
  Vec3 omega;
  for (int i = 0; i < 3; ++i) omega(i) = sim::motor_rpm_to_wheel_speed(rpm(i), p.gear_ratio);
  for (double phi : {-2.0, 0.0, 0.7, 3.0}) {
    // Eq. 10: q_dot = T_r(phi) omega, which is the robot-frame v rotated by phi.
    const Vec3 q_dot = model::wheel_to_body(p.robot, phi) * omega;
    EXPECT_TRUE(q_dot.isApprox(model::rotate(phi, v), 1e-9)) << phi;
  }
  // The robot's own clamp.
  EXPECT_LE(sim::teleop_motor_rpm(plant, Vec3(50.0, 0.0, 0.0)).cwiseAbs().maxCoeff(), p.max_motor_rpm);
}

TEST(Teleop, TorqueServoHoldsTheSpeedAndAcceleratesTowardsIt) {
  sim::TorquePlantParams p;  // the paper's plant: Xi = diag(5, 4, 12)
  const sim::TorquePlant plant(p);
  const Vec3 v(0.2, 0.1, 0.3);
  sim::PlantState s;
  s.q = Vec3(1.0, -0.5, 0.8);
  // At the speed asked for, the servo cancels drift and friction: no acceleration (Eq. 17).
  s.q_dot = model::rotate(s.q(2), v);
  Vec3 tau = sim::teleop_torque(plant, s, v, 5.0);
  EXPECT_LT(sim::acceleration(plant, s.q, s.q_dot, tau).norm(), 1e-9);
  EXPECT_GT(tau.norm(), 0.0);  // it has to push against the friction
  // At rest it accelerates at gain times the velocity error.
  s.q_dot.setZero();
  tau = sim::teleop_torque(plant, s, v, 5.0);
  EXPECT_TRUE(sim::acceleration(plant, s.q, s.q_dot, tau).isApprox(5.0 * model::rotate(s.q(2), v), 1e-9));
}
