// What omni study records of a run's inputs: SHA-256 against known digests, and the canonical
// text of a resolved scenario, which must change with every parameter the loader reads (or a
// stale run would be reused) and must not change with how a number is spelled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "omni/bringup/scenario_fingerprint.hpp"
#include "omni/bringup/sha256.hpp"

using namespace omni::bringup;
using namespace omni::scenario;
using namespace omni::sim;

namespace {

const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";
std::string hash_of(const std::vector<std::string>& overrides) { return parameters_hash(load_scenario({kPaper}, overrides)); }
}  // namespace

TEST(Sha256, MatchesKnownDigests) {
  // FIPS 180-2's examples, and lengths around the padding boundaries (digests from sha256sum
  // and Python's hashlib).
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(sha256_hex(std::string(55, 'x')), "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072");
  EXPECT_EQ(sha256_hex(std::string(56, 'x')), "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e");
  EXPECT_EQ(sha256_hex(std::string(64, 'x')), "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c");
  std::string bytes;
  for (int r = 0; r < 3; ++r)
    for (int b = 0; b < 256; ++b) bytes += static_cast<char>(b);
  EXPECT_EQ(sha256_hex(bytes), "f3a25aa93aa2fbba28d79260535bbd6a5eb0fc1c24a8b0f04e12b484c1dfe363");
}

TEST(ScenarioFingerprint, CanonicalTextIsSortedKeyValueLinesThatReadBackToTheSameBits) {
  const std::string text = canonical_text(load_scenario({kPaper}, {"observer.measurement.noise_std=[0.001, 0.001, 0.002]"}));
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_GT(lines.size(), 100u);
  EXPECT_TRUE(std::is_sorted(lines.begin(), lines.end()));
  std::set<std::string> keys;
  for (const auto& l : lines) {
    const auto eq = l.find('=');
    ASSERT_NE(eq, std::string::npos) << l;
    EXPECT_TRUE(keys.insert(l.substr(0, eq)).second) << "key twice: " << l;
    const std::string value = l.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end) continue;  // a name (kind, mode), not a number
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    EXPECT_EQ(value, buf) << l;
  }
  EXPECT_NE(text.find("\nobserver.measurement.noise_std[0]=0.001\n"), std::string::npos);
  EXPECT_NE(text.find("\ncontroller.shape.width_over_gamma[0]=0.33333333333333331\n"), std::string::npos);
  EXPECT_NE(text.find("\ncontroller.kind=intelligent\n"), std::string::npos);
  EXPECT_EQ(parameters_hash(load_scenario({kPaper})).size(), 16u);
}

TEST(ScenarioFingerprint, TheSameNumbersGiveTheSameHashHoweverTheyAreSpelled) {
  const std::string paper = hash_of({});
  EXPECT_EQ(hash_of({}), paper);  // and in another process: StudyCli's reruns reuse their runs
  EXPECT_EQ(hash_of({"plant.friction.scale=1.0", "plant.slip=1", "controller.type=intelligent"}), paper);  // defaults
  EXPECT_EQ(hash_of({"observer.measurement.noise_std=[0.001, 0.001, 0.002]"}),
            hash_of({"observer.measurement.noise_std=[1e-3, 1.0e-3, 2e-3]"}));
  EXPECT_EQ(hash_of({"controller.type=pid", "observer.measurement.seed=3"}),
            hash_of({"observer.measurement.seed=3", "controller.type=pid"}));
  // A later override wins, and the hash says which one did.
  EXPECT_EQ(hash_of({"observer.measurement.seed=3", "observer.measurement.seed=4"}), hash_of({"observer.measurement.seed=4"}));
  EXPECT_NE(hash_of({"observer.measurement.seed=3"}), hash_of({"observer.measurement.seed=4"}));
}

// Every key the loader reads (components/scenario/src/scenario.cpp), changed to another valid value, changes
// the hash. The table must name every key found in the loader's source: a parameter added there
// but not to canonical_text() fails this test instead of reusing stale study runs.
TEST(ScenarioFingerprint, EveryParameterTheLoaderReadsChangesTheHash) {
  struct Change {
    std::string key;                   // as the loader reads it
    std::vector<std::string> changed;  // overrides that give it another value
    std::vector<std::string> base;     // what it is compared with (the paper scenario plus these)
  };
  const std::vector<std::string> step = {"plant.step_change.time=30"}, even = {"controller.rbf.layout=even"};
  const std::vector<std::string> custom = {"controller.rbf.neurons=3", "controller.rbf.centres=[-0.5, 0.0, 0.5]",
                                           "controller.rbf.widths=[0.2, 0.2, 0.2]"};
  auto with = [](std::vector<std::string> a, const std::string& b) { a.push_back(b); return a; };
  const std::vector<Change> changes = {
      {"control_rate", {"run.control_rate=20"}, {}},
      {"duration", {"run.duration=30"}, {}},
      {"type", {"trajectory.type=lemniscate"}, {}},
      {"speed", {"trajectory.speed=0.5"}, {}},
      {"type", {"observer.type=sliding_mode"}, {}},
      {"type", {"controller.type=pid"}, {}},
      {"circle.radius", {"trajectory.circle.radius=0.6"}, {}},
      {"circle.angular_rate", {"trajectory.circle.angular_rate=0.3"}, {}},
      {"circle.center", {"trajectory.circle.center=[0.1, 0.0]"}, {}},
      {"circle.heading_offset", {"trajectory.circle.heading_offset=1.0"}, {}},
      {"lemniscate.amplitude", {"trajectory.lemniscate.amplitude=0.6"}, {}},
      {"lemniscate.angular_rate", {"trajectory.lemniscate.angular_rate=0.3"}, {}},
      {"lemniscate.center", {"trajectory.lemniscate.center=[0.0, 0.1]"}, {}},
      {"lemniscate.heading_initial", {"trajectory.lemniscate.heading_initial=0.1"}, {}},
      {"lemniscate.heading_rate", {"trajectory.lemniscate.heading_rate=0.1"}, {}},
      {"rounded_polygon.sides", {"trajectory.rounded_polygon.sides=5"}, {}},
      {"rounded_polygon.side_length", {"trajectory.rounded_polygon.side_length=0.7"}, {}},
      {"rounded_polygon.corner_radius", {"trajectory.rounded_polygon.corner_radius=0.2"}, {}},
      {"rounded_polygon.speed", {"trajectory.rounded_polygon.speed=0.2"}, {}},
      {"rounded_polygon.center", {"trajectory.rounded_polygon.center=[0.1, 0.0]"}, {}},
      {"rounded_polygon.heading_initial", {"trajectory.rounded_polygon.heading_initial=0.1"}, {}},
      {"rounded_polygon.heading_rate", {"trajectory.rounded_polygon.heading_rate=0.1"}, {}},
      {"point_to_point.start", {"trajectory.point_to_point.start=[0.1, 0.0, 0.0]"}, {}},
      {"point_to_point.goal", {"trajectory.point_to_point.goal=[1.0, 1.0, 0.0]"}, {}},
      {"point_to_point.max_speed", {"trajectory.point_to_point.max_speed=0.3"}, {}},
      {"point_to_point.max_acceleration", {"trajectory.point_to_point.max_acceleration=0.2"}, {}},
      {"point_to_point.start_time", {"trajectory.point_to_point.start_time=2"}, {}},
      {"circle_sweep.radius", {"trajectory.circle_sweep.radius=0.6"}, {}},
      {"circle_sweep.initial_rate", {"trajectory.circle_sweep.initial_rate=0.3"}, {}},
      {"circle_sweep.final_rate", {"trajectory.circle_sweep.final_rate=0.5"}, {}},
      {"circle_sweep.sweep_time", {"trajectory.circle_sweep.sweep_time=30"}, {}},
      {"circle_sweep.center", {"trajectory.circle_sweep.center=[0.1, 0.0]"}, {}},
      {"circle_sweep.heading_offset", {"trajectory.circle_sweep.heading_offset=1.0"}, {}},
      {"model", {"plant.model=wheel_speed"}, {}},
      {"rate", {"plant.rate=800"}, {}},
      {"robot.mass", {"plant.robot.mass=12"}, {}},
      {"robot.mass", {"controller.robot.mass=12"}, {}},
      {"robot.wheel_distance", {"plant.robot.wheel_distance=0.3"}, {}},
      {"robot.wheel_distance", {"controller.robot.wheel_distance=0.3"}, {}},
      {"robot.beta_deg", {"plant.robot.beta_deg=55"}, {}},
      {"robot.beta_deg", {"controller.robot.beta_deg=55"}, {}},
      {"robot.wheel_radius", {"plant.robot.wheel_radius=0.06"}, {}},
      {"robot.wheel_radius", {"controller.robot.wheel_radius=0.06"}, {}},
      {"robot.body_radius", {"plant.robot.body_radius=0.3"}, {}},
      {"robot.body_radius", {"controller.robot.body_radius=0.3"}, {}},
      {"friction.viscous", {"plant.friction.viscous=[5.0, 4.0, 11.0]"}, {}},
      {"friction.coulomb", {"plant.friction.coulomb=[0.1, 0.0, 0.0]"}, {}},
      {"friction.coulomb_smoothing", {"plant.friction.coulomb_smoothing=0.01"}, {}},
      {"wheel_speed.gear_ratio", {"plant.wheel_speed.gear_ratio=20"}, {}},
      {"wheel_speed.motor_time_constant", {"plant.wheel_speed.motor_time_constant=0.2"}, {}},
      {"wheel_speed.max_motor_rpm", {"plant.wheel_speed.max_motor_rpm=3000"}, {}},
      {"wheel_speed.load_friction", {"plant.wheel_speed.load_friction=[0.5, 0.4, 1.0]"}, {}},
      {"friction.scale", {"plant.friction.scale=2"}, {}},
      {"slip", {"plant.slip=0.9"}, {}},
      {"saturation.torque", {"plant.saturation.torque=1"}, {}},
      {"payload.mass", {"plant.payload.mass=1"}, {}},
      {"payload.offset", {"plant.payload.offset=[0.1, 0.0]"}, {}},
      {"step_change.time", {"plant.step_change.time=31"}, step},
      {"step_change.friction_scale", with(step, "plant.step_change.friction_scale=2"), step},
      {"step_change.payload_mass", with(step, "plant.step_change.payload_mass=2"), step},
      {"initial_state", {"plant.initial_state=given"}, {}},
      {"initial.q", {"plant.initial.q=[0.1, 0.0, 0.0]"}, {}},
      {"initial.q_dot", {"plant.initial.q_dot=[0.1, 0.0, 0.0]"}, {}},
      {"initial.offset", {"plant.initial.offset=[0.1, 0.0, 0.0]"}, {}},
      {"sliding_mode.mu", {"observer.sliding_mode.mu=6"}, {}},
      {"sliding_mode.xi", {"observer.sliding_mode.xi=0.6"}, {}},
      {"sliding_mode.filter_gain", {"observer.sliding_mode.filter_gain=2"}, {}},
      {"sliding_mode.substeps", {"observer.sliding_mode.substeps=2"}, {}},
      {"measurement.noise_std", {"observer.measurement.noise_std=[0.001, 0.0, 0.0]"}, {}},
      {"measurement.seed", {"observer.measurement.seed=2"}, {}},
      {"measurement.rate", {"observer.measurement.rate=5"}, {}},
      {"measurement.delay", {"observer.measurement.delay=1"}, {}},
      {"inertia_scale", {"controller.inertia_scale=0.9"}, {}},
      {"lambda", {"controller.lambda=[2.0, 1.0, 1.0]"}, {}},
      {"rbf.gamma", {"controller.rbf.gamma=[1.0, 1.0, 3.0]"}, {}},
      {"rbf.eta", {"controller.rbf.eta=[10.0, 30.0, 35.0]"}, {}},
      {"rbf.weight_bound", {"controller.rbf.weight_bound=[5.0, 10.0, 10.0]"}, {}},
      {"rbf.projection", {"controller.rbf.projection=false"}, {}},
      {"rbf.layout", even, {}},
      {"rbf.neurons", with(even, "controller.rbf.neurons=9"), even},
      {"rbf.width_factor", with(even, "controller.rbf.width_factor=2"), even},
      {"rbf.centres", with(custom, "controller.rbf.centres=[-0.4, 0.0, 0.5]"), custom},
      {"rbf.widths", with(custom, "controller.rbf.widths=[0.2, 0.3, 0.2]"), custom},
      {"pid.kp", {"controller.pid.kp=[2.0, 1.0, 1.0]"}, {}},
      {"pid.ki", {"controller.pid.ki=[0.1, 0.5, 0.5]"}, {}},
      {"pid.kd", {"controller.pid.kd=[3.0, 2.0, 2.0]"}, {}},
      {"pid.integral_limit", {"controller.pid.integral_limit=[5.0, 10.0, 10.0]"}, {}},
      {"pid.feedforward", {"controller.pid.feedforward=false"}, {}},
      {"smc.gain", {"controller.smc.gain=[2.0, 1.0, 3.0]"}, {}},
      {"smc.boundary", {"controller.smc.boundary=[0.2, 0.1, 0.5]"}, {}},
      {"torque_to_speed.mode", {"controller.torque_to_speed.mode=filter"}, {}},
      {"torque_to_speed.gain", {"controller.torque_to_speed.gain=1000"}, {}},
      {"torque_to_speed.filter_input_gain", {"controller.torque_to_speed.filter_input_gain=20"}, {}},
      {"torque_to_speed.filter_pole", {"controller.torque_to_speed.filter_pole=2"}, {}},
      {"torque_to_speed.clamp_rpm", {"controller.torque_to_speed.clamp_rpm=3000"}, {}},
      {"torque_limit", {"controller.torque_limit=5"}, {}},
      {"combined_error_limit", {"controller.combined_error_limit=1e5"}, {}},
      {"delay_compensation", {"controller.delay_compensation=predict"}, {}},
      {"delay_compensation_max_age", {"controller.delay_compensation_max_age=0.3"}, {}},
      {"delay_compensation_lead", {"controller.delay_compensation_lead=0.04"}, {}},
      {"delay_compensation_gear_ratio", {"controller.delay_compensation_gear_ratio=20"}, {}},
      {"delay_compensation_motor_lag", {"controller.delay_compensation_motor_lag=0.2"}, {}},
  };
  std::set<std::string> covered;
  for (const auto& c : changes) {
    std::string base, changed;
    ASSERT_NO_THROW(base = hash_of(c.base)) << c.key;
    ASSERT_NO_THROW(changed = hash_of(c.changed)) << c.key;
    EXPECT_NE(base, changed) << c.key << " (" << c.changed.back() << ") does not reach canonical_text()";
    covered.insert(c.key);
  }
  std::ifstream in(std::string(OMNI_SOURCE_DIR) + "/components/scenario/src/scenario.cpp");
  ASSERT_TRUE(in);
  const std::string source((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::regex getter(R"re(get_(double|int|bool|string|doubles)\("([^"]+)")re");
  size_t found = 0;
  for (auto it = std::sregex_iterator(source.begin(), source.end(), getter); it != std::sregex_iterator(); ++it) {
    ++found;
    EXPECT_TRUE(covered.count((*it)[2].str())) << "the loader reads '" << (*it)[2].str()
                                               << "': add it to this table (and to canonical_text() if it fails)";
  }
  EXPECT_GT(found, 80u);  // the pattern still finds the loader's keys
}
