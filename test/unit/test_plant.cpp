#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "omni/sim/plant.hpp"

using namespace omni;
using namespace omni::sim;

namespace {
PlantState integrate(const TorquePlant& plant, PlantState s, const Vec3& torque, double h, double duration) {
  const int n = static_cast<int>(std::lround(duration / h));
  for (int i = 0; i < n; ++i) rk4_step(plant, s, torque, h);
  return s;
}
double distance(const PlantState& a, const PlantState& b) {
  return std::sqrt((a.q - b.q).squaredNorm() + (a.q_dot - b.q_dot).squaredNorm());
}
}  // namespace

TEST(TorquePlant, Rk4ConvergesAtFourthOrder) {
  TorquePlantParams params;
  params.friction.viscous = Vec3(5, 4, 12);
  const TorquePlant plant(params);
  PlantState s0;
  s0.q = Vec3(0.5, 0.0, -1.57);
  s0.q_dot = Vec3(0.3, -0.4, 2.0);  // a fast spin makes the dynamics clearly nonlinear
  const Vec3 torque(0.3, -0.2, 0.4);
  const double T = 1.0;
  const PlantState exact = integrate(plant, s0, torque, T / 8192, T);
  std::vector<double> errors;
  for (double h : {T / 32, T / 64, T / 128, T / 256}) errors.push_back(distance(integrate(plant, s0, torque, h, T), exact));
  for (size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i - 1] / errors[i];
    std::printf("h ratio %zu: %.3f\n", i, ratio);
    EXPECT_GT(ratio, 14.0) << "halving h should cut the error ~16x";
    EXPECT_LT(ratio, 18.5);
  }
}

TEST(TorquePlant, AccelerationIsEquation17) {
  // q_ddot = T_r_dot T_r^-1 q_dot + T_r M^-1 tau - Xi q_dot, from the appendix's matrices.
  TorquePlantParams params;
  const TorquePlant plant(params);
  const Vec3 q(0.1, -0.2, 0.7), q_dot(0.2, 0.1, -0.5), tau(0.1, 0.2, -0.3);
  const auto& r = params.robot;
  const Vec3 expected = model::drift_term(r, q(2), q_dot) +
                        model::wheel_to_body(r, q(2)) * model::inertia_matrix(r).inverse() * tau -
                        params.friction.viscous.cwiseProduct(q_dot);
  EXPECT_LT((acceleration(plant, q, q_dot, tau) - expected).norm(), 1e-12);
}

TEST(TorquePlant, FrictionDecaysMotion) {
  TorquePlantParams params;
  const TorquePlant plant(params);
  PlantState s;
  s.q_dot = Vec3(0.2, -0.1, 1.0);
  const double e0 = s.q_dot.norm();
  s = integrate(plant, s, Vec3::Zero(), 0.0025, 1.0);
  EXPECT_LT(s.q_dot.norm(), e0 * std::exp(-3.0));  // slowest channel Xi = 4
}

TEST(TorquePlant, EffectiveDisturbanceIsFrictionWithExactModel) {
  TorquePlantParams params;
  const TorquePlant plant(params);
  PlantState s;
  s.q_dot = Vec3(0.1, 0.2, -0.3);
  const Vec3 d = effective_disturbance(plant, s, Vec3(1, 2, 3), plant.inertia_inverse);
  EXPECT_LT((d + params.friction.viscous.cwiseProduct(s.q_dot)).norm(), 1e-15);
}

TEST(WheelSpeedPlant, FollowsSetPointWithMotorLag) {
  WheelSpeedPlantParams params;
  params.load_friction = Vec3::Zero();
  const WheelSpeedPlant plant(params);
  PlantState s;
  const Vec3 rpm(1000.0, -500.0, 250.0);
  const double tc = params.motor_time_constant;
  const int n = 400;
  const double h = tc / n;
  for (int i = 0; i < n; ++i) rk4_step(plant, s, rpm, h);  // one time constant
  for (int i = 0; i < 3; ++i) {
    const double target = motor_rpm_to_wheel_speed(rpm(i), params.gear_ratio);
    EXPECT_NEAR(s.wheel_speed(i), target * (1.0 - std::exp(-1.0)), 1e-9 * std::fabs(target) + 1e-12);
  }
  EXPECT_LT((s.q_dot - model::wheel_to_body(params.robot, s.q(2)) * s.wheel_speed).norm(), 1e-12);
}

TEST(WheelSpeedPlant, SetPointsAreClampedAndGeared) {
  EXPECT_NEAR(motor_rpm_to_wheel_speed(1600.0, 16.0), 100.0 * 2 * M_PI / 60.0, 1e-12);
  EXPECT_NEAR(wheel_speed_to_motor_rpm(motor_rpm_to_wheel_speed(1234.5, 16.0), 16.0), 1234.5, 1e-9);
  WheelSpeedPlantParams params;
  params.load_friction = Vec3::Zero();
  const WheelSpeedPlant plant(params);
  PlantState a, b;
  for (int i = 0; i < 2000; ++i) {
    rk4_step(plant, a, Vec3(9000, 0, 0), 0.0025);
    rk4_step(plant, b, Vec3(3600, 0, 0), 0.0025);
  }
  EXPECT_LT((a.wheel_speed - b.wheel_speed).norm(), 1e-12);
  EXPECT_NEAR(a.wheel_speed(0), motor_rpm_to_wheel_speed(3600, 16), 1e-6);
}
