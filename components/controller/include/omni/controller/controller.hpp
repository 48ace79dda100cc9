// The paper's controllers (Sec. 3):
//   combined error       s = e_dot + Lambda e                                   (Eq. 20)
//   RBF estimate         d_hat_i = w_i^T psi_i(s_i)                             (Eq. 22)
//   control law          tau = M_hat T_r^-1 (-f - d_hat + q_d_ddot
//                                            - 2 Lambda e_dot - Lambda^2 e)    (Eq. 18)
//   weight update        w_i_dot = eta_i s_i psi_i with projection onto
//                        ||w_i|| <= mu_i                                        (Eq. 24)
// Computed torque ("conventional") is the same law with d_hat = 0.
//
// Two simpler baselines share the law's torque mapping tau = M_hat T_r^-1 v, so that all four
// are compared on the same footing:
//   pid:  v = [q_d_ddot - f] - Kp e - Ki integral(e) - Kd e_dot   (per coordinate; the
//         bracket is the optional feed-forward; the integral is clamped, anti-windup). The
//         integral action Ki integral(e) is reported as its disturbance estimate d_hat.
//   smc:  Eq. 18 with d_hat = K sat(s / phi): sliding-mode control with a boundary layer
//         of width phi on the combined error s of Eq. 20. Inside the layer Eq. 21 becomes
//         s_dot = -(Lambda + K / phi) s + d, so the sampled loop at period dt needs
//         dt (lambda + K / phi) < 2, or it chatters.
//
// Eq. 24 is discretised as one explicit Euler step over the control period followed by a
// radial clamp onto the ball ||w|| <= mu: unlike the tangential projection alone, the clamp
// keeps the bound exactly (the authors' code let an Euler step jump out of the ball and
// never come back, see reference-data/README.md). Inside the ball the update is untouched.
//
// The robust variant ("intelligent_robust", docs/study.md section 6) is the same law, Eq. 18-24
// with the same clamp (the weights stay in ||w|| <= mu whatever s does), whose network range
// gamma and learning rate eta come from the scenario at configure time (design_robust):
//   gamma_i = 4 gamma_i,configured * max(1, v_i / v0_i)
//   eta_i   = min(eta_i,configured, omega_max^2 / ||psi_i(0)||^2),
//   omega_max = min(4 omega_v, 0.5 / L, 1 / dt)
// v_i is the reference's peak speed on coordinate i over the run, v0 the paper circle's
// (r a = 0.5 pi/15 m/s on x and y, a = pi/15 rad/s on phi), for which the paper tuned gamma.
// sqrt(eta ||psi(0)||^2) is the natural frequency of the adaptation loop s -> w -> d_hat -> s
// around s = 0; it is kept below 4x the bandwidth omega_v of the velocity estimate (the
// sliding-mode observer's filter gain; unbounded for the ideal observer), below 0.5 rad of
// phase lag from the measurement's latency L (delay plus half the hold of a slow measurement),
// and below one radian per control period dt.
//
// The torque-to-wheel-speed stage used on the real robot turns tau into motor rpm set
// points: either the memoryless gain the experiment really applied (rpm = K tau), or the
// first-order filter its code meant, with the +-3600 rpm clamp of the robot.
//
// No heap allocation: fixed-capacity arrays, the state in a plain struct.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "omni/observer/observer.hpp"
#include "omni/sim/robot_model.hpp"
#include "omni/trajectory/trajectory.hpp"

namespace omni::control {

using model::Mat3;
using model::Vec3;

constexpr int kMaxNeurons = 16;

enum class ControllerKind { Conventional, Intelligent, Pid, SlidingMode, IntelligentRobust };
const char* kind_name(ControllerKind k);
bool parse_kind(const std::string& name, ControllerKind& out);

// One Gaussian RBF network with a single input s_i (Fig. 3):
//   psi_j(s) = exp(-0.5 ((s - c_j) / sigma_j)^2).
struct RbfNetwork {
  int neurons = 0;
  std::array<double, kMaxNeurons> centre{};
  std::array<double, kMaxNeurons> inverse_width{};  // 1 / sigma_j
};

// Sec. 4.1: c = gamma [-1/2 -1/4 -1/8 0 1/8 1/4 1/2], sigma = gamma [1/3 1/5 1/15 1/30 1/15 1/5 1/3].
struct RbfShape {
  int neurons = 7;
  std::array<double, kMaxNeurons> centre_over_gamma{-0.5, -0.25, -0.125, 0.0, 0.125, 0.25, 0.5};
  std::array<double, kMaxNeurons> width_over_gamma{1.0 / 3, 1.0 / 5, 1.0 / 15, 1.0 / 30,
                                                   1.0 / 15, 1.0 / 5,  1.0 / 3};
};

RbfNetwork make_network(const RbfShape& shape, double gamma);

// exp(x) for x <= 0, accurate to about one ulp (relative error < 4e-16, tested against
// std::exp), written so that the compiler can vectorise it over the neurons: Cody-Waite range
// reduction x = k ln2 + r, |r| <= ln2/2, a degree-13 Taylor polynomial for exp(r), and 2^k
// built from its bits. Below -708 (where exp underflows) it returns exp(-708) ~ 3e-308. The controller's step
// spends most of its time in 21 exponentials; this halves it (docs/performance.md).
double exp_non_positive(double x);

// sin(x) and cos(x) for the law's rotation R(-phi) (Eq. 18), within an ulp of the correctly
// rounded values (tested against std::sin/cos): Cody-Waite reduction by pi/2 in three parts
// (exact products for |x| < 2^19 pi/2) and fdlibm's kernel polynomials on [-pi/4, pi/4].
// Beyond |x| = 1e5, and for inf or NaN, it hands over to the C library. About twice as fast
// as glibc's sincos, which takes some 15 ns of the step.
void sin_cos_fast(double x, double& s, double& c);

// Activations psi(s) into out[0..neurons).
void activations(const RbfNetwork& net, double s, std::array<double, kMaxNeurons>& out);

struct TorqueToSpeedParams {
  enum class Mode { Gain, Filter } mode = Mode::Gain;
  double gain = 1760.1;          // rpm per unit torque: what the experiment applied
  double filter_input_gain = 28.95;  // omega_dot = a tau - b omega (the authors' filter)
  double filter_pole = 1.0;          // b, 1/s
  double clamp_rpm = 3600.0;         // motor set point limit of the Robotino
  // The filter's output is scaled so that its DC gain equals `gain`: the two modes then
  // agree in steady state and differ only by the lag 1/b.
};

struct PidParams {
  Vec3 kp{1.0, 1.0, 1.0};   // Lambda^2 of Eq. 18 with Lambda = 1
  Vec3 ki{0.5, 0.5, 0.5};   // s^3 + Kd s^2 + Kp s + Ki is Hurwitz for Ki < Kp Kd
  Vec3 kd{2.0, 2.0, 2.0};   // 2 Lambda of Eq. 18
  Vec3 integral_limit{10.0, 10.0, 10.0};  // |integral(e)| clamp (m s, m s, rad s): anti-windup
  bool feedforward = true;  // add q_d_ddot - f (as Eq. 18 does)
};

struct SlidingModeControlParams {
  Vec3 gain{1.0, 1.0, 3.0};      // K: above the friction of Sec. 4.1 on the circle (0.5, 0.4, 2.5)
  Vec3 boundary{0.1, 0.1, 0.5};  // phi: boundary layer width on s
};

struct ControllerParams {
  ControllerKind kind = ControllerKind::Intelligent;
  model::RobotParams robot;           // the controller's model of the robot
  double inertia_scale = 1.1;         // M_hat = inertia_scale * M (10 % error, Sec. 4.1)
  Vec3 lambda{1.0, 1.0, 1.0};         // Lambda (Sec. 4.1)
  Vec3 gamma{0.5, 0.5, 3.0};          // network input ranges (Sec. 4.1)
  Vec3 eta{30.0, 30.0, 35.0};         // learning rates (Sec. 4.1)
  Vec3 weight_bound{10.0, 10.0, 10.0};  // mu_i of Eq. 24 (not given by the paper; see README)
  bool projection = true;             // false: plain w_dot = eta s psi (no bound)
  RbfShape shape;
  PidParams pid;
  SlidingModeControlParams smc;
  TorqueToSpeedParams torque_to_speed;
  // Safety bounds (trust near a robot): every wheel torque is clamped to +-torque_limit
  // (N m; the paper's scenario peaks at 0.24), and a combined error beyond
  // combined_error_limit, or any non-finite input or result, latches the fault mode.
  double torque_limit = 10.0;
  double combined_error_limit = 1e6;
  // Delay compensation (the controller component, realtime; docs/robot.md): the law sees
  // the pose predicted from its acquisition stamp to the step's time plus prediction_lead
  // (delay_predictor.hpp). Off by default; lockstep poses are stamped with their step's
  // time (age 0) and their lead (auto) is 0.
  bool predict_by_age = false;
  double max_prediction = 0.5;   // s
  double prediction_gear_ratio = 16.0;  // motor rpm per wheel rpm (the Robotino's)
  double prediction_motor_lag = 0.1;    // s
  double prediction_lead = -1.0;  // s beyond the step's time (the command's own way to the robot);
                                  // negative: the 10th percentile of the poses' ages (the link's one way)
};

// n neurons with centres evenly spaced over [-1/2, 1/2] (times gamma, the paper's span) and
// widths width_factor times the spacing (n = 1: one neuron at 0 of width width_factor / 2).
RbfShape even_shape(int neurons, double width_factor);

// What design_robust() reads from the scenario.
struct RobustDesignInputs {
  Vec3 peak_reference_speed = Vec3::Zero();  // max over the run of |q_d_dot_i| (m/s, m/s, rad/s)
  double velocity_bandwidth = 1e308;         // omega_v, rad/s (1e308: the ideal observer)
  double measurement_latency = 0.0;          // L, s: delay + (hold - 1) / 2 control periods
  double control_period = 0.1;               // dt, s
};
// The paper circle's speeds v0 (Sec. 4.1), at which the paper's gamma was tuned.
inline Vec3 paper_reference_speed() { return Vec3(0.5 * 0.20943951023931953, 0.5 * 0.20943951023931953, 0.20943951023931953); }
constexpr double kRobustRangeMargin = 4.0;      // gamma 4x the configured range at the paper's speed
constexpr double kRobustBandwidthRatio = 4.0;   // adaptation at most 4x omega_v
constexpr double kRobustLatencyPhase = 0.5;     // rad of lag at the adaptation's frequency
constexpr double kRobustStepPhase = 1.0;        // rad per control period
// Sets p.gamma and p.eta by the rule above (p.kind must be IntelligentRobust; projection is
// forced on). The result depends only on `in` and on p's configured gamma, eta and shape.
void design_robust(ControllerParams& p, const RobustDesignInputs& in);

// Constants derived once from the parameters.
struct Controller {
  ControllerParams params;
  Mat3 model_inertia;           // M_hat
  Mat3 model_inertia_inverse;   // M_hat^-1
  Mat3 torque_map;              // M_hat T_r(0)^-1: tau = torque_map R(-phi) v (Eq. 18)
  std::array<RbfNetwork, 3> networks;
  // The three networks laid out side by side for one vectorised pass (controller.cpp):
  // network i's neuron j at lane i * lane_stride + j; unused lanes have inverse width 0.
  int lane_stride = 8;
  std::array<double, 3 * kMaxNeurons> lane_centre{};
  std::array<double, 3 * kMaxNeurons> lane_inverse_width{};
  explicit Controller(const ControllerParams& p);
};

struct ControllerState {
  std::array<std::array<double, kMaxNeurons>, 3> weights{};  // w_i, start at zero (Sec. 4.1)
  Vec3 filter_output = Vec3::Zero();                         // torque-to-speed filter state
  Vec3 integral = Vec3::Zero();                              // PID: integral of e
  bool fault = false;  // latched: a non-finite or out-of-range value was met; commands zero
};

struct ControllerOutput {
  Vec3 error = Vec3::Zero();        // q~ = q - q_d
  Vec3 error_dot = Vec3::Zero();    // q~_dot
  Vec3 combined_error = Vec3::Zero();  // s (Eq. 20)
  Vec3 d_hat = Vec3::Zero();        // Eq. 22 (zero for computed torque)
  Vec3 torque = Vec3::Zero();       // Eq. 18
  Vec3 wheel_speed_rpm = Vec3::Zero();  // motor set points after the torque-to-speed stage
  Vec3 weight_norm = Vec3::Zero();  // ||w_i|| after the update
  bool fault = false;               // the controller is in fault mode: torque and rpm are zero
};

// One control period: law with the current weights, then the weight update for the next.
ControllerOutput step(const Controller& c, ControllerState& state,
                      const trajectory::ReferencePoint& ref, const observer::Estimate& est,
                      double dt);

// Eq. 24 discretised: w <- w + dt eta s psi, then radial clamp to ||w|| <= mu.
// Returns ||w|| after the update.
double update_weights(std::array<double, kMaxNeurons>& w, int neurons, const double* psi, double s, double eta, double mu,
                    double dt, bool projection);

// The torque-to-wheel-speed stage (per wheel).
Vec3 torque_to_speed(const TorqueToSpeedParams& p, Vec3& filter_state, const Vec3& torque, double dt);

}  // namespace omni::control
