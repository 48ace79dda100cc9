#include "omni/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace omni::control {

const char* kind_name(ControllerKind k) {
  switch (k) {
    case ControllerKind::Conventional: return "conventional";
    case ControllerKind::Intelligent: return "intelligent";
    case ControllerKind::Pid: return "pid";
    case ControllerKind::SlidingMode: return "smc";
    case ControllerKind::IntelligentRobust: return "intelligent_robust";
  }
  return "?";
}

bool parse_kind(const std::string& name, ControllerKind& out) {
  if (name == "conventional" || name == "computed_torque") { out = ControllerKind::Conventional; return true; }
  if (name == "intelligent") { out = ControllerKind::Intelligent; return true; }
  if (name == "intelligent_robust") { out = ControllerKind::IntelligentRobust; return true; }
  if (name == "pid") { out = ControllerKind::Pid; return true; }
  if (name == "smc" || name == "sliding_mode") { out = ControllerKind::SlidingMode; return true; }
  return false;
}

RbfShape even_shape(int neurons, double width_factor) {
  RbfShape shape;
  shape.neurons = neurons;
  const double spacing = neurons > 1 ? 1.0 / (neurons - 1) : 0.5;
  for (int j = 0; j < neurons; ++j) {
    shape.centre_over_gamma[j] = neurons > 1 ? -0.5 + j * spacing : 0.0;
    shape.width_over_gamma[j] = width_factor * spacing;
  }
  for (int j = neurons; j < kMaxNeurons; ++j) shape.centre_over_gamma[j] = shape.width_over_gamma[j] = 0.0;
  return shape;
}

RbfNetwork make_network(const RbfShape& shape, double gamma) {
  RbfNetwork net;
  net.neurons = shape.neurons;
  for (int j = 0; j < shape.neurons; ++j) {
    net.centre[j] = gamma * shape.centre_over_gamma[j];
    net.inverse_width[j] = 1.0 / (gamma * shape.width_over_gamma[j]);
  }
  return net;
}

namespace {
// 1.5 * 2^52: adding it to |v| < 2^51 rounds v to an integer, which then sits in the low
// mantissa bits of the sum (the range reductions of exp_kernel and sin_cos_fast).
constexpr double kRound = 6755399441055744.0;

// exp(x), x <= 0: see the header. Inline and branch-free so that loops over it vectorise.
// The argument must already be >= -708 (callers clamp it: a clamp inside would stop the
// loop below from vectorising).
inline double exp_kernel(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 split so k * kLn2Hi is exact
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double kd = (x * kLog2e + kRound) - kRound;
  const double r = (x - kd * kLn2Hi) - kd * kLn2Lo;
  // exp(r) = sum r^n / n!, n <= 13: truncation error < 4e-18 for |r| <= ln2 / 2. Evaluated
  // by Estrin's scheme (pairs, then powers r^2, r^4, r^8): a dependency chain of 9 operations
  // instead of Horner's 26, so the vector units are not waiting on latency. The leading 1 is
  // added last, so the rounding of the tail (|tail| < 0.42) costs well under an ulp of the sum.
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
  const double q1 = 0.5 + r * (1.0 / 6.0);
  const double q2 = 1.0 / 24.0 + r * (1.0 / 120.0);
  const double q3 = 1.0 / 720.0 + r * (1.0 / 5040.0);
  const double q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0);
  const double q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0);
  const double q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0);
  const double u0 = r + r2 * q1;  // r + r^2/2 + r^3/6
  const double u1 = q2 + r2 * q3;
  const double u2 = q4 + r2 * q5;
  const double v0 = u0 + r4 * u1;
  const double v1 = u2 + r4 * q6;
  const double p = 1.0 + (v0 + r8 * v1);
  // 2^k from its bits: k in [-1022, 0] here. (The integer is formed from kd's own bits:
  // kd + kRound holds k in its low mantissa bits.)
  double shifted = kd + kRound;
  // Unsigned: the shift discards the high bits on purpose (a signed shift that overflows is UB).
  uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  bits = (bits + 1023) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

// All neurons of the three networks in one fixed-length loop, so that it vectorises
// (AVX2 clone where the CPU has it; the same operations in the same order, so every
// clone gives bit-identical results: no FMA contraction under -std=c++17).
//
// Not under ThreadSanitizer: it instruments the ifunc resolver target_clones generates, and
// the dynamic loader runs that resolver during relocation, before TSan is initialised (every
// binary linking the controller crashed at start). The default clone does the same
// operations, so the results are the same bits.
#if defined(__SANITIZE_THREAD__)
#define OMNI_EXP_LANES_CLONES
#else
#define OMNI_EXP_LANES_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
// Exponent of a Gaussian neuron, -0.5 ((s - c) / sigma)^2, clamped where exp underflows.
inline double gaussian_exponent(double s, double centre, double inverse_width) {
  const double z = (s - centre) * inverse_width;
  const double x = -0.5 * z * z;
  return x < -708.0 ? -708.0 : x;  // exp(-708) ~ 3e-308 stands in for the underflow; NaN stays NaN
}

// psi_i(s_i) of the three networks (Eq. 22's activations; network i's neuron j at lane
// i * kStride + j): exponents and exponentials in one vectorised pass.
template <int kStride>
OMNI_EXP_LANES_CLONES void gaussian_lanes(const double* __restrict s, const double* __restrict centre,
                                          const double* __restrict inverse_width, double* __restrict out) {
  for (int i = 0; i < 3; ++i) {
    const double s_i = s[i];
    for (int j = 0; j < kStride; ++j) {
      const int lane = i * kStride + j;
      out[lane] = exp_kernel(gaussian_exponent(s_i, centre[lane], inverse_width[lane]));
    }
  }
}

}  // namespace

double exp_non_positive(double x) { return exp_kernel(x < -708.0 ? -708.0 : x); }

void sin_cos_fast(double x, double& s, double& c) {
  if (!(std::fabs(x) <= 1e5)) {  // large, inf or NaN: the C library (NaN stays NaN)
    model::sin_cos(x, s, c);
    return;
  }
  // x = n pi/2 + y, |y| <= pi/4: pi/2 = P1 + P2 + P2t, P1 and P2 of 33 bits each (so n P1 and
  // n P2 are exact for |n| < 2^20), P2t the rest (fdlibm's e_rem_pio2.c constants).
  constexpr double kInvPio2 = 6.36619772367581382433e-01;
  constexpr double kP1 = 1.57079632673412561417e+00;
  constexpr double kP2 = 6.07710050630396597660e-11;
  constexpr double kP2t = 2.02226624879595063154e-21;
  const double shifted = x * kInvPio2 + kRound;
  const double fn = shifted - kRound;
  const double y = ((x - fn * kP1) - fn * kP2) - fn * kP2t;
  uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const unsigned quadrant = static_cast<unsigned>(bits & 3);  // n mod 4
  // fdlibm's k_sin.c / k_cos.c polynomials on [-pi/4, pi/4] (errors below 2^-58).
  const double z = y * y;
  const double v = z * y;
  const double sr = 8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 +
                              z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
  const double sin_y = y + v * (-1.66666666666666324348e-01 + z * sr);
  const double cr =
      z * (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z;
  const double w = 1.0 - hz;
  const double cos_y = w + (((1.0 - w) - hz) + z * cr);
  switch (quadrant) {
    case 0: s = sin_y; c = cos_y; break;
    case 1: s = cos_y; c = -sin_y; break;
    case 2: s = -sin_y; c = -cos_y; break;
    default: s = -cos_y; c = sin_y; break;
  }
}

void activations(const RbfNetwork& net, double s, std::array<double, kMaxNeurons>& out) {
  for (int j = 0; j < net.neurons; ++j) out[j] = exp_kernel(gaussian_exponent(s, net.centre[j], net.inverse_width[j]));
}

void design_robust(ControllerParams& p, const RobustDesignInputs& in) {
  const Vec3 v0 = paper_reference_speed();
  for (int i = 0; i < 3; ++i) {
    p.gamma(i) *= kRobustRangeMargin * std::max(1.0, in.peak_reference_speed(i) / v0(i));
    // ||psi(0)||^2 of the network: a property of the shape alone (gamma scales c and sigma).
    const RbfNetwork net = make_network(p.shape, p.gamma(i));
    std::array<double, kMaxNeurons> psi{};
    activations(net, 0.0, psi);
    double psi2 = 0.0;
    for (int j = 0; j < net.neurons; ++j) psi2 += psi[j] * psi[j];
    double omega = std::min(kRobustBandwidthRatio * in.velocity_bandwidth, kRobustStepPhase / in.control_period);
    if (in.measurement_latency > 0.0) omega = std::min(omega, kRobustLatencyPhase / in.measurement_latency);
    if (psi2 > 0.0) p.eta(i) = std::min(p.eta(i), omega * omega / psi2);
  }
  p.projection = true;
}

Controller::Controller(const ControllerParams& p)
    : params(p),
      model_inertia(p.inertia_scale * model::inertia_matrix(p.robot)),
      model_inertia_inverse(model_inertia.inverse()),
      torque_map(model_inertia * model::wheel_to_body(p.robot, 0.0).inverse()) {
  for (int i = 0; i < 3; ++i) networks[i] = make_network(p.shape, p.gamma(i));
  lane_stride = p.shape.neurons <= 8 ? 8 : kMaxNeurons;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < networks[i].neurons; ++j) {
      lane_centre[i * lane_stride + j] = networks[i].centre[j];
      lane_inverse_width[i * lane_stride + j] = networks[i].inverse_width[j];
    }
  }
}

namespace {
// Eq. 24 discretised (see the header). kNeurons > 0 fixes the count at compile time so that
// the loops unroll (the paper's 7 neurons); 0 reads it at run time. Same operations in the
// same order either way, so the same bits.
template <int kNeurons>
inline double update_weights_n(std::array<double, kMaxNeurons>& w, int neurons, const double* psi, double s,
                               double eta, double mu, double dt, bool projection) {
  const int n = kNeurons > 0 ? kNeurons : neurons;
  double norm2 = 0.0;
  const double k = dt * eta * s;  // Euler step of w_dot = eta s psi (Eq. 24, inner case)
#pragma GCC unroll 16
  for (int j = 0; j < n; ++j) {
    w[j] += k * psi[j];
    norm2 += w[j] * w[j];
  }
  if (projection && norm2 > mu * mu) {
    // Outside the ball W = {w : ||w|| <= mu}: bring w back radially onto its boundary.
    const double scale = mu / std::sqrt(norm2);
#pragma GCC unroll 16
    for (int j = 0; j < n; ++j) w[j] *= scale;
    return mu;
  }
  return std::sqrt(norm2);
}

// d_hat_i = w_i^T psi_i (Eq. 22), summed in neuron order.
template <int kNeurons>
inline double network_output_n(const std::array<double, kMaxNeurons>& w, int neurons, const double* psi) {
  const int n = kNeurons > 0 ? kNeurons : neurons;
  double d = 0.0;
#pragma GCC unroll 16
  for (int j = 0; j < n; ++j) d += w[j] * psi[j];
  return d;
}
}  // namespace

double update_weights(std::array<double, kMaxNeurons>& w, int neurons, const double* psi, double s, double eta, double mu,
                    double dt, bool projection) {
  return update_weights_n<0>(w, neurons, psi, s, eta, mu, dt, projection);
}

Vec3 torque_to_speed(const TorqueToSpeedParams& p, Vec3& filter_state, const Vec3& torque, double dt) {
  Vec3 rpm;
  if (p.mode == TorqueToSpeedParams::Mode::Gain) {
    rpm = p.gain * torque;
  } else {
    // y_dot = a tau - b y, tau held over dt: exact zero-order-hold solution.
    const double decay = std::exp(-p.filter_pole * dt);
    const Vec3 target = (p.filter_input_gain / p.filter_pole) * torque;
    filter_state = target + (filter_state - target) * decay;
    rpm = filter_state * (p.gain * p.filter_pole / p.filter_input_gain);
  }
  for (int i = 0; i < 3; ++i) rpm(i) = std::clamp(rpm(i), -p.clamp_rpm, p.clamp_rpm);
  return rpm;
}

namespace {
bool finite(const Vec3& v) { return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2)); }

// The law and the update, given `out` with error, error_dot and combined_error filled in.
void compute(const Controller& c, ControllerState& state, const trajectory::ReferencePoint& ref,
             const observer::Estimate& est, double dt, ControllerOutput& out);
}  // namespace

ControllerOutput step(const Controller& c, ControllerState& state,
                      const trajectory::ReferencePoint& ref, const observer::Estimate& est,
                      double dt) {
  // Trust near a robot: nothing non-finite or absurd reaches the weights or the motors.
  // Inputs are checked before the network sees them (so the weights stay finite: with a
  // finite, bounded s every update is finite and the clamp keeps ||w|| <= mu), results
  // after; either failure latches the fault mode, which commands zero from then on.
  ControllerOutput out;
  out.error = est.q - ref.q;  // q~ = q - q_d
  out.error_dot = est.q_dot - ref.q_dot;
  if (!state.fault) {
    const bool inputs_ok = finite(ref.q) && finite(ref.q_dot) && finite(ref.q_ddot) && finite(est.q) &&
                           finite(est.q_dot) && std::isfinite(dt) && dt > 0.0;
    if (inputs_ok) {
      out.combined_error = out.error_dot + c.params.lambda.cwiseProduct(out.error);  // Eq. 20
      const Vec3& s = out.combined_error;
      if (finite(s) && s.cwiseAbs().maxCoeff() <= c.params.combined_error_limit) {
        compute(c, state, ref, est, dt, out);
        if (finite(out.torque) && finite(out.wheel_speed_rpm) && finite(out.d_hat)) return out;
      }
    }
    state.fault = true;
  }
  ControllerOutput fault;
  fault.error = out.error;
  fault.error_dot = out.error_dot;
  fault.fault = true;
  return fault;  // zero torque, zero rpm
}

namespace {
void compute(const Controller& c, ControllerState& state, const trajectory::ReferencePoint& ref,
             const observer::Estimate& est, double dt, ControllerOutput& out) {
  const ControllerParams& p = c.params;

  // psi_i(s_i) of all three networks in one vectorised pass (Fig. 3, Sec. 4.1).
  std::array<double, 3 * kMaxNeurons> psi;
  const int stride = c.lane_stride;
  const bool network = p.kind == ControllerKind::Intelligent || p.kind == ControllerKind::IntelligentRobust;
  if (network) {
    const double* s = out.combined_error.data();
    if (stride == 8) gaussian_lanes<8>(s, c.lane_centre.data(), c.lane_inverse_width.data(), psi.data());
    else gaussian_lanes<kMaxNeurons>(s, c.lane_centre.data(), c.lane_inverse_width.data(), psi.data());
    for (int i = 0; i < 3; ++i) {
      const int n = c.networks[i].neurons;
      const double* psi_i = psi.data() + i * stride;
      out.d_hat(i) = n == 7 ? network_output_n<7>(state.weights[i], n, psi_i)
                            : network_output_n<0>(state.weights[i], n, psi_i);  // Eq. 22
    }
  }

  // f = T_r_dot T_r^-1 q_dot and T_r^-1 = T_r(0)^-1 R(-phi): closed forms of robot_model.hpp.
  const Vec3 f = model::drift_term_fast(est.q_dot);
  if (p.kind == ControllerKind::Pid) {
    // Per-coordinate PID through the same mapping as Eq. 18: tau = M_hat T_r^-1 v.
    const PidParams& g = p.pid;
    out.d_hat = g.ki.cwiseProduct(state.integral);  // the integral action: its estimate of d
    Vec3 v = -g.kp.cwiseProduct(out.error) - out.d_hat - g.kd.cwiseProduct(out.error_dot);
    if (g.feedforward) v += ref.q_ddot - f;
    out.torque = c.torque_map * model::rotate(-est.q(2), v);
    state.integral = (state.integral + dt * out.error).cwiseMax(-g.integral_limit).cwiseMin(g.integral_limit);
    out.torque = out.torque.cwiseMax(-p.torque_limit).cwiseMin(p.torque_limit);
    out.wheel_speed_rpm = torque_to_speed(p.torque_to_speed, state.filter_output, out.torque, dt);
    return;
  }
  if (p.kind == ControllerKind::SlidingMode) {
    // d_hat = K sat(s / phi): the boundary-layer switching term in place of Eq. 22.
    for (int i = 0; i < 3; ++i)
      out.d_hat(i) = p.smc.gain(i) * std::clamp(out.combined_error(i) / p.smc.boundary(i), -1.0, 1.0);
  }
  const Vec3 v = -f - out.d_hat + ref.q_ddot - 2.0 * p.lambda.cwiseProduct(out.error_dot) -
                 p.lambda.cwiseProduct(p.lambda).cwiseProduct(out.error);
  double sin_phi, cos_phi;
  sin_cos_fast(-est.q(2), sin_phi, cos_phi);
  const Vec3 v_body(cos_phi * v(0) - sin_phi * v(1), sin_phi * v(0) + cos_phi * v(1), v(2));  // R(-phi) v
  out.torque = c.torque_map * v_body;  // Eq. 18: M_hat T_r^-1 v

  if (network) {
    for (int i = 0; i < 3; ++i) {
      const int n = c.networks[i].neurons;
      const double* psi_i = psi.data() + i * stride;
      const double s_i = out.combined_error(i);
      out.weight_norm(i) =
          n == 7 ? update_weights_n<7>(state.weights[i], n, psi_i, s_i, p.eta(i), p.weight_bound(i), dt, p.projection)
                 : update_weights_n<0>(state.weights[i], n, psi_i, s_i, p.eta(i), p.weight_bound(i), dt,
                                       p.projection);  // Eq. 24
    }
  }
  out.torque = out.torque.cwiseMax(-p.torque_limit).cwiseMin(p.torque_limit);  // safety bound
  out.wheel_speed_rpm = torque_to_speed(p.torque_to_speed, state.filter_output, out.torque, dt);
}
}  // namespace

}  // namespace omni::control
