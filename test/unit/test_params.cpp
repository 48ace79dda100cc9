#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "omni/scenario/scenario.hpp"
#include "omni/scenario/params.hpp"

using namespace omni;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "omni_params_" + name + ".yaml";
  std::ofstream(path) << text;
  return path;
}

struct BadCase {
  const char* name;
  const char* yaml;
  const char* key;      // must appear in the message
  const char* allowed;  // must appear in the message too (range, choices, shape)
};

const BadCase kBadCases[] = {
    {"eta_short", "controller:\n  ros__parameters:\n    rbf: {eta: [30.0, 35.0]}\n", "rbf.eta", "3 numbers"},
    {"lambda_negative", "controller:\n  ros__parameters:\n    lambda: [1.0, -1.0, 1.0]\n", "lambda", "(0, 10000]"},
    {"rate_zero", "/**:\n  ros__parameters:\n    control_rate: 0.0\n", "control_rate", "(0, 100000]"},
    {"plant_rate_not_multiple", "plant:\n  ros__parameters:\n    rate: 395.0\n", "rate", "whole multiple"},
    {"controller_type", "controller:\n  ros__parameters:\n    type: fuzzy\n", "type", "intelligent|conventional"},
    {"gamma_not_number", "controller:\n  ros__parameters:\n    rbf: {gamma: [0.5, abc, 3.0]}\n", "rbf.gamma", "not a number"},
    {"unknown_key", "controller:\n  ros__parameters:\n    etaa: 3\n", "etaa", "unknown parameter"},
    {"friction_negative", "plant:\n  ros__parameters:\n    friction: {viscous: [5.0, 4.0, -12.0]}\n", "friction.viscous", "[0, 10000]"},
    {"xi_zero", "observer:\n  ros__parameters:\n    sliding_mode: {xi: 0}\n", "sliding_mode.xi", "(0, 1000000]"},
    {"duration_negative", "/**:\n  ros__parameters:\n    duration: -1.0\n", "duration", "(0, 10000000]"},
    {"weight_bound_shape", "controller:\n  ros__parameters:\n    rbf: {weight_bound: [10.0, 10.0]}\n", "rbf.weight_bound", "3 numbers"},
    {"trajectory_type", "trajectory:\n  ros__parameters:\n    type: spiral\n", "type", "circle|lemniscate|rounded_polygon"},
    {"no_ros_parameters", "controller:\n  type: intelligent\n", "controller", "ros__parameters"},
    {"projection_not_bool", "controller:\n  ros__parameters:\n    rbf: {projection: maybe}\n", "rbf.projection", "true or false"},
    {"sides_fraction", "trajectory:\n  ros__parameters:\n    rounded_polygon: {sides: 2.5}\n", "rounded_polygon.sides", "integer"},
    {"mass_infinite", "/**:\n  ros__parameters:\n    robot: {mass: .inf}\n", "robot.mass", "(0, 10000]"},
    {"gamma_matrix", "controller:\n  ros__parameters:\n    rbf: {gamma: [[0.5, 0.5], [3.0, 1.0]]}\n", "rbf.gamma", "3 numbers"},
    {"not_yaml", "controller: [\n", "", "not valid YAML"},
    {"neurons_too_many", "controller:\n  ros__parameters:\n    rbf: {neurons: 40, centres: [0.0], widths: [1.0]}\n", "rbf.neurons", "[1, 16]"},
    {"friction_scale_negative", "plant:\n  ros__parameters:\n    friction: {scale: -0.5}\n", "friction.scale", "[0, 100]"},
    {"slip_above_one", "plant:\n  ros__parameters:\n    slip: 1.5\n", "plant.slip", "(0, 1]"},
    {"torque_limit_negative", "plant:\n  ros__parameters:\n    saturation: {torque: -1}\n", "saturation.torque", "[0, 1000000]"},
    {"payload_mass_negative", "plant:\n  ros__parameters:\n    payload: {mass: -2}\n", "payload.mass", "[0, 1000]"},
    {"payload_offset_shape", "plant:\n  ros__parameters:\n    payload: {mass: 2, offset: [0.1]}\n", "payload.offset", "2 numbers"},
    {"step_without_time", "plant:\n  ros__parameters:\n    step_change: {friction_scale: 2.0}\n", "step_change.time", "missing"},
    {"step_payload_negative", "plant:\n  ros__parameters:\n    step_change: {time: 3, payload_mass: -1}\n", "step_change.payload_mass", "[0, 1000]"},
    {"noise_negative", "observer:\n  ros__parameters:\n    measurement: {noise_std: [0.1, -0.1, 0.0]}\n", "measurement.noise_std", "[0, 10]"},
    {"measurement_rate_not_divisor", "observer:\n  ros__parameters:\n    measurement: {rate: 3.0}\n", "measurement.rate", "divide control_rate"},
    {"measurement_delay_too_long", "observer:\n  ros__parameters:\n    measurement: {delay: 5000}\n", "measurement.delay", "[0, 1000]"},
    {"seed_fraction", "observer:\n  ros__parameters:\n    measurement: {seed: 1.5}\n", "measurement.seed", "integer"},
    {"pid_kp_negative", "controller:\n  ros__parameters:\n    pid: {kp: [1.0, -1.0, 1.0]}\n", "pid.kp", "[0, 10000]"},
    {"pid_feedforward_not_bool", "controller:\n  ros__parameters:\n    pid: {feedforward: sometimes}\n", "pid.feedforward", "true or false"},
    {"smc_boundary_zero", "controller:\n  ros__parameters:\n    smc: {boundary: [0.1, 0.0, 0.5]}\n", "smc.boundary", "(0, 10000]"},
    {"rbf_layout", "controller:\n  ros__parameters:\n    rbf: {layout: random}\n", "rbf.layout", "paper|even|custom"},
    {"rbf_width_factor_zero", "controller:\n  ros__parameters:\n    rbf: {layout: even, width_factor: 0}\n", "rbf.width_factor", "(0, 100]"},
    {"p2p_speed_zero", "trajectory:\n  ros__parameters:\n    type: point_to_point\n    point_to_point: {max_speed: 0}\n", "point_to_point.max_speed", "(0, 100]"},
    {"p2p_goal_shape", "trajectory:\n  ros__parameters:\n    point_to_point: {goal: [1, 2]}\n", "point_to_point.goal", "3 numbers"},
    {"sweep_time_zero", "trajectory:\n  ros__parameters:\n    circle_sweep: {sweep_time: 0}\n", "circle_sweep.sweep_time", "(0, 10000000]"},
    {"centres_mismatch", "controller:\n  ros__parameters:\n    rbf: {neurons: 3, centres: [0.0, 1.0], widths: [1.0, 1.0, 1.0]}\n", "rbf.centres", "3 numbers"},
};
}  // namespace

class BadParameterFile : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadParameterFile, IsRejectedNamingFileKeyAndRange) {
  const BadCase& c = GetParam();
  const std::string path = write_temp(c.name, c.yaml);
  try {
    scenario::load_scenario({kPaper, path});
    FAIL() << c.name << " was accepted";
  } catch (const params::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.allowed), std::string::npos) << msg;
  }
}

INSTANTIATE_TEST_SUITE_P(Mistakes, BadParameterFile, ::testing::ValuesIn(kBadCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Params, MissingFileIsNamed) {
  try {
    scenario::load_scenario({"/nonexistent/omni.yaml"});
    FAIL();
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/omni.yaml"), std::string::npos);
  }
}

// The run clock set for one node alone: the others keep their default and differ. The error
// names where the differing value was set (the file, its line, the key), not "<parameters>"
// (found by FuzzConfig.ParameterFilesAlone: robotino.yaml with its /** lines swapped into
// the plant's section).
TEST(Params, ARunClockSetForOneNodeAloneIsNamedWithItsFileAndLine) {
  const std::string path = write_temp("one_rate", "plant:\n  ros__parameters:\n    control_rate: 5.0\n");
  try {
    scenario::load_scenario({path});
    FAIL() << "accepted";
  } catch (const params::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("plant.control_rate"), std::string::npos) << msg;
    EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the same control_rate and duration"), std::string::npos) << msg;
  }
}

TEST(Params, PaperFileLoadsThePaperValues) {
  const auto s = scenario::load_scenario({kPaper});
  EXPECT_EQ(s.run.control_rate, 10.0);
  EXPECT_EQ(s.run.steps(), 600);
  EXPECT_EQ(s.plant.substeps, 40);
  EXPECT_EQ(s.controller.eta, model::Vec3(30, 30, 35));
  EXPECT_EQ(s.controller.gamma, model::Vec3(0.5, 0.5, 3.0));
  EXPECT_EQ(s.plant.torque.friction.viscous, model::Vec3(5, 4, 12));
  EXPECT_DOUBLE_EQ(s.controller.inertia_scale, 1.1);
  EXPECT_DOUBLE_EQ(s.trajectory.circle.angular_rate, M_PI / 15);
}

TEST(Params, LaterFilesAndOverridesWin) {
  const std::string extra = write_temp("later", "controller:\n  ros__parameters:\n    rbf: {eta: [1.0, 2.0, 3.0]}\n");
  auto s = scenario::load_scenario({kPaper, extra}, {"controller.type=conventional", "plant.rate:=800.0"});
  EXPECT_EQ(s.controller.eta, model::Vec3(1, 2, 3));
  EXPECT_EQ(s.controller.kind, control::ControllerKind::Conventional);
  EXPECT_EQ(s.plant.substeps, 80);
  EXPECT_THROW(scenario::load_scenario({kPaper}, {"nonode.type=x"}), params::ConfigError);
  EXPECT_THROW(scenario::load_scenario({kPaper}, {"controller.lambda=[1, 2]"}), params::ConfigError);
}

TEST(Params, NamespacedSectionsApply) {
  const std::string f = write_temp("ns", "/robot_1/controller:\n  ros__parameters:\n    type: conventional\n");
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/robot_1").controller.kind, control::ControllerKind::Conventional);
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/robot_2").controller.kind, control::ControllerKind::Intelligent);
}

TEST(Params, StudyConditionsLoad) {
  const auto s = scenario::load_scenario(
      {kPaper}, {"plant.friction.scale=2.0", "plant.step_change.time=30", "plant.step_change.friction_scale=3.0",
                 "plant.step_change.payload_mass=4.0", "observer.measurement.rate=5", "observer.measurement.delay=2",
                 "controller.type=smc", "controller.rbf.layout=even", "controller.rbf.neurons=9", "run.control_rate=20",
                 "plant.rate=400"});
  EXPECT_EQ(s.plant.torque.friction.viscous, model::Vec3(10, 8, 24));
  EXPECT_EQ(s.plant.torque_after.friction.viscous, model::Vec3(15, 12, 36));
  EXPECT_EQ(s.plant.torque_after.payload.mass, 4.0);
  EXPECT_EQ(s.plant.step_period, 600);  // 30 s at 20 Hz
  EXPECT_EQ(s.observer.measurement.hold_periods, 4);
  EXPECT_EQ(s.observer.measurement.delay_periods, 2);
  EXPECT_EQ(s.controller.kind, control::ControllerKind::SlidingMode);
  EXPECT_EQ(s.controller.shape.neurons, 9);
  EXPECT_EQ(s.run.control_rate, 20.0);
  EXPECT_THROW(scenario::load_scenario({kPaper}, {"run.mass=3"}), params::ConfigError);
}

// A process parses a parameter file once (params.cpp caches the document per path): an
// override or a later section must not write into the shared document, and a file changed
// on disk is read again.
TEST(Params, RepeatedLoadsOfAFileAreIndependent) {
  const std::string f = write_temp("repeat", "/**:\n  ros__parameters:\n    gain: 1.5\n    list: [1, 2]\n"
                                             "node:\n  ros__parameters:\n    gain: 2.5\n");
  auto a = params::ParameterSet::load({f}, "node");
  EXPECT_EQ(a.get_double("gain", params::Range::any()), 2.5);
  a.set_override("gain=7.5");
  a.set_override("list=[3, 4]");
  EXPECT_EQ(a.get_double("gain", params::Range::any()), 7.5);
  const auto b = params::ParameterSet::load({f}, "node");
  EXPECT_EQ(b.get_double("gain", params::Range::any()), 2.5);
  EXPECT_EQ(b.get_doubles("list", 2, params::Range::any()), (std::vector<double>{1, 2}));
  const auto other = params::ParameterSet::load({f}, "other");
  EXPECT_EQ(other.get_double("gain", params::Range::any()), 1.5);
  write_temp("repeat", "node:\n  ros__parameters:\n    gain: 4.5\n");
  EXPECT_EQ(params::ParameterSet::load({f}, "node").get_double("gain", params::Range::any()), 4.5);
  write_temp("repeat", "node: [\n");
  EXPECT_THROW(params::ParameterSet::load({f}, "node"), params::ConfigError);
  EXPECT_THROW(params::ParameterSet::load({f}, "node"), params::ConfigError);
}

// ---- issue 29: refusal in bounded time, with the file, the line and the key ----
namespace {
std::string refusal(const std::vector<std::string>& files) {
  try {
    scenario::load_scenario(files, {});
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ParamFiles, AliasBombIsRefusedByTheNodeLimit) {
  std::string y = "controller:\n  ros__parameters:\n    a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 17; ++i) {
    y += "    a" + std::to_string(i) + ": &a" + std::to_string(i) + " {";
    for (int j = 0; j < 9; ++j) y += std::string(j ? ", " : "") + "k" + std::to_string(j) + ": *a" + std::to_string(i - 1);
    y += "}\n";
  }
  const std::string path = write_temp("alias_bomb", y);
  const std::string m = refusal({path});
  EXPECT_NE(m.find(path), std::string::npos) << m;
  EXPECT_NE(m.find("more than 100000 YAML nodes"), std::string::npos) << m;
  EXPECT_NE(m.find("line "), std::string::npos) << m;
}

TEST(ParamFiles, DeepNestingIsRefused) {
  std::string y = "controller:\n  ros__parameters:\n    a: " + std::string(100, '[') + std::string(100, ']') + "\n";
  const std::string m = refusal({write_temp("deep", y)});
  EXPECT_NE(m.find("nested more than 64 levels"), std::string::npos) << m;
}

TEST(ParamFiles, EmptyFileIsRefused) {
  for (const char* text : {"", "# only a comment\n\n"}) {
    const std::string path = write_temp("empty", text);
    const std::string m = refusal({path});
    EXPECT_NE(m.find(path + ": line 1: the parameter file is empty"), std::string::npos) << m;
  }
}

TEST(ParamFiles, DuplicateKeyIsRefusedWithItsLine) {
  const std::string path = write_temp("dup", "/**:\n  ros__parameters:\n    duration: 60.0\n    duration: 30.0\n");
  const std::string m = refusal({path});
  EXPECT_NE(m.find("key '/**.ros__parameters.duration': line 4: duplicate key"), std::string::npos) << m;
}

TEST(ParamFiles, UnknownWildcardKeyIsRefused) {
  const std::string path = write_temp("wild", "/**:\n  ros__parameters:\n    contrl_rate: 10.0\n");
  const std::string m = refusal({kPaper, path});
  EXPECT_NE(m.find(path + ": key '/**.contrl_rate': line 3: unknown parameter"), std::string::npos) << m;
}

TEST(ParamFiles, MisspeltNodeSectionSuggestsTheNode) {
  const std::string path = write_temp("section", "contoller:\n  ros__parameters:\n    type: intelligent\n");
  const std::string m = refusal({kPaper, path});
  EXPECT_NE(m.find(path + ": key 'contoller': line 1: unknown node section"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean controller?"), std::string::npos) << m;
}

TEST(ParamFiles, NumberWithTrailingGarbageNamesTheLine) {
  const std::string path = write_temp("garbage", "/**:\n  ros__parameters:\n    duration: 0.5abc\n");
  const std::string m = refusal({kPaper, path});
  EXPECT_NE(m.find(path + ": key '/**.duration': line 3: expected a number"), std::string::npos) << m;
}

TEST(ParamFiles, DirectoryAndFifoAreRefusedBeforeReading) {
  const std::string dir = ::testing::TempDir() + "omni_params_a_dir.yaml";
  ::mkdir(dir.c_str(), 0755);
  std::string m = refusal({dir});
  EXPECT_NE(m.find(dir + ": the parameter file is a directory"), std::string::npos) << m;
  const std::string fifo = ::testing::TempDir() + "omni_params_a_fifo.yaml";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  m = refusal({fifo});  // would block in open() if it were read
  EXPECT_NE(m.find(fifo + ": the parameter file is a FIFO"), std::string::npos) << m;
  ::unlink(fifo.c_str());
}

TEST(ParamFiles, RunTooLongForTheInMemoryLogIsRefused) {
  const std::string path = write_temp("long", "/**:\n  ros__parameters:\n    duration: 1e7\n");
  const std::string m = refusal({kPaper, path});
  EXPECT_NE(m.find(path + ": key 'duration'"), std::string::npos) << m;
  EXPECT_NE(m.find("in-memory log"), std::string::npos) << m;
}

TEST(ParamFiles, TheShippedFilesStillLoad) {
  EXPECT_EQ(refusal({kPaper}), "");
  // robotino.yaml has a section for the hardware bridge, a component that registers its node
  // name in the omni binary; this test links no components.
  params::declare_node_name("hardware");
  EXPECT_EQ(refusal({std::string(OMNI_SOURCE_DIR) + "/config/robotino.yaml"}), "");
}

// ---- issue 20: section names as ROS 2 reads them ----
TEST(ParamSections, DoubleStarNodeAppliesInEveryNamespace) {
  const std::string f = write_temp("ds", "/**/controller:\n  ros__parameters:\n    type: conventional\n");
  for (const char* ns : {"", "/omni", "/robot_7", "/fleet/robot_7"})
    EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, ns).controller.kind, control::ControllerKind::Conventional) << ns;
  // The shipped files name their nodes that way.
  EXPECT_EQ(scenario::load_scenario({kPaper}, {}, "/robot_3").controller.eta, model::Vec3(30, 30, 35));
}

TEST(ParamSections, WildcardsMatchAsInRos2) {
  const std::string f = write_temp("wild_ns", "/robot_*/controller:\n  ros__parameters:\n    type: conventional\n"
                                              "/fleet/*:\n  ros__parameters:\n    duration: 30.0\n");
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/robot_1").controller.kind, control::ControllerKind::Conventional);
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/other").controller.kind, control::ControllerKind::Intelligent);
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/omni/robot_1").controller.kind, control::ControllerKind::Intelligent);
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/fleet").run.steps(), 300);  // every node of /fleet
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/omni").run.steps(), 600);
}

TEST(ParamSections, FullNameWinsOverTheWildcardAndLaterFilesWin) {
  const std::string f = write_temp("prec", "/robot_2/controller:\n  ros__parameters:\n    lambda: [2.0, 2.0, 2.0]\n"
                                           "/**/controller:\n  ros__parameters:\n    lambda: [3.0, 3.0, 3.0]\n");
  // Within a file, node sections apply in file order: the later /**/controller wins.
  EXPECT_EQ(scenario::load_scenario({kPaper, f}, {}, "/robot_2").controller.lambda, model::Vec3(3, 3, 3));
  const std::string g = write_temp("prec2", "/robot_2/controller:\n  ros__parameters:\n    lambda: [2.0, 2.0, 2.0]\n");
  EXPECT_EQ(scenario::load_scenario({kPaper, f, g}, {}, "/robot_2").controller.lambda, model::Vec3(2, 2, 2));
  EXPECT_EQ(scenario::load_scenario({kPaper, f, g}, {}, "/robot_1").controller.lambda, model::Vec3(3, 3, 3));
}

TEST(ParamSections, BadPatternsAndMisspeltNodesAreRefusedWithTheLine) {
  const std::string bad = write_temp("bad_pat", "/**//controller:\n  ros__parameters:\n    type: conventional\n");
  std::string m = refusal({kPaper, bad});
  EXPECT_NE(m.find(bad + ": key '/**//controller': line 1: a section name with a wildcard"), std::string::npos) << m;
  const std::string typo = write_temp("typo_pat", "/**/contoller:\n  ros__parameters:\n    type: conventional\n");
  m = refusal({kPaper, typo});
  EXPECT_NE(m.find(typo + ": key '/**/contoller': line 1: unknown node section"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean controller?"), std::string::npos) << m;
  const std::string key = write_temp("bad_key", "/**/controller:\n  ros__parameters:\n    etaa: 3\n");
  m = refusal({kPaper, key});
  EXPECT_NE(m.find("etaa"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown parameter"), std::string::npos) << m;
}

// intelligent_robust: the rule runs at load time, and a graph's controller (which reads only its
// own node) derives the same numbers from the trajectory and observer sections of its files.
TEST(Params, IntelligentRobustDerivesItsRangeAndRateFromTheScenarioAtLoad) {
  const auto paper = scenario::load_scenario({kPaper}, {"controller.type=intelligent"});
  const auto robust = scenario::load_scenario({kPaper}, {"controller.type=intelligent_robust"});
  EXPECT_EQ(robust.controller.kind, control::ControllerKind::IntelligentRobust);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(robust.controller.gamma(i), 4.0 * paper.controller.gamma(i), 1e-12);
  EXPECT_EQ(robust.controller.eta, paper.controller.eta);
  const auto smo = scenario::load_scenario({kPaper}, {"controller.type=intelligent_robust", "observer.type=sliding_mode"});
  for (int i = 0; i < 3; ++i) EXPECT_LT(smo.controller.eta(i), paper.controller.eta(i));
  // The graph's path: the controller node's own ParameterSet.
  auto ctrl = params::ParameterSet::load({kPaper}, "controller");
  ctrl.set_override("type=intelligent_robust");
  auto c = scenario::load_controller(ctrl);
  control::design_robust(c, scenario::robust_design_inputs(ctrl));
  EXPECT_EQ(c.gamma, robust.controller.gamma);
  EXPECT_EQ(c.eta, robust.controller.eta);
}
