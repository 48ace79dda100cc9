#include "omni/sim/robot_model.hpp"

#include <cmath>

namespace omni::model {

Mat3 wheel_to_body(const RobotParams& p, double phi) {
  const double r = p.wheel_radius, b = p.beta, l = p.wheel_distance;
  const double den = std::cos(2.0 * b) - 1.0;  // Eqs. 30, 32, 33, 35
  const double cb1 = std::cos(b) + 1.0;        // Eqs. 31, 34, 36, 37
  const double s = std::sin(phi), c = std::cos(phi);
  Mat3 t;
  t(0, 0) = r * (std::sin(b - phi) + s) / den;   // Eq. 30
  t(0, 1) = r * s / cb1;                          // Eq. 31
  t(0, 2) = r * (s - std::sin(b + phi)) / den;   // Eq. 32
  t(1, 0) = r * (std::cos(b - phi) - c) / den;   // Eq. 33
  t(1, 1) = -r * c / cb1;                         // Eq. 34
  t(1, 2) = r * (std::cos(b + phi) - c) / den;   // Eq. 35
  t(2, 0) = r / (2.0 * l * cb1);                  // Eq. 36
  t(2, 1) = r * std::cos(b) / (l * cb1);          // Eq. 37
  t(2, 2) = t(2, 0);                              // Eq. 36
  return t;
}

Mat3 wheel_to_body_dphi(const RobotParams& p, double phi) {
  const double r = p.wheel_radius, b = p.beta;
  const double den = std::cos(2.0 * b) - 1.0;
  const double cb1 = std::cos(b) + 1.0;
  const double s = std::sin(phi), c = std::cos(phi);
  Mat3 t = Mat3::Zero();  // the third row of T_r does not depend on phi
  t(0, 0) = r * (-std::cos(b - phi) + c) / den;
  t(0, 1) = r * c / cb1;
  t(0, 2) = r * (c - std::cos(b + phi)) / den;
  t(1, 0) = r * (std::sin(b - phi) + s) / den;
  t(1, 1) = r * s / cb1;
  t(1, 2) = r * (s - std::sin(b + phi)) / den;
  return t;
}

Mat3 body_to_wheel(const RobotParams& p, double phi) { return wheel_to_body(p, phi).inverse(); }

Mat3 inertia_matrix(const RobotParams& p) {
  const double m = p.mass, r = p.wheel_radius, l = p.wheel_distance, b = p.beta;
  const double R2 = p.body_radius * p.body_radius, l2 = l * l;
  const double sec2 = 1.0 / std::cos(b / 2.0);
  const double sec4 = sec2 * sec2 * sec2 * sec2;
  const double csc2 = 1.0 / (std::sin(b / 2.0) * std::sin(b / 2.0));
  const double k = m * r * r * sec4;
  Mat3 M;
  M(0, 0) = k * (2.0 * l2 * csc2 + R2) / (32.0 * l2);                          // Eq. 39
  M(0, 1) = k * (R2 * std::cos(b) - 2.0 * l2) / (16.0 * l2);                   // Eq. 40
  M(0, 2) = k * (4.0 * l2 * std::cos(b) / (std::cos(b) - 1.0) + R2) / (32.0 * l2);  // Eq. 41
  M(1, 1) = k * (2.0 * l2 + R2 * std::cos(b) * std::cos(b)) / (8.0 * l2);      // Eq. 42
  M(2, 2) = M(0, 0);                                                            // Eq. 39
  M(1, 0) = M(1, 2) = M(2, 1) = M(0, 1);                                        // Eq. 43
  M(2, 0) = M(0, 2);                                                            // Eq. 41
  return M;
}

Mat3 body_inertia(const RobotParams& p) {
  Mat3 d = Mat3::Zero();
  d(0, 0) = d(1, 1) = p.mass;
  d(2, 2) = p.mass * p.body_radius * p.body_radius / 2.0;  // Eq. 15
  return d;
}

Vec3 drift_term(const RobotParams& p, double phi, const Vec3& q_dot) {
  // f = T_r_dot T_r^-1 q_dot, T_r_dot = dT_r/dphi * phi_dot (Eq. 17).
  return wheel_to_body_dphi(p, phi) * q_dot(2) * (body_to_wheel(p, phi) * q_dot);
}

}  // namespace omni::model
