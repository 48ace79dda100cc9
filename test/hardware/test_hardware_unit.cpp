// The hardware boundary without DDS: the rpm <-> body velocity conversion against the
// appendix, the motion limits, the parsers, the phi unwrapper, the mock, the launch files;
// and the Robotino REST bridge against the emulator over real HTTP on 127.0.0.1, one
// injected fault at a time, each with its documented reaction and count.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "omni/hardware/hardware_interface.hpp"
#include "omni/hardware/move_to_start.hpp"
#include "omni/hardware/robotino_emulator.hpp"
#include "omni/hardware/robotino_kinematics.hpp"
#include "omni/hardware/robotino_rest.hpp"

// Last: it pulls in <resolv.h>, whose _res macro breaks Eigen's headers.
#include <httplib.h>

using namespace omni;
using namespace omni::hardware;
using namespace std::chrono_literals;

namespace {

// T_r(phi) exactly as printed in the paper's appendix (Eqs. 29-37), written out here
// independently of the library.
model::Mat3 appendix_T_r(double phi) {
  const double r = 0.051, l = 0.294, b = M_PI / 3.0;
  const double den = std::cos(2 * b) - 1, cb1 = std::cos(b) + 1;
  model::Mat3 t;
  t << r * (std::sin(b - phi) + std::sin(phi)) / den, r * std::sin(phi) / cb1, r * (std::sin(phi) - std::sin(b + phi)) / den,
      r * (std::cos(b - phi) - std::cos(phi)) / den, -r * std::cos(phi) / cb1, r * (std::cos(b + phi) - std::cos(phi)) / den,
      r / (2 * l * cb1), r * std::cos(b) / (l * cb1), r / (2 * l * cb1);
  return t;
}

Vec3 rotate_by(double a, const Vec3& v) {
  return Vec3(std::cos(a) * v(0) - std::sin(a) * v(1), std::sin(a) * v(0) + std::cos(a) * v(1), v(2));
}

template <class F>
bool eventually(F f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return f();
}

struct Cmd {
  double mono, t;
  Vec3 v;
};
std::vector<Cmd> read_commands(const std::string& path) {
  std::vector<Cmd> out;
  std::ifstream in(path);
  std::string kind;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    ls >> kind;
    if (kind != "cmd") continue;
    Cmd c;
    ls >> c.mono >> c.t >> c.v(0) >> c.v(1) >> c.v(2);
    out.push_back(c);
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------ conversion
namespace {
std::string read_all(const char* command) {
  std::string out;
  if (std::FILE* p = ::popen(command, "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}
bool mapped(const std::string& name) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line))
    if (line.find(name) != std::string::npos) return true;
  return false;
}
}  // namespace

// The HTTP code is a module loaded on demand (components/bridges/src/http_backend.hpp):
// `omni` does not link cpp-httplib, and the module comes in with the first emulator.
TEST(HttpModule, OmniDoesNotLinkHttplibAndTheModuleLoadsOnDemand) {
  const std::string libs = read_all("ldd " OMNI_BIN);
  ASSERT_NE(libs.find("libfastrtps"), std::string::npos) << libs;  // ldd worked
  EXPECT_EQ(libs.find("httplib"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("omni_robotino_http"), std::string::npos) << libs;
  EmulatorConfig ec;
  RobotinoEmulator emulator(ec);
  EXPECT_TRUE(mapped("libomni_robotino_http.so"));
  std::string error;
  ASSERT_TRUE(emulator.start(&error)) << error;
  EXPECT_GT(emulator.port(), 0);
  emulator.stop();
}

TEST(Conversion, RpmToRobotVelocityIsEq10RotatedIntoTheRobotFrame) {
  DriveKinematics k;
  for (double phi : {0.0, 0.4, -1.3, 2.9, 7.0}) {
    for (const Vec3& rpm : {Vec3(1000, 0, 0), Vec3(0, -2500, 0), Vec3(300, 1200, -3000), Vec3(-3600, 3600, 17)}) {
      const Vec3 omega = rpm / 16.0 * (2 * M_PI / 60.0);  // through the 16:1 gearbox, rad/s
      const Vec3 q_dot = appendix_T_r(phi) * omega;        // Eq. 10, inertial frame
      const Vec3 expected = rotate_by(-phi, q_dot);
      const Vec3 v = rpm_to_robot_velocity(k, rpm, phi);
      EXPECT_LT((v - expected).norm(), 1e-12) << "phi " << phi << " rpm " << rpm.transpose();
      // ... and back: the inverse of the appendix matrix.
      const Vec3 back = robot_velocity_to_rpm(k, v, phi);
      EXPECT_LT((back - rpm).norm(), 1e-8) << "phi " << phi;
      const Vec3 direct = appendix_T_r(phi).inverse() * rotate_by(phi, v) * 16.0 * 60.0 / (2 * M_PI);
      EXPECT_LT((back - direct).norm(), 1e-8);
    }
  }
}

TEST(Conversion, PhysicalSanity) {
  DriveKinematics k;
  // Equal wheel speeds turn the robot on the spot: phi_dot = r omega / l.
  const Vec3 v = rpm_to_robot_velocity(k, Vec3(1600, 1600, 1600), 0.3);
  const double omega_wheel = 100.0 * 2 * M_PI / 60.0;
  EXPECT_NEAR(v(0), 0.0, 1e-12);
  EXPECT_NEAR(v(1), 0.0, 1e-12);
  EXPECT_NEAR(v(2), 0.051 * omega_wheel / 0.294, 1e-12);
  // The robot-frame velocity does not depend on the heading (T_r(phi) = R(phi) T_r(0)).
  const Vec3 rpm(500, -1200, 2200);
  EXPECT_LT((rpm_to_robot_velocity(k, rpm, 0.0) - rpm_to_robot_velocity(k, rpm, 2.2)).norm(), 1e-12);
  // Set points beyond the +-3600 rpm clamp are clamped, as on the robot.
  EXPECT_LT((rpm_to_robot_velocity(k, Vec3(9000, -9000, 100), 0.0) -
             rpm_to_robot_velocity(k, Vec3(3600, -3600, 100), 0.0)).norm(), 1e-12);
}

TEST(Limits, SpeedAndAccelerationAreEnforced) {
  MotionLimits l;  // 0.3 m/s, 1 rad/s, 0.5 m/s^2, 2 rad/s^2
  bool limited = false;
  // Speed: the xy vector is scaled (direction kept), omega clipped.
  Vec3 v = limit_velocity(l, Vec3(3.0, 4.0, -5.0), Vec3(3.0, 4.0, -5.0) * 0.06, 0.0, &limited);
  EXPECT_TRUE(limited);
  EXPECT_NEAR(std::hypot(v(0), v(1)), 0.3, 1e-12);
  EXPECT_NEAR(v(0) / v(1), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(v(2), -1.0);
  // Acceleration: from rest, 0.05 s allows 0.025 m/s and 0.1 rad/s.
  v = limit_velocity(l, Vec3(0.2, 0.0, 0.8), Vec3::Zero(), 0.05, &limited);
  EXPECT_TRUE(limited);
  EXPECT_NEAR(v(0), 0.025, 1e-12);
  EXPECT_NEAR(v(2), 0.1, 1e-12);
  // Inside every limit nothing changes.
  v = limit_velocity(l, Vec3(0.1, 0.01, 0.2), Vec3(0.1, 0.0, 0.2), 0.05, &limited);
  EXPECT_FALSE(limited);
  EXPECT_DOUBLE_EQ(v(1), 0.01);
}

// ------------------------------------------------------------------ parsing, unwrap, mock
TEST(Parsing, OdometryBumperDistances) {
  OdometryReading o;
  bool nf = false;
  EXPECT_TRUE(parse_odometry("[1.5, -2, 3.1, 0.1, 0.2, 0.3, 42]", &o, &nf));
  EXPECT_EQ(o.seq, 42u);
  EXPECT_DOUBLE_EQ(o.y, -2.0);
  EXPECT_FALSE(parse_odometry("[1.5, -2, 3.1, 0.1, 0.2, 0.3]", &o, &nf));  // wrong length
  EXPECT_FALSE(nf);
  EXPECT_FALSE(parse_odometry("[1.5, -2, 3.1, 0.1, 0.2, 0.3, 4", &o, &nf));  // malformed
  EXPECT_FALSE(parse_odometry("{\"x\": 1}", &o, &nf));
  EXPECT_FALSE(parse_odometry("[1, 2, \"3\", 4, 5, 6, 7]", &o, &nf));
  EXPECT_FALSE(parse_odometry("[1, 2, 3, 4, 5, 6, 7.5]", &o, &nf));  // a counter is whole
  EXPECT_FALSE(parse_odometry("", &o, &nf));
  EXPECT_FALSE(parse_odometry("[null, 2, 3, 4, 5, 6, 7]", &o, &nf));  // NaN serialises as null
  EXPECT_TRUE(nf);
  EXPECT_FALSE(parse_odometry("[1e999, 2, 3, 4, 5, 6, 7]", &o, &nf));  // out of range: refused
  bool pressed = true;
  EXPECT_TRUE(parse_bumper("{\"value\": false}", &pressed));
  EXPECT_FALSE(pressed);
  EXPECT_FALSE(parse_bumper("{\"value\": 1}", &pressed));
  EXPECT_FALSE(parse_bumper("[true]", &pressed));
  std::vector<double> d;
  EXPECT_TRUE(parse_distances("[0.1,0.2,0.3,0.4,0.41,0.41,0.41,0.41,0.05]", &d, &nf));
  EXPECT_DOUBLE_EQ(d[8], 0.05);
  EXPECT_FALSE(parse_distances("[0.1,0.2]", &d, &nf));
}

TEST(Unwrap, JumpsOfMoreThanPiAreWraps) {
  AngleUnwrapper u;
  double last = 0;
  // A robot turning at 0.7 rad per sample through +-pi several times.
  for (int i = 0; i < 40; ++i) {
    const double truth = 0.2 + 0.7 * i;
    last = u(std::remainder(truth, 2 * M_PI));
    EXPECT_NEAR(last, truth, 1e-9) << i;
  }
  AngleUnwrapper down;
  for (int i = 0; i < 40; ++i) EXPECT_NEAR(down(std::remainder(-0.5 * i, 2 * M_PI)), -0.5 * i, 1e-9);
}

TEST(Mock, ReadWriteActivateAndFaults) {
  DriveKinematics k;
  MockHardware mock([k](const Vec3& rpm) { return rpm_to_robot_velocity(k, rpm, 0.0); });
  EXPECT_FALSE(mock.read(0.0).valid);  // inactive
  mock.refuse_activation(true);
  std::string error;
  EXPECT_FALSE(mock.activate(&error));
  EXPECT_FALSE(error.empty());
  mock.refuse_activation(false);
  ASSERT_TRUE(mock.activate(&error));
  const Vec3 rpm = robot_velocity_to_rpm(k, Vec3(0.1, 0.0, 0.0), 0.0);
  mock.write({rpm, Vec3::Zero(), false});
  mock.read(0.0);
  const PoseSample s = mock.read(2.0);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.q(0), 0.2, 1e-9);
  mock.raise_fault(Fault::Bumper);
  EXPECT_EQ(mock.status().fault, Fault::Bumper);
  mock.write({rpm, Vec3::Zero(), false});  // ignored while the fault is latched
  EXPECT_EQ(mock.velocity().norm(), 0.0);
  mock.reset_fault();
  mock.write({rpm, Vec3::Zero(), false});
  EXPECT_GT(mock.velocity().norm(), 0.0);
  mock.fail_next_reads(1);
  EXPECT_FALSE(mock.read(3.0).valid);
  EXPECT_TRUE(mock.read(3.1).valid);
}

TEST(EmulatorFaults, SpecsParseAndBadOnesAreRefused) {
  const auto f = parse_emulator_fault("status500:odometry:3@10.5");
  EXPECT_EQ(f.kind, "status500");
  EXPECT_EQ(f.count, 3);
  EXPECT_DOUBLE_EQ(f.at, 10.5);
  EXPECT_EQ(parse_emulator_fault("bumper@2").kind, "bumper");
  for (const char* bad : {"explode", "nan:wheels", "drop:odometry:0", "drop:odometry:x", "latency@soon", "drop:a:1:2"})
    EXPECT_THROW(parse_emulator_fault(bad), std::invalid_argument) << bad;
}

// ------------------------------------------------------------------ move-to-start
TEST(MoveToStart, PlannedPathIsMinimumJerkWithinItsLimits) {
  MoveToStartParams p;  // 0.1 m/s, 0.3 rad/s, 0.2 m/s^2, 0.6 rad/s^2
  const Vec3 from(0.2, -0.3, 0.4), to(0.5, 0.0, M_PI / 2);
  const MoveToStart m(p, from, to);
  ASSERT_GT(m.duration(), 0.0);
  EXPECT_EQ(m.pose(0.0), from);
  EXPECT_EQ(m.pose(m.duration()), to);
  EXPECT_EQ(m.velocity(0.0), Vec3::Zero());
  EXPECT_EQ(m.velocity(m.duration()), Vec3::Zero());
  // The velocity is the derivative of the pose; peaks below the limits; at mid-way the
  // minimum-jerk speed is 1.875 D / T.
  double peak_speed = 0, peak_rate = 0, peak_accel = 0;
  const double h = 1e-4;
  for (double t = h; t < m.duration() - h; t += m.duration() / 500) {
    const Vec3 numeric = (m.pose(t + h) - m.pose(t - h)) / (2 * h);
    EXPECT_NEAR((numeric - m.velocity(t)).norm(), 0.0, 1e-6) << t;
    peak_speed = std::max(peak_speed, std::hypot(m.velocity(t)(0), m.velocity(t)(1)));
    peak_rate = std::max(peak_rate, std::abs(m.velocity(t)(2)));
    const Vec3 a = (m.velocity(t + h) - m.velocity(t - h)) / (2 * h);
    peak_accel = std::max(peak_accel, std::hypot(a(0), a(1)));
  }
  EXPECT_LE(peak_speed, p.max_speed);
  EXPECT_LE(peak_rate, p.max_rate);
  EXPECT_LE(peak_accel, p.max_accel * 1.001);
  const Vec3 mid = m.velocity(m.duration() / 2);
  EXPECT_NEAR(std::hypot(mid(0), mid(1)), 1.875 * std::hypot(0.3, 0.3) / m.duration(), 1e-12);
  // One limit is the binding one: the plan is not slower than it needs to be (0.8 margin).
  EXPECT_NEAR(std::max(peak_speed / p.max_speed, peak_rate / p.max_rate), 0.8, 0.01);
  // Already there: nothing to do.
  EXPECT_EQ(MoveToStart(p, to, to).duration(), 0.0);
  EXPECT_TRUE(MoveToStart(p, to, to).arrived(to));
}

TEST(MoveToStart, ClosedLoopArrivesWithinToleranceUnderTheLimits) {
  // A robot that realises each command with a first-order lag (0.1 s) and 20 % less speed
  // than asked (friction), sampled at 20 Hz: the correction makes up for it.
  MoveToStartParams p;
  const Vec3 from(0.9, 0.35, 2.3), to(0.5, 0.0, M_PI / 2);
  const MoveToStart m(p, from, to);
  Vec3 q = from, v = Vec3::Zero();
  double t = 0, max_speed = 0, max_rate = 0;
  const double dt = 0.05;
  while (t < 60 && !(t >= m.duration() && m.arrived(q))) {
    const Vec3 cmd = m.command(t, q);
    max_speed = std::max(max_speed, std::hypot(cmd(0), cmd(1)));
    max_rate = std::max(max_rate, std::abs(cmd(2)));
    for (int i = 0; i < 50; ++i) {
      v += (0.8 * cmd - v) * (dt / 50 / 0.1);
      q += v * (dt / 50);
    }
    t += dt;
  }
  EXPECT_TRUE(m.arrived(q)) << q.transpose();
  EXPECT_LT(t, m.duration() + 5.0);
  EXPECT_LE(max_speed, p.max_speed + 1e-12);
  EXPECT_LE(max_rate, p.max_rate + 1e-12);
  EXPECT_LT(std::hypot(q(0) - to(0), q(1) - to(1)), p.tolerance);
  // Far off the path (pushed away), the command is still clamped.
  const Vec3 c = m.command(1.0, Vec3(5.0, 5.0, -3.0));
  EXPECT_NEAR(std::hypot(c(0), c(1)), p.max_speed, 1e-12);
  EXPECT_NEAR(std::abs(c(2)), p.max_rate, 1e-12);
}

// ------------------------------------------------------------------ launch files
TEST(LaunchFiles, RobotAndSimDifferOnlyInThePlantProcess) {
  const YAML::Node sim = YAML::LoadFile(std::string(OMNI_SOURCE_DIR) + "/bringup/sim_realtime.yaml");
  const YAML::Node robot = YAML::LoadFile(std::string(OMNI_SOURCE_DIR) + "/bringup/robot_realtime.yaml");
  EXPECT_EQ(YAML::Dump(sim["arguments"]), YAML::Dump(robot["arguments"]));
  ASSERT_EQ(sim["processes"].size(), robot["processes"].size());
  std::vector<size_t> differing;
  for (size_t i = 0; i < sim["processes"].size(); ++i)
    if (YAML::Dump(sim["processes"][i]) != YAML::Dump(robot["processes"][i])) differing.push_back(i);
  ASSERT_EQ(differing.size(), 1u);
  const YAML::Node s = sim["processes"][differing[0]], r = robot["processes"][differing[0]];
  EXPECT_EQ(s["plugin"].as<std::string>(), "plant");
  EXPECT_EQ(r["plugin"].as<std::string>(), "robot_bridge");
  for (const char* key : {"name", "type", "namespace", "parameters"})
    EXPECT_EQ(YAML::Dump(s[key]), YAML::Dump(r[key])) << key;
}

// ------------------------------------------------------------------ the REST bridge against the emulator
namespace {
struct Rig {
  explicit Rig(const std::string& name, double scale = 1.0,
               const std::function<void(EmulatorConfig&, RobotinoRestConfig&)>& tweak = nullptr) {
    log = ::testing::TempDir() + "omni_hw_" + name + "_" + std::to_string(::getpid()) + ".log";
    EmulatorConfig ec;
    ec.time_scale = scale;
    ec.command_log = log;
    RobotinoRestConfig rc;
    rc.time_scale = scale;
    rc.command_timeout = 0.3;
    if (tweak) tweak(ec, rc);
    emulator = std::make_unique<RobotinoEmulator>(ec);
    std::string error;
    if (!emulator->start(&error)) ADD_FAILURE() << error;
    rc.port = emulator->port();
    bridge = std::make_unique<RobotinoRest>(rc);
    if (!bridge->activate(&error)) ADD_FAILURE() << error;
  }
  ~Rig() {
    bridge.reset();
    emulator.reset();
    std::remove(log.c_str());
  }
  void drive(const Vec3& robot_velocity) {
    bridge->write({robot_velocity_to_rpm(DriveKinematics{}, robot_velocity, 0.0), Vec3::Zero(), false});
  }
  // Keeps commanding (as the controller does every period) for `d`.
  void keep_driving(const Vec3& v, std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      drive(v);
      std::this_thread::sleep_for(20ms);
    }
  }
  void inject(const std::string& spec, double latency_ms = 300.0) {
    auto f = parse_emulator_fault(spec);
    f.latency_ms = latency_ms;
    emulator->inject(f);
  }
  std::vector<Cmd> commands() const { return read_commands(log); }
  Vec3 last_command() const {
    const auto c = commands();
    return c.empty() ? Vec3::Constant(NAN) : c.back().v;
  }
  std::string log;
  std::unique_ptr<RobotinoEmulator> emulator;
  std::unique_ptr<RobotinoRest> bridge;
};
const Vec3 kSlow(0.1, 0.0, 0.2);
}  // namespace

TEST(RestBridge, DrivesReadsAndResendsBetweenControlUpdates) {
  Rig rig("drive");
  rig.drive(kSlow);  // one command only ...
  std::this_thread::sleep_for(250ms);
  // ... is re-sent at 20 Hz: several POSTs, the latest at the (acceleration-limited) target.
  rig.keep_driving(kSlow, 400ms);
  const auto c = rig.commands();
  EXPECT_GE(c.size(), 10u);
  EXPECT_NEAR(c.back().v(0), 0.1, 1e-9);
  const PoseSample s = rig.bridge->read(0.0);
  EXPECT_TRUE(s.valid);
  EXPECT_GT(s.q(0), 0.01);  // the emulated robot moved forward
  EXPECT_FALSE(rig.bridge->read(0.0).valid) << "the same odometry sample must not be used twice";
  EXPECT_EQ(rig.bridge->status().fault, Fault::None);
}

TEST(RestBridge, WatchdogZeroesWithoutFreshCommands) {
  Rig rig("watchdog");
  rig.keep_driving(kSlow, 300ms);
  const auto stopped_writing = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return rig.last_command() == Vec3::Zero(); }, 1000ms));
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped_writing).count();
  EXPECT_GE(after, 0.25);  // not before the command timeout (0.3 s) ...
  EXPECT_LT(after, 0.6);   // ... and soon after it
  EXPECT_EQ(rig.bridge->status().fault, Fault::None);  // the watchdog does not latch
  rig.keep_driving(kSlow, 300ms);
  EXPECT_GT(rig.last_command().norm(), 0.0);
}

TEST(RestBridge, LatencySpikeIsATimeoutCountedWithoutStopping) {
  Rig rig("latency");
  rig.keep_driving(kSlow, 200ms);
  rig.inject("latency:odometry:1", 300.0);  // > the 100 ms request timeout
  rig.keep_driving(kSlow, 600ms);
  const auto st = rig.bridge->status();
  EXPECT_EQ(st.timeouts, 1u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None);
  EXPECT_GT(rig.last_command().norm(), 0.0);  // drive commands go on (their own thread)
}

// One command, as the controller sends one every period; whether the communication fault
// is latched now.
bool drives_into_a_latch(Rig& rig) {
  rig.drive(kSlow);
  return rig.bridge->status().fault == Fault::Communication;
}

// A lossy link: each lost segment waits a TCP retransmission (>= 200 ms), longer than the
// request timeout (100 ms here), so a few timeouts can come in a row with the robot there.
// They are counted; the fault latches only after link_loss_ms (500 ms) without an answer.
// (Here the other endpoints answer meanwhile, too.)
TEST(RestBridge, TimeoutsInARowWithinLinkLossAreCountedWithoutLatching) {
  Rig rig("lossy");
  rig.keep_driving(kSlow, 200ms);
  rig.inject("latency:odometry:6", 300.0);  // the next six odometry GETs (both connections): timeouts
  rig.keep_driving(kSlow, 800ms);
  const auto st = rig.bridge->status();
  EXPECT_EQ(st.timeouts, 6u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None) << st.summary();
  EXPECT_FALSE(st.link_down) << st.summary();
  EXPECT_GT(rig.last_command().norm(), 0.0);
}

// Timeouts on every endpoint: the link is down. The fault latches once nothing at all was
// answered for link_loss_ms (500 ms), and no later than the one-endpoint bound (2 s).
TEST(RestBridge, TimeoutsEverywhereLatchTheCommunicationFaultAfterLinkLoss) {
  Rig rig("lossy_all");
  rig.keep_driving(kSlow, 200ms);
  const auto injected = std::chrono::steady_clock::now();
  for (const char* e : {"odometry", "omnidrive", "bumper", "distancesensorarray"})
    rig.inject(std::string("latency:") + e + ":1000", 1500.0);  // beyond the 1 s ceiling: every call times out
  ASSERT_TRUE(eventually([&] { return drives_into_a_latch(rig); }, 4000ms)) << rig.bridge->status().summary();
  const auto latched = std::chrono::steady_clock::now();
  const auto st = rig.bridge->status();
  // Not before 500 ms after the first timeout, which came 100 ms after its request was sent.
  EXPECT_GE(latched - injected, 550ms) << st.summary();
  EXPECT_LT(latched - injected, 2000ms) << st.summary();
  EXPECT_TRUE(st.link_down) << st.summary();
}

// Timeouts on one endpoint while the others answer: that endpoint is down (not the link).
// The fault latches after endpoint_loss_ms (2 s) without an answer on it.
TEST(RestBridge, TimeoutsOnOneEndpointLatchTheCommunicationFaultAfterEndpointLoss) {
  Rig rig("lossy_one");
  rig.keep_driving(kSlow, 200ms);
  const auto injected = std::chrono::steady_clock::now();
  rig.inject("latency:odometry:1000", 300.0);  // every odometry GET times out from now on
  ASSERT_TRUE(eventually([&] { return drives_into_a_latch(rig); }, 5000ms)) << rig.bridge->status().summary();
  const auto latched = std::chrono::steady_clock::now();
  const auto st = rig.bridge->status();
  EXPECT_GE(latched - injected, 2050ms) << st.summary();
  EXPECT_GE(st.timeouts, 10u) << st.summary();
  EXPECT_TRUE(st.link_down) << st.summary();
  rig.keep_driving(kSlow, 200ms);
  EXPECT_EQ(rig.last_command(), Vec3::Zero()) << "latched: the robot is stopped";
}

TEST(RestBridge, DroppedReplyIsCountedAndLeavesASeqGap) {
  Rig rig("drop");
  rig.keep_driving(kSlow, 200ms);
  rig.inject("drop:odometry:1", 250.0);
  rig.keep_driving(kSlow, 600ms);
  const auto st = rig.bridge->status();
  EXPECT_EQ(st.timeouts, 1u) << st.summary();
  EXPECT_EQ(st.seq_gaps, 1u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None);
}

TEST(RestBridge, BadAnswersAreCountedNeverUsed) {
  Rig rig("bad");
  rig.keep_driving(kSlow, 200ms);
  rig.inject("status500:odometry:1");
  rig.keep_driving(kSlow, 150ms);
  rig.inject("malformed:odometry:1");
  rig.keep_driving(kSlow, 150ms);
  rig.inject("wrong_length:odometry:1");
  rig.keep_driving(kSlow, 150ms);
  rig.inject("nan:odometry:1");
  rig.keep_driving(kSlow, 150ms);
  rig.inject("malformed:distancesensorarray:1");
  rig.keep_driving(kSlow, 150ms);
  const auto st = rig.bridge->status();
  EXPECT_EQ(st.http_errors, 1u) << st.summary();
  EXPECT_EQ(st.malformed, 3u) << st.summary();
  EXPECT_EQ(st.non_finite, 1u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None) << "isolated bad answers must not stop the robot";
  // Nothing bad was used: every pose read is finite.
  const PoseSample s = rig.bridge->read(0.0);
  EXPECT_TRUE(s.q.allFinite());
}

TEST(RestBridge, RepeatedFailuresStopAndLatch) {
  Rig rig("repeated");
  rig.keep_driving(kSlow, 200ms);
  rig.inject("status500:odometry:5");
  ASSERT_TRUE(eventually([&] { return rig.bridge->status().fault == Fault::Communication; }, 2000ms));
  rig.keep_driving(kSlow, 200ms);  // the controller keeps asking: ignored while latched
  EXPECT_EQ(rig.last_command(), Vec3::Zero());
  EXPECT_GE(rig.bridge->status().http_errors, 3u);
  rig.bridge->reset_fault();
  std::this_thread::sleep_for(200ms);  // the remaining 500s pass
  rig.bridge->reset_fault();
  rig.keep_driving(kSlow, 300ms);
  EXPECT_GT(rig.last_command().norm(), 0.0);
}

TEST(RestBridge, BumperStopsAndLatchesUntilReset) {
  Rig rig("bumper");
  rig.keep_driving(kSlow, 200ms);
  EmulatorFault bump;
  bump.kind = "bumper";
  bump.at = rig.emulator->robot_time();  // pressed now, for half a second
  bump.duration = 0.5;
  rig.emulator->inject(bump);
  ASSERT_TRUE(eventually([&] { return rig.bridge->status().fault == Fault::Bumper; }, 1000ms));
  std::this_thread::sleep_for(60ms);
  EXPECT_EQ(rig.last_command(), Vec3::Zero());
  rig.keep_driving(kSlow, 700ms);  // bumper released, still latched
  EXPECT_EQ(rig.last_command(), Vec3::Zero());
  EXPECT_EQ(rig.bridge->status().fault, Fault::Bumper);
  rig.bridge->reset_fault();
  rig.keep_driving(kSlow, 300ms);
  EXPECT_GT(rig.last_command().norm(), 0.0);
}

TEST(RestBridge, ObstacleAndEmergencyStop) {
  Rig rig("obstacle");
  rig.keep_driving(kSlow, 200ms);
  EmulatorFault near;
  near.kind = "obstacle";
  near.value = 0.02;  // below min_distance 0.05
  near.duration = 1e9;
  rig.emulator->inject(near);
  ASSERT_TRUE(eventually([&] { return rig.bridge->status().fault == Fault::Obstacle; }, 1000ms));
  std::this_thread::sleep_for(60ms);
  EXPECT_EQ(rig.last_command(), Vec3::Zero());

  Rig rig2("estop");
  rig2.keep_driving(kSlow, 200ms);
  const auto before = rig2.commands().size();
  rig2.bridge->raise_fault(Fault::EmergencyStop);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(eventually([&] { return rig2.last_command() == Vec3::Zero(); }, 500ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 100ms) << "an emergency stop goes out at once";
  EXPECT_GT(rig2.commands().size(), before);
  rig2.keep_driving(kSlow, 200ms);
  EXPECT_EQ(rig2.last_command(), Vec3::Zero());
  // Deactivate/activate clears the latch, like reset_fault.
  rig2.bridge->deactivate();
  EXPECT_EQ(rig2.last_command(), Vec3::Zero());
  std::string error;
  ASSERT_TRUE(rig2.bridge->activate(&error)) << error;
  EXPECT_EQ(rig2.bridge->status().fault, Fault::None);
  rig2.keep_driving(kSlow, 300ms);
  EXPECT_GT(rig2.last_command().norm(), 0.0);
}

TEST(RestBridge, VelocityAndAccelerationLimitsHold) {
  Rig rig("limits");
  // The controller asks for the clamp on every wheel in a pattern that means ~1 m/s.
  const Vec3 greedy(3600, -3600, 0);
  const auto end = std::chrono::steady_clock::now() + 1500ms;
  while (std::chrono::steady_clock::now() < end) {
    rig.bridge->write({greedy, Vec3::Zero(), false});
    std::this_thread::sleep_for(20ms);
  }
  const auto c = rig.commands();
  ASSERT_GT(c.size(), 20u);
  const MotionLimits l;
  double top = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    top = std::max(top, std::hypot(c[i].v(0), c[i].v(1)));
    EXPECT_LE(std::hypot(c[i].v(0), c[i].v(1)), l.max_linear_speed + 1e-9);
    EXPECT_LE(std::abs(c[i].v(2)), l.max_angular_speed + 1e-9);
    if (i == 0) continue;
    // Between two commands the change is bounded by the acceleration limit over the
    // time between them (plus 50 ms of delivery jitter).
    const double dt = c[i].t - c[i - 1].t + 0.05;
    EXPECT_LE((c[i].v.head<2>() - c[i - 1].v.head<2>()).norm(), l.max_linear_accel * dt + 1e-9) << i;
  }
  EXPECT_NEAR(top, l.max_linear_speed, 1e-6) << "reaches the speed limit, not more";
  EXPECT_GT(rig.bridge->status().limited, 5u);
}

// `limited` counts commands the robot could not follow, not the ramp's steps: a change the
// acceleration limit (0.5 m/s^2) ramps through within the control period (0.2 s) is no cut;
// one still not reached when the next command comes is.
TEST(RestBridge, LimitedCountsTheCommandsNotFollowedNotTheRampsSteps) {
  Rig rig("limited");
  for (int i = 1; i <= 4; ++i) {  // 0.02 m/s steps, 5 Hz: each reached within 0.05 s
    rig.drive(Vec3(0.02 * i, 0.0, 0.0));
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(rig.bridge->status().limited, 0u) << rig.bridge->status().summary();
  rig.drive(Vec3(0.3, 0.0, 0.0));  // 0.22 m/s more: 0.44 s of ramp
  std::this_thread::sleep_for(200ms);
  rig.drive(Vec3(0.3, 0.0, 0.0));  // the first was not reached yet
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(rig.bridge->status().limited, 1u) << rig.bridge->status().summary();
  std::this_thread::sleep_for(400ms);  // reached now
  rig.drive(Vec3(0.3, 0.0, 0.0));
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(rig.bridge->status().limited, 1u) << rig.bridge->status().summary();
}

// The largest gap between consecutive commands the emulator received in [from, to) (mono).
double largest_command_gap(const std::vector<Cmd>& c, double from, double to) {
  double gap = 0, last = -1;
  for (const auto& x : c) {
    if (x.mono < from || x.mono >= to) continue;
    if (last >= 0) gap = std::max(gap, x.mono - last);
    last = x.mono;
  }
  return gap;
}
double mono_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
uint64_t odometry_served(RobotinoEmulator& e) {
  const std::string j = e.state_json();
  const auto at = j.find("\"odometry_served\":");
  return std::stoull(j.substr(at + 18));
}

uint64_t faults_applied(RobotinoEmulator& e) {
  const std::string j = e.state_json();
  return std::stoull(j.substr(j.find("\"faults_applied\":") + 17));
}

TEST(RestBridge, AGetDelayedNeverDelaysAPostNorTheReverse) {
  Rig rig("independent", 1.0, [](EmulatorConfig&, RobotinoRestConfig& rc) { rc.request_timeout_ms = 1000.0; });
  rig.keep_driving(kSlow, 200ms);
  // Odometry answers 200 ms late, five times: the POSTs go on at the 20 Hz re-send (and
  // every write()), never waiting for a GET.
  const double t0 = mono_seconds();
  rig.inject("latency:odometry:5", 200.0);
  rig.keep_driving(kSlow, 1000ms);
  const double t1 = mono_seconds();
  EXPECT_EQ(faults_applied(*rig.emulator), 5u) << "the five delays were served";
  EXPECT_LT(largest_command_gap(rig.commands(), t0, t1), 0.08) << "a POST waited for a GET";
  // The reverse: five POSTs answer 200 ms late; the odometry keeps its 50 Hz meanwhile.
  const uint64_t served1 = odometry_served(*rig.emulator);
  rig.inject("latency:omnidrive:5", 200.0);
  rig.keep_driving(kSlow, 1000ms);
  EXPECT_EQ(faults_applied(*rig.emulator), 10u);
  EXPECT_GE(odometry_served(*rig.emulator) - served1, 35u) << "a GET waited for a POST";
  const auto st = rig.bridge->status();
  EXPECT_EQ(st.timeouts, 0u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None) << st.summary();
}

TEST(RestBridge, UnreachableRobotBacksOffQuietlyAndWaitsForResetWhenBack) {
  Rig rig("unreachable");
  rig.keep_driving(kSlow, 300ms);
  const int port = rig.emulator->port();
  rig.emulator->stop();  // the port refuses connections now
  ASSERT_TRUE(eventually([&] { return rig.bridge->status().fault == Fault::Communication; }, 2000ms));
  const auto failed = [&] {
    const auto s = rig.bridge->status();
    return s.timeouts + s.connection_errors + s.http_errors;
  };
  const uint64_t before = failed();
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const auto w0 = std::chrono::steady_clock::now();
  rig.keep_driving(kSlow, 3000ms);  // the controller keeps asking
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double cpu = (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
  // Three threads backing off from 50 ms to 1 s: a few dozen calls in 3 s, not thousands.
  EXPECT_LT(failed() - before, 40u) << rig.bridge->status().summary();
  EXPECT_LT(cpu / wall, 0.05) << "CPU " << cpu << " s in " << wall << " s";
  EXPECT_TRUE(rig.bridge->status().link_down);
  // The robot is back on the same port: the bridge notices, stays latched until reset.
  EmulatorConfig ec;
  ec.port = port;
  ec.command_log = rig.log;
  rig.emulator = std::make_unique<RobotinoEmulator>(ec);
  std::string error;
  ASSERT_TRUE(rig.emulator->start(&error)) << error;
  ASSERT_TRUE(eventually([&] { return !rig.bridge->status().link_down; }, 3000ms)) << rig.bridge->status().summary();
  rig.keep_driving(kSlow, 300ms);
  EXPECT_EQ(rig.bridge->status().fault, Fault::Communication);
  EXPECT_EQ(rig.last_command(), Vec3::Zero()) << "moved again before reset_fault";
  rig.bridge->reset_fault();
  rig.keep_driving(kSlow, 400ms);
  EXPECT_GT(rig.last_command().norm(), 0.0);
}

TEST(RestBridge, AWiFiLinkIsMeasuredAndNeedsNoTimeouts) {
  // 40 ms each way, 10 ms jitter, no drops: round trips of 80 +- 14 ms, against a request
  // timeout floor of 100 ms that a fixed timeout would miss about one time in ten.
  Rig rig("wifi", 1.0, [](EmulatorConfig& ec, RobotinoRestConfig&) {
    ec.link.latency_ms = 40.0;
    ec.link.jitter_ms = 10.0;
    ec.seed = 3;
  });
  std::vector<double> ages;
  const auto end = std::chrono::steady_clock::now() + 3000ms;
  while (std::chrono::steady_clock::now() < end) {
    rig.drive(kSlow);
    const PoseSample s = rig.bridge->read(0.0);
    if (s.valid) ages.push_back(s.age);
    std::this_thread::sleep_for(50ms);
  }
  const auto st = rig.bridge->status();
  EXPECT_NEAR(st.round_trip_ms, 80.0, 20.0) << st.summary();
  EXPECT_GT(st.request_timeout_ms, 100.0) << "adapted above the floor: " << st.summary();
  // A fixed 100 ms timeout misses about one round trip in twelve (more than ten in these 3 s); a
  // loaded machine may still stretch one or two beyond four deviations.
  EXPECT_LE(st.timeouts, 3u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None) << st.summary();
  ASSERT_GE(ages.size(), 15u) << st.summary();
  std::sort(ages.begin(), ages.end());
  const double median = ages[ages.size() / 2];
  // The age of a pose: 40 ms on the way back, plus up to one poll interval (one round trip).
  EXPECT_GT(median, 0.035);
  EXPECT_LT(median, 0.13);
}

// A link slower than the request timeout's floor (100 ms): round trips of 200 ms. The first
// requests wait the ceiling (1 s, no estimate yet), so the link is measured and then
// followed; with the floor as the first timeout every request would time out unmeasured.
TEST(RestBridge, ALinkSlowerThanTheTimeoutFloorIsMeasuredNotLost) {
  Rig rig("slow_link", 1.0, [](EmulatorConfig& ec, RobotinoRestConfig&) {
    ec.link.latency_ms = 100.0;
    ec.link.jitter_ms = 5.0;
    ec.seed = 5;
  });
  int valid = 0;
  const auto end = std::chrono::steady_clock::now() + 2500ms;
  while (std::chrono::steady_clock::now() < end) {
    rig.drive(kSlow);
    valid += rig.bridge->read(0.0).valid ? 1 : 0;
    std::this_thread::sleep_for(50ms);
  }
  const auto st = rig.bridge->status();
  EXPECT_NEAR(st.round_trip_ms, 200.0, 40.0) << st.summary();
  EXPECT_GT(st.request_timeout_ms, 200.0) << st.summary();
  EXPECT_LE(st.timeouts, 2u) << st.summary();
  EXPECT_EQ(st.fault, Fault::None) << st.summary();
  EXPECT_GE(valid, 10) << st.summary();  // a new pose about every 100 ms (two connections)
}

TEST(Emulator, LinkDelaysAndDropsAsConfigured) {
  EmulatorConfig ec;
  ec.link.latency_ms = 15.0;
  ec.link.jitter_ms = 3.0;
  ec.link.drop_rate = 0.15;
  ec.seed = 11;
  RobotinoEmulator emu(ec);
  std::string error;
  ASSERT_TRUE(emu.start(&error)) << error;
  httplib::Client c("127.0.0.1", emu.port());
  c.set_keep_alive(true);
  c.set_tcp_nodelay(true);
  c.set_read_timeout(std::chrono::seconds(2));
  std::vector<double> rtt;
  int slow = 0;
  for (int i = 0; i < 40; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = c.Get("/data/odometry");
    ASSERT_TRUE(r && r->status == 200);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (ms > 150.0) ++slow;  // a retransmission (>= 200 ms) on one of the two ways
    else rtt.push_back(ms);
  }
  std::sort(rtt.begin(), rtt.end());
  ASSERT_FALSE(rtt.empty());
  EXPECT_GT(rtt[rtt.size() / 2], 27.0) << "twice the one-way latency";  // a busy machine adds, never subtracts
  EXPECT_LT(rtt[rtt.size() / 2], 45.0) << "twice the one-way latency";
  const std::string j = emu.state_json();
  const int drops = std::stoi(j.substr(j.find("\"link_drops\":") + 13));
  // Every dropped message cost one retransmission timeout (both ways of one request: 1 in 44).
  EXPECT_LE(slow, drops) << j;
  EXPECT_GE(slow, drops - 2) << j;
  EXPECT_GE(drops, 3) << j;     // 80 messages at 15 %: 12 expected
  EXPECT_LE(drops, 24) << j;
  emu.stop();
}

TEST(RestBridge, UnreachableRobotIsAnActivationError) {
  RobotinoRestConfig rc;
  rc.port = 1;  // nothing listens there
  RobotinoRest bridge(rc);
  std::string error;
  EXPECT_FALSE(bridge.activate(&error));
  EXPECT_NE(error.find("no answer"), std::string::npos) << error;
}

// ------------------------------------------------------------------ the emulator as a process, the CLI
#include <signal.h>

#include "../support/child.hpp"
#include "../support/run_command.hpp"

TEST(EmulatorProcess, CommandLineFaultsAndControlEndpoint) {
  const std::string dir = ::testing::TempDir();
  const std::string log = dir + "omni_hw_emuproc_" + std::to_string(::getpid()) + ".log";
  omni::test::Child emu(std::string(OMNI_BIN) + " robotino-emulator --port 0 --time-scale 2 --odometry-noise 0.001,0.001,0.002"
                        " --friction 0.5,0.4,1.2 --fault status500:odometry:2@0 --fault bumper@1.5 --command-log " + log,
                        dir + "omni_hw_emuproc_" + std::to_string(::getpid()) + ".txt");
  ASSERT_TRUE(emu.wait_for_output("listening on 127.0.0.1:", 10s)) << emu.output();
  const std::string out = emu.output();
  const int port = std::stoi(out.substr(out.find("127.0.0.1:") + 10));
  RobotinoRestConfig rc;
  rc.port = port;
  rc.time_scale = 2;
  RobotinoRest bridge(rc);
  std::string error;
  // The two injected 500s meet the activation's first contact: refused twice, then up.
  EXPECT_FALSE(bridge.activate(&error));
  EXPECT_NE(error.find("status 500"), std::string::npos) << error;
  EXPECT_FALSE(bridge.activate(&error));
  ASSERT_TRUE(bridge.activate(&error)) << error;
  // Driving until the bumper (robot time 1.5 s) latches.
  const DriveKinematics k;
  const bool bumped = eventually([&] {
    bridge.write({robot_velocity_to_rpm(k, Vec3(0.05, 0, 0), 0), Vec3::Zero(), false});
    return bridge.status().fault == Fault::Bumper;
  }, 3000ms);
  EXPECT_TRUE(bumped) << bridge.status().summary();
  // The control endpoint: a NaN in the next odometry answer, counted by the bridge.
  httplib::Client http("127.0.0.1", port);
  auto r = http.Post("/emulator/fault", "{\"kind\": \"nan\", \"endpoint\": \"odometry\"}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(eventually([&] { return bridge.status().non_finite == 1; }, 1000ms)) << bridge.status().summary();
  r = http.Post("/emulator/fault", "{\"kind\": \"explode\"}", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);  // a bad request is refused, the emulator lives on
  r = http.Get("/emulator/state");
  ASSERT_TRUE(r);
  EXPECT_NE(r->body.find("\"faults_applied\":3"), std::string::npos) << r->body;
  r = http.Post("/data/omnidrive", "[1, \"fast\", 2]", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  bridge.deactivate();
  emu.signal(SIGTERM);
  EXPECT_EQ(emu.wait(5s), 0);
  EXPECT_NE(emu.output().find("1 rejected"), std::string::npos) << emu.output();
  std::remove(log.c_str());
}

TEST(CommandLine, BadInputIsRefusedWithExitCode2) {
  const std::string omni = OMNI_BIN, src = OMNI_SOURCE_DIR;
  for (const std::string args : {"--port abc", "--port 70000", "--fault explode", "--fault drop:odometry:0",
                                 "--friction 1,2", "--odometry-noise -1,0,0", "--time-scale 0", "--bogus"}) {
    const auto r = omni::test::run_command(omni + " robotino-emulator " + args + " --duration 0.1");
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
  }
  // The bridge refuses lockstep time (it cannot pause a robot) and bad parameters, before
  // anything starts.
  auto r = omni::test::run_command(omni + " run robot_bridge --params " + src + "/config/paper_scenario.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("time_mode"), std::string::npos) << r.output;
  r = omni::test::run_command(omni + " launch " + src + "/bringup/robot_realtime.yaml --check --arg robot_port=70000");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = omni::test::run_command(omni + " launch " + src + "/bringup/robot_realtime.yaml --check");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Move-to-start: its speed limits must lie within the bridge's, and it needs the odometry frame.
  r = omni::test::run_command(omni + " run robot_bridge --params " + src + "/config/robotino.yaml" +
                              " --set hardware.move_to_start.max_speed=0.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("move_to_start.max_speed"), std::string::npos) << r.output;
  r = omni::test::run_command(omni + " run robot_bridge --params " + src + "/config/robotino.yaml" +
                              " --set hardware.move_to_start.enabled=true");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("initial_pose"), std::string::npos) << r.output;
}
