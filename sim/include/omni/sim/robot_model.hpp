// Kinematics and inertia of a three-wheeled omnidirectional robot (paper Sec. 2 and Appendix).
// Pure functions over fixed-size Eigen types: no allocation, no state.
#pragma once

#include <Eigen/Dense>
#include <cmath>

namespace omni::model {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Physical parameters of the robot (paper Sec. 4.1: Robotino).
struct RobotParams {
  double mass = 11.2;           // m_r, kg
  double wheel_distance = 0.294;  // l, m: centre of the robot to each wheel
  double beta = 1.0471975511965976;  // wheel axis angle, rad (60 deg)
  double wheel_radius = 0.051;  // r, m
  double body_radius = 0.27;    // R_r, m
};

// T_r(phi) of Eq. 10 / Appendix Eqs. 29-37: q_dot = T_r(phi) * omega.
Mat3 wheel_to_body(const RobotParams& p, double phi);

// dT_r/dphi, so that T_r_dot = dT_r/dphi * phi_dot (T_r depends on phi only).
Mat3 wheel_to_body_dphi(const RobotParams& p, double phi);

// Inverse of T_r: omega = T_r^-1 q_dot.
Mat3 body_to_wheel(const RobotParams& p, double phi);

// Inertia matrix M of Eq. 16, Appendix Eqs. 38-43 (constant in phi).
Mat3 inertia_matrix(const RobotParams& p);

// Body inertia D = diag(m, m, m R^2 / 2) of Eq. 15; M = T_r^T D T_r.
Mat3 body_inertia(const RobotParams& p);

// f = T_r_dot T_r^-1 q_dot of Eq. 17, from the appendix's matrices as written.
Vec3 drift_term(const RobotParams& p, double phi, const Vec3& q_dot);

// The appendix's T_r factors as T_r(phi) = R(phi) T_r(0), R the rotation about z by phi
// (the wheels turn with the body). Hence T_r^-1 = T_r(0)^-1 R(-phi) and
// f = T_r_dot T_r^-1 q_dot = phi_dot R'(phi) R(-phi) q_dot = phi_dot (-y_dot, x_dot, 0).
// Hot loops use these closed forms; tests check them against the appendix's formulas.
// sin and cos of one angle in one call: glibc's sincos gives the same bits as sin and cos
// (checked in test_robot_model.cpp). GCC merges sin(x) and cos(x) into it by itself in some
// places (the plant) but not in others.
inline void sin_cos(double x, double& s, double& c) {
#if defined(__GLIBC__)
  ::sincos(x, &s, &c);
#else
  s = std::sin(x);
  c = std::cos(x);
#endif
}

inline Vec3 rotate(double phi, const Vec3& v) {
  const double s = std::sin(phi), c = std::cos(phi);
  return Vec3(c * v(0) - s * v(1), s * v(0) + c * v(1), v(2));
}
inline Vec3 drift_term_fast(const Vec3& q_dot) {
  return Vec3(-q_dot(2) * q_dot(1), q_dot(2) * q_dot(0), 0.0);
}

}  // namespace omni::model
