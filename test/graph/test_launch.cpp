// Launch files: mistakes are refused before anything starts; signals leave no process.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

#include "omni/core/transport.hpp"

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "omni_launch_" + name + "_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string process(const std::string& body) {
  return "processes:\n  - name: graph\n    type: container\n    namespace: /omni\n    parameters: [" + kPaper + "]\n" + body;
}
const std::string kComponents = "    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}]\n";

struct BadLaunch {
  const char* name;
  std::string yaml;
  std::string args;
  const char* message;
};

std::vector<BadLaunch> bad_launches() {
  return {
      {"unknown_component", process("    components: [{plugin: trajectory}, {plugin: planet}]\n"), "",
       "unknown component 'planet'"},
      {"missing_params", "processes:\n  - name: g\n    parameters: [/nonexistent/params.yaml]\n" + kComponents, "",
       "/nonexistent/params.yaml"},
      {"duplicate_process", process(kComponents) + "  - name: graph\n    parameters: [" + kPaper + "]\n" + kComponents, "",
       "duplicate process name 'graph'"},
      {"duplicate_node", process("    components: [{plugin: trajectory}, {plugin: trajectory}]\n"), "",
       "two components named 'trajectory'"},
      {"duplicate_node_across_processes",
       process(kComponents) + "  - name: second\n    type: component\n    plugin: controller\n    namespace: /omni\n    parameters: [" +
           kPaper + "]\n",
       "", "node /omni/controller is already started"},
      {"unknown_argument", "arguments:\n  controller: {default: intelligent}\n" + process(kComponents), "--arg color=red",
       "no such launch argument"},
      {"bad_choice", "arguments:\n  controller: {default: intelligent, choices: [intelligent, conventional]}\n" +
           process("    overrides: [\"controller.type=$(arg controller)\"]\n" + kComponents),
       "--arg controller=fuzzy", "'fuzzy' is not one of intelligent|conventional"},
      {"missing_required_argument", "arguments:\n  robot: {}\n" + process(kComponents), "", "required argument not given"},
      {"unknown_key", process("    colour: blue\n" + kComponents), "", "unknown key"},
      {"bad_parameter_value", process("    overrides: [\"controller.rbf.eta=[1, 2]\"]\n" + kComponents), "",
       "controller.rbf.eta"},
      {"undeclared_substitution", process("    overrides: [\"controller.type=$(arg nope)\"]\n" + kComponents), "",
       "names no declared argument"},
      {"not_yaml", "processes: [\n", "", "not valid YAML"},
      // issue 29: a graph that could never start, and files that are wrong.
      {"no_controller", process("    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}]\n"), "",
       "node /omni/plant waits for /omni/wheel_command, which no component of this launch publishes (published by: controller, teleop)"},
      {"no_observer", process("    components: [{plugin: trajectory}, {plugin: plant}, {plugin: controller}]\n"), "",
       "node /omni/controller waits for /omni/state_estimate"},
      {"unknown_wildcard_override", process("    overrides: [\"*.contrl_rate=10\"]\n" + kComponents), "",
       "key '/**.contrl_rate'"},
      {"respawn_delay_garbage", "processes:\n  - name: graph\n    type: container\n    namespace: /omni\n    parameters: [" +
           kPaper + "]\n    respawn: on_failure\n    respawn_delay: 0.5abc\n" + kComponents,
       "", "key 'processes[0].respawn_delay': line 7: expected a number of seconds in [0, 60], not '0.5abc'"},
      {"duplicate_key", process("    namespace: /omni\n" + kComponents), "", "key 'processes[0].namespace': line 6: duplicate key"},
      {"empty", "", "", "line 1: the launch file is empty"},
      // Commanders: each names a process of the file, once, with its own priority.
      {"commander_unknown_process", "commanders:\n  - {process: nobody, priority: 0}\n" + process(kComponents), "",
       "key 'commanders[0].process': line 2: 'nobody' is not a process of this file (processes: graph)"},
      {"commander_same_priority",
       "commanders:\n  - {process: graph, priority: 0}\n  - process: stop\n    priority: 0\n" + process(kComponents) +
           "  - name: stop\n    type: component\n    plugin: teleop\n    namespace: /omni\n    parameters: [" + kPaper + "]\n",
       "", "key 'commanders[1].priority': line 4: priority 0 is also 'graph''s: the priorities of one robot's commanders must differ"},
      {"commander_named_twice", "commanders:\n  - {process: graph, priority: 0}\n  - {process: graph, priority: 1}\n" +
           process(kComponents), "", "key 'commanders[1].process': line 3: 'graph' is named twice"},
      {"commander_bad_hold", "commanders:\n  - {process: graph, priority: 0, hold: -1}\n" + process(kComponents), "",
       "key 'commanders[0].hold': line 2: expected a number of seconds in [0, 60], not '-1'"},
      {"commander_no_priority", "commanders:\n  - {process: graph}\n" + process(kComponents), "",
       "key 'commanders[0].priority': line 2: missing"},
      {"commander_unknown_key", "commanders:\n  - {process: graph, priority: 0, weight: 2}\n" + process(kComponents), "",
       "key 'commanders[0].weight': line 2: unknown key"},
      {"commanders_not_a_list", "commanders: graph\n" + process(kComponents), "",
       "key 'commanders': line 1: expected a list of {process: NAME, priority: INTEGER, hold: SECONDS}"},
      {"commander_publishes_no_command", "commanders:\n  - {process: graph, priority: 0}\n  - {process: other, priority: 5}\n" +
           process(kComponents) + "  - name: other\n    type: component\n    plugin: ros_adapter\n    namespace: /omni\n    parameters: [" +
           kPaper + "]\n",
       "", "key 'commanders': process 'other' publishes no wheel_command"},
      {"commander_shares_a_process", "commanders:\n  - {process: graph, priority: 0}\n" +
           process("    overrides: [\"*.time_mode=realtime\"]\n    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}, {plugin: teleop}]\n"),
       "", "key 'commanders': process 'graph' holds 2 nodes that publish wheel_command (/omni/controller, /omni/teleop)"},
      {"commanding_process_not_named", "commanders:\n  - {process: graph, priority: 0}\n" +
           process("    overrides: [\"*.time_mode=realtime\"]\n" + kComponents) + "  - name: stop\n    type: component\n    plugin: teleop\n    namespace: /omni\n    parameters: [" +
           kPaper + "]\n    overrides: [\"*.time_mode=realtime\"]\n",
       "", "key 'commanders': process 'stop' publishes wheel_command (/omni/teleop) but is not one of the commanders"},
      // A teleop or safety commander needs the wall clock.
      {"commander_in_lockstep", "commanders:\n  - {process: graph, priority: 0}\n  - {process: stop, priority: 5}\n" +
           process(kComponents) + "  - name: stop\n    type: component\n    plugin: teleop\n    namespace: /omni\n    parameters: [" +
           kPaper + "]\n",
       "", "teleop.time_mode"},
  };
}
}  // namespace

TEST(LaunchCheck, ShippedLaunchFilesAreValid) {
  for (const char* f : {"paper_container.yaml", "paper_processes.yaml", "paper_both.yaml"}) {
    const auto r = run_command(kOmni + " launch " + kSrc + "/bringup/" + f + " --check");
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.output;
  }
}

TEST(LaunchCheck, MistakesAreRefusedBeforeAnythingStarts) {
  const std::string logs = ::testing::TempDir() + "omni_launch_bad_logs_" + std::to_string(::getpid());
  run_command("rm -rf " + logs + " && mkdir -p " + logs);
  for (const auto& c : bad_launches()) {
    const std::string file = write(c.name, c.yaml);
    const auto check = run_command(kOmni + " launch " + file + " " + c.args + " --check");
    EXPECT_EQ(check.exit_code, 2) << c.name << ": " << check.output;
    EXPECT_NE(check.output.find(c.message), std::string::npos) << c.name << ": " << check.output;
    EXPECT_NE(check.output.find(file), std::string::npos) << c.name << " does not name the file: " << check.output;
    const auto launch = run_command(graph_env() + kOmni + " launch " + file + " " + c.args + " --log-dir " + logs);
    EXPECT_EQ(launch.exit_code, 2) << c.name << ": " << launch.output;
    EXPECT_NE(launch.output.find(c.message), std::string::npos) << c.name << ": " << launch.output;
  }
  // Nothing ran: no process wrote a log.
  EXPECT_EQ(run_command("ls -A " + logs).output, "");
}

// A fleet: each robot's commanders are arbitrated at its own plant, so two robots may give
// their controllers the same priority (of one robot they must differ: bad_launches()).
TEST(LaunchCheck, CommandersOfDifferentRobotsMayShareAPriority) {
  std::string text = "commanders:\n  - {process: a, priority: 0}\n  - {process: b, priority: 0}\nprocesses:\n";
  for (const char* r : {"a", "b"})
    text += std::string("  - name: ") + r + "\n    type: container\n    namespace: /" + r + "\n    parameters: [" + kPaper +
            "]\n    overrides: [\"*.time_mode=realtime\"]\n" + kComponents;
  const auto check = run_command(kOmni + " launch " + write("commanders_fleet", text) + " --check");
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

namespace {
std::set<int> pids_in(const std::string& text) {
  std::set<int> pids;
  const std::regex re("\\(pid ([0-9]+)\\)");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) pids.insert(std::stoi((*it)[1]));
  return pids;
}
bool alive(int pid) { return ::kill(pid, 0) == 0; }
}  // namespace

class LaunchSignal : public ::testing::TestWithParam<int> {};

TEST_P(LaunchSignal, StopsEveryProcessAndLeavesNoneBehind) {
  const int sig = GetParam();
  // A long run (the lockstep graph would take minutes), so it is surely mid-run.
  std::ifstream in(kPaper);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("duration: 60.0"), 14, "duration: 100000.0");
  const std::string params = write(std::string("long_") + std::to_string(sig), text);
  const std::string out = ::testing::TempDir() + "omni_launch_sig_" + std::to_string(sig) + "_" + std::to_string(::getpid()) + ".txt";
  Child launcher(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --verbose --arg params=" + params, out);
  ASSERT_TRUE(launcher.wait_for_output("started 'controller'", std::chrono::seconds(10))) << launcher.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::set<int> children = pids_in(launcher.output());
  ASSERT_EQ(children.size(), 4u) << launcher.output();
  for (int pid : children) EXPECT_TRUE(alive(pid)) << "child " << pid << " died before the signal";
  launcher.signal(sig);
  const int code = launcher.wait(std::chrono::seconds(15));
  EXPECT_EQ(code, 128 + sig) << launcher.output();
  for (int pid : children) EXPECT_FALSE(alive(pid)) << "child " << pid << " survived the launcher";
  EXPECT_NE(launcher.output().find(sig == SIGINT ? "SIGINT: stopping every process" : "SIGTERM: stopping every process"),
            std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Signals, LaunchSignal, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& info) { return info.param == SIGINT ? std::string("SIGINT") : std::string("SIGTERM"); });

TEST(LaunchSupervision, AFailingProcessIsReportedAndStopsTheLaunch) {
  // The controller process gets an override that fails at configure time only in that
  // process (a missing log directory is refused by the container before DDS starts).
  const std::string file = write("failing", "processes:\n"
      "  - name: graph\n    type: container\n    namespace: /omni\n    parameters: [" + kPaper + "]\n" +
      kComponents + "  - name: crasher\n    type: component\n    plugin: trajectory\n    node: other\n    namespace: /omni\n"
      "    parameters: [" + kPaper + "]\n    env: {OMNI_FASTDDS_PROFILE: /nonexistent/profile.xml}\n");
  const auto r = run_command(graph_env() + kOmni + " launch " + file + " --verbose");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("process 'crasher'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("exited with status"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stopping the launch (on_exit: shutdown)"), std::string::npos) << r.output;
  // The crasher shares the graph's namespace, so they wait for each other at start (the
  // start barrier); it exits before it is ready, and the launcher lets the graph go at once.
  EXPECT_NE(r.output.find("start barrier released"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("within 10 s"), std::string::npos) << r.output;
}

// The start barrier (components/core/src/launch_barrier.cpp): every process of a launch
// creates its endpoints only once every other process of it knows its participant, so that
// no endpoint announcement reaches a peer that would drop it (docs/design.md, "Start barrier"). A
// participant watching the domain from before the launch sees the launch's four
// participants before the first endpoint of any of them; the crasher above shows a process
// that exits before it is ready does not hold the others.
namespace {
namespace fdds = eprosima::fastdds::dds;
class DiscoveryLog : public fdds::DomainParticipantListener {
 public:
  using Clock = std::chrono::steady_clock;
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard<std::mutex> lk(mutex);
    participants.emplace(info.info.m_guid.guidPrefix, Clock::now());
  }
  void on_subscriber_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) endpoint(info.info.guid().guidPrefix);
  }
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) endpoint(info.info.guid().guidPrefix);
  }
  void endpoint(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
    std::lock_guard<std::mutex> lk(mutex);
    auto it = first_endpoint.find(p);
    if (it == first_endpoint.end()) first_endpoint.emplace(p, Clock::now());
  }
  std::mutex mutex;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Clock::time_point> participants, first_endpoint;
};
}  // namespace

TEST(LaunchStart, EveryProcessKnowsItsPeersBeforeAnyEndpointExists) {
  const int domain = omni::test::claim_domain();  // graph_env()'s
  {
    omni::core::ContextOptions o;  // loads the loopback profile into the factory
    o.domain_id = domain;
    o.profile_file = OMNI_LOOPBACK_PROFILE;
    omni::core::Context loader(o);
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos q;
  factory->get_default_participant_qos(q);
  q.name("launch_start_watcher");
  DiscoveryLog log;
  fdds::DomainParticipant* watcher = factory->create_participant(static_cast<fdds::DomainId_t>(domain), q, &log,
                                                                  fdds::StatusMask::none());
  ASSERT_NE(watcher, nullptr);
  const std::string logs = ::testing::TempDir() + "omni_launch_start_" + std::to_string(::getpid());
  run_command("rm -rf " + logs + " && mkdir -p " + logs);
  const auto r = run_command(graph_env() + kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --verbose --log-dir " + logs);
  watcher->set_listener(nullptr);
  factory->delete_participant(watcher);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("start barrier released"), std::string::npos) << r.output;
  std::lock_guard<std::mutex> lk(log.mutex);
  // The watcher is not in the barrier: it may itself miss a process's endpoints for a while
  // (the race the barrier removes inside the launch), so it needs all four participants and
  // the endpoints of at least one process.
  ASSERT_EQ(log.participants.size(), 4u) << "the four processes' participants";
  ASSERT_GE(log.first_endpoint.size(), 1u) << "no endpoint of the launch seen";
  auto last_participant = DiscoveryLog::Clock::time_point::min();
  auto first_endpoint = DiscoveryLog::Clock::time_point::max();
  for (const auto& [prefix, t] : log.participants) last_participant = std::max(last_participant, t);
  for (const auto& [prefix, t] : log.first_endpoint) {
    EXPECT_EQ(log.participants.count(prefix), 1u) << "an endpoint of a participant never discovered";
    first_endpoint = std::min(first_endpoint, t);
  }
  EXPECT_LE(last_participant, first_endpoint)
      << "an endpoint appeared "
      << std::chrono::duration<double, std::milli>(last_participant - first_endpoint).count()
      << " ms before the launch's last participant";
}

// issue 29: a graph that waits says for what. The controller (its own process, on_exit:
// continue) is SIGKILLed mid-run; the lockstep plant, retransmitting its step, names after
// 5 s the topic it waits on and the peer that should answer.
TEST(LaunchStart, AGraphStillWaitingSaysWhichTopicAndWhichPeer) {
  const std::string dir = ::testing::TempDir() + "omni_launch_wait_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  std::ofstream(dir + "/launch.yaml")
      << "processes:\n  - name: graph\n    type: container\n    namespace: /omni\n    parameters: [" << kPaper
      << "]\n    overrides: [\"plant.lockstep.max_speed=5\"]\n"
      << "    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}]\n"
      << "  - name: controller\n    type: component\n    plugin: controller\n    namespace: /omni\n    on_exit: continue\n"
      << "    parameters: [" << kPaper << "]\n";
  Child launch(graph_env() + kOmni + " launch " + dir + "/launch.yaml --verbose", dir + "/out.txt");
  ASSERT_TRUE(launch.wait_for_output("start barrier released", std::chrono::seconds(10))) << launch.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::smatch m;
  const std::string started = launch.output();
  ASSERT_TRUE(std::regex_search(started, m, std::regex("started 'controller' \\(pid ([0-9]+)\\)"))) << started;
  ::kill(std::stoi(m[1]), SIGKILL);
  EXPECT_TRUE(launch.wait_for_output("still waiting after", std::chrono::seconds(10))) << launch.output();
  const std::string out = launch.output();
  EXPECT_TRUE(std::regex_search(out, std::regex("/omni/plant: step [0-9]+: still waiting after [0-9.]+ s for wheel_command "
                                                "[0-9]+ on /omni/wheel_command \\([0-9]+ publisher\\(s\\) matched")))
      << out;
  launch.signal(SIGINT);
  launch.wait(std::chrono::seconds(10));
}
