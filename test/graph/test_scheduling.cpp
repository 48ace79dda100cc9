// Real-time scheduling from the launch file: scheduling.fifo_priority puts the executor
// thread (the control path) under SCHED_FIFO and only it, or with threads: all every thread
// of the process (Fast DDS's receive threads are on the control path too); scheduling.cpus pins the whole
// process; without CAP_SYS_NICE a warning says so and the process runs on; mistakes are
// refused before anything starts.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"

using omni::test::Child;
using omni::test::graph_env;
using omni::test::run_command;

namespace {
std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Field 41 of /proc/<pid>/task/<tid>/stat: the scheduling policy (1 = SCHED_FIFO).
int policy_of(const std::string& stat) {
  std::istringstream in(stat.substr(stat.rfind(')') + 2));  // fields from 3 on
  std::string field;
  for (int i = 3; i <= 41 && (in >> field); ++i) {
    if (i == 41) return std::stoi(field);
  }
  return -1;
}

std::string launch_file(const std::string& dir, const std::string& name, const std::string& scheduling) {
  const std::string path = dir + "/" + name + ".yaml";
  // One process holding the whole graph (launch --check refuses a graph whose inputs nobody
  // publishes), paced to real time over a run of 100000 s: it runs until stopped.
  std::ofstream(path) << "processes:\n  - name: traj\n    type: container\n    namespace: /omni\n"
                      << "    components: [{plugin: trajectory}, {plugin: plant}, {plugin: observer}, {plugin: controller}]\n"
                      << "    overrides: [\"*.duration=100000\", \"plant.lockstep.max_speed=1\"]\n"
                      << "    parameters: [" << OMNI_SOURCE_DIR << "/config/paper_scenario.yaml]\n"
                      << scheduling;
  return path;
}

pid_t only_child(pid_t parent) {
  const auto r = run_command("pgrep -P " + std::to_string(parent));
  return r.exit_code == 0 ? static_cast<pid_t>(std::stol(r.output)) : -1;
}
}  // namespace

namespace {
struct Policies {
  int main_policy = -1;  // of the main (executor) thread
  int fifo = 0;          // threads under SCHED_FIFO
  int other = 0;         // threads under any other policy
};

// Starts the launch file with `scheduling`, reads every thread's policy of its one process
// (and checks the affinity when `cpu0` is set); false if SCHED_FIFO is not permitted here.
bool run_and_read_policies(const std::string& name, const std::string& scheduling, const std::string& ready,
                           bool cpu0, Policies& out) {
  const std::string dir = ::testing::TempDir() + "omni_sched_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string file = launch_file(dir, "fifo", scheduling);
  // The graph, paced to real time over 100000 s, runs until stopped.
  Child launch(graph_env() + OMNI_BIN + " launch " + file, dir + "/launch.txt");
  for (int i = 0; i < 400 && launch.output().find("runs SCHED_FIFO") == std::string::npos &&
                  launch.output().find("not permitted") == std::string::npos;
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (launch.output().find("not permitted") != std::string::npos) {
    launch.signal(SIGTERM);
    launch.wait(std::chrono::seconds(10));
    return false;
  }
  EXPECT_TRUE(launch.wait_for_output(ready, std::chrono::seconds(20))) << launch.output();
  const pid_t pid = only_child(launch.pid());
  EXPECT_GT(pid, 0);
  if (pid > 0) {
    if (cpu0) {
      EXPECT_NE(read_file("/proc/" + std::to_string(pid) + "/status").find("Cpus_allowed_list:\t0\n"),
                std::string::npos)
          << read_file("/proc/" + std::to_string(pid) + "/status");
    }
    const std::string task_dir = "/proc/" + std::to_string(pid) + "/task";
    if (DIR* d = ::opendir(task_dir.c_str())) {
      while (dirent* e = ::readdir(d)) {
        if (e->d_name[0] == '.') continue;
        const int policy = policy_of(read_file(task_dir + "/" + e->d_name + "/stat"));
        if (std::to_string(pid) == e->d_name) out.main_policy = policy;
        (policy == 1 ? out.fifo : out.other)++;
      }
      ::closedir(d);
    } else {
      ADD_FAILURE() << "cannot read " << task_dir;
    }
  }
  launch.signal(SIGTERM);
  EXPECT_NE(launch.wait(std::chrono::seconds(10)), -1);
  return true;
}

const char* const kNotPermitted =
    "SCHED_FIFO is not permitted for this user (no CAP_SYS_NICE, RLIMIT_RTPRIO too low); the warning path is "
    "tested by WithoutPermissionAWarningAndTheProcessRunsOn";
}  // namespace

TEST(Scheduling, FifoPriorityForTheExecutorThreadAndAffinityForTheProcess) {
  Policies p;
  // Callbacks stay on that thread (not on Fast DDS's receive threads, the default).
  if (!run_and_read_policies("executor", "    scheduling: {fifo_priority: 10, cpus: [0]}\n",
                             "runs SCHED_FIFO priority 10; every callback runs on it (dispatch: executor)", true, p))
    GTEST_SKIP() << kNotPermitted;
  EXPECT_EQ(p.main_policy, 1) << "the executor (main) thread is not SCHED_FIFO";
  EXPECT_EQ(p.fifo, 1) << "only the executor thread runs SCHED_FIFO";
  EXPECT_GT(p.other, 2) << "Fast DDS's own threads keep the normal policy";
}

TEST(Scheduling, ThreadsAllPutsEveryThreadOfTheProcessUnderFifo) {
  Policies p;
  if (!run_and_read_policies("all", "    scheduling: {fifo_priority: 12, threads: all}\n",
                             "runs SCHED_FIFO priority 12", false, p))
    GTEST_SKIP() << kNotPermitted;
  EXPECT_EQ(p.main_policy, 1);
  EXPECT_GT(p.fifo, 2) << "Fast DDS's threads (receive, event) run SCHED_FIFO too";
  EXPECT_EQ(p.other, 0) << "every thread runs SCHED_FIFO";
}

TEST(Scheduling, WithoutPermissionAWarningAndTheProcessRunsOn) {
  const std::string dir = ::testing::TempDir() + "omni_sched_noperm_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  const std::string file = launch_file(dir, "fifo", "    scheduling: {fifo_priority: 10}\n");
  // Drop CAP_SYS_NICE (effective, inheritable and bounding) and any RT rlimit.
  Child launch(graph_env() + "prlimit --rtprio=0 setpriv --inh-caps=-sys_nice --bounding-set=-sys_nice " + OMNI_BIN +
                   " launch " + file,
               dir + "/launch.txt");
  ASSERT_TRUE(launch.wait_for_output("not permitted", std::chrono::seconds(20))) << launch.output();
  EXPECT_NE(launch.output().find("running at normal priority"), std::string::npos) << launch.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(launch.wait(std::chrono::milliseconds(1)), -1) << "the launch stopped: " << launch.output();
  launch.signal(SIGTERM);
  EXPECT_NE(launch.wait(std::chrono::seconds(10)), -1);
}

TEST(Scheduling, MistakesAreRefusedBeforeAnythingStarts) {
  const std::string dir = ::testing::TempDir() + "omni_sched_bad_" + std::to_string(::getpid());
  run_command("rm -rf " + dir + " && mkdir -p " + dir);
  auto refused = [&](const std::string& name, const std::string& scheduling, const std::string& expected, bool check) {
    const std::string file = launch_file(dir, name, scheduling);
    const auto r = run_command(graph_env() + OMNI_BIN + " launch " + (check ? "--check " : "") + file);
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << name << ": " << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << name << ": " << r.output;
  };
  refused("zero", "    scheduling: {fifo_priority: 0}\n", "processes[0].scheduling.fifo_priority", true);
  refused("high", "    scheduling: {fifo_priority: 100}\n", "expected an integer in [1, 99]", true);
  refused("key", "    scheduling: {priority: 5}\n", "priority", true);
  refused("cpu", "    scheduling: {cpus: [1024]}\n", "processes[0].scheduling.cpus[0]", true);
  refused("empty", "    scheduling: {cpus: []}\n", "non-empty list", true);
  refused("threads", "    scheduling: {fifo_priority: 5, threads: some}\n", "'some' is not one of executor, all", true);
  refused("alone", "    scheduling: {threads: all}\n", "scheduling.threads': needs fifo_priority", true);
  // A CPU this machine does not have: refused when the launch starts, nothing started.
  refused("absent", "    scheduling: {cpus: [1000]}\n", "scheduling.cpus names CPU 1000", false);
}
