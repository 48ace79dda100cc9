#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omni/sim/robot_model.hpp"

using namespace omni::model;

namespace {
std::vector<double> many_phi() {
  std::vector<double> phis;
  for (int i = -40; i <= 40; ++i) phis.push_back(i * 0.173);  // covers several turns
  return phis;
}
}  // namespace

TEST(RobotModel, InertiaMatrixEqualsKineticEnergyForm) {
  // Eq. 15: K = 1/2 q_dot^T D q_dot with q_dot = T_r omega, so M = T_r^T D T_r for every phi.
  for (double beta_deg : {60.0, 45.0, 75.0}) {
    RobotParams p;
    p.beta = beta_deg * M_PI / 180.0;
    const Mat3 M = inertia_matrix(p);
    for (double phi : many_phi()) {
      const Mat3 T = wheel_to_body(p, phi);
      const Mat3 expected = T.transpose() * body_inertia(p) * T;
      EXPECT_LT((M - expected).cwiseAbs().maxCoeff(), 1e-15 * M.cwiseAbs().maxCoeff() * 10)
          << "beta " << beta_deg << " phi " << phi;
    }
  }
}

TEST(RobotModel, InertiaMatrixIsSymmetricPositiveDefinite) {
  const Mat3 M = inertia_matrix(RobotParams{});
  EXPECT_LT((M - M.transpose()).norm(), 1e-18);
  Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

TEST(RobotModel, WheelToBodyMatchesWheelGeometry) {
  // Rolling without slip: each wheel's rim speed r*omega_i is the robot's velocity at that
  // wheel projected on the wheel's drive direction. For a wheel at angle a_i around the
  // centre, at distance l, omega_i = (1/r)(-sin(a_i + phi) x_dot + cos(a_i + phi) y_dot
  // + l phi_dot). The appendix's T_r must be the inverse of that map, wheels at
  // a = (beta, pi, -beta).
  RobotParams p;
  const double a[3] = {p.beta, M_PI, -p.beta};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double phi : many_phi()) {
    Mat3 inverse_kinematics;
    for (int i = 0; i < 3; ++i) {
      inverse_kinematics.row(i) << -std::sin(a[i] + phi), std::cos(a[i] + phi), p.wheel_distance;
    }
    inverse_kinematics /= p.wheel_radius;
    const Mat3 T = wheel_to_body(p, phi);
    for (int trial = 0; trial < 5; ++trial) {
      const Vec3 omega(u(rng), u(rng), u(rng));
      const Vec3 q_dot = T * omega;
      EXPECT_LT((inverse_kinematics * q_dot - omega).norm(), 1e-12);
    }
  }
}

TEST(RobotModel, ClosedFormsAgreeWithAppendix) {
  RobotParams p;
  const Mat3 T0 = wheel_to_body(p, 0.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (double phi : many_phi()) {
    const Vec3 v(u(rng), u(rng), u(rng));
    // T_r(phi) = R(phi) T_r(0)
    EXPECT_LT((wheel_to_body(p, phi) * v - rotate(phi, T0 * v)).norm(), 1e-15);
    // f = T_r_dot T_r^-1 q_dot = phi_dot (-y_dot, x_dot, 0)
    EXPECT_LT((drift_term(p, phi, v) - drift_term_fast(v)).norm(), 1e-13);
    // T_r_dot from dT_r/dphi matches a central finite difference
    const double h = 1e-6;
    const Mat3 fd = (wheel_to_body(p, phi + h) - wheel_to_body(p, phi - h)) / (2 * h);
    EXPECT_LT((fd - wheel_to_body_dphi(p, phi)).norm(), 1e-9);
  }
}

TEST(RobotModel, SinCosGivesTheBitsOfSinAndCos) {
  // rotate() and the trajectories take sin and cos from one sin_cos call; it must not change
  // a single bit of any result. Called through volatile pointers, so the compiler cannot
  // merge these reference calls into a sincos of its own.
  double (*volatile ref_sin)(double) = static_cast<double (*)(double)>(std::sin);
  double (*volatile ref_cos)(double) = static_cast<double (*)(double)>(std::cos);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-1e5, 1e5), narrow(-7.0, 7.0), tiny(-1e-6, 1e-6);
  long mismatches = 0;
  for (int i = 0; i < 300000; ++i) {
    const double x = i % 3 == 0 ? wide(rng) : i % 3 == 1 ? narrow(rng) : tiny(rng);
    double s, c;
    sin_cos(x, s, c);
    if (s != ref_sin(x) || c != ref_cos(x)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  double s, c;
  sin_cos(std::nan(""), s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}
