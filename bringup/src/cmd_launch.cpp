// omni launch: start a graph from a launch file.
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <sys/stat.h>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/launch.hpp"
#include "omni/core/security.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni launch FILE [--arg name=value ...] [--check] [--log-dir DIR] [--profile FASTDDS.xml] [--verbose]\n"
    "                   [--record FILE.mcap] [--secure KEYSTORE] [--host NAME]\n\n"
    "Starts the processes of a launch file (bringup/*.yaml), supervises them and stops them\n"
    "all on Ctrl-C / SIGTERM, or when one of them fails (on_exit: shutdown). --check validates\n"
    "the launch file and everything it names (components, parameter files and values,\n"
    "arguments, unique names) without starting anything. Processes that share a namespace\n"
    "start together: each creates its DDS endpoints only once all of them know each other's\n"
    "participants (OMNI_LAUNCH_BARRIER; at most 3 s, then a warning). --log-dir makes the controller of\n"
    "every namespace write its 34-column log there (<namespace>.log). --record records every\n"
    "topic of the graph into FILE.mcap (see omni record, docs/recording.md) from the first\n"
    "message; log time is sim time when the simulator runs in lockstep, else the wall clock.\n"
    "--secure runs the graph with DDS Security (see omni security): every process joins with\n"
    "its enclave of KEYSTORE (its `enclave:` key, else /<ns>/<node> for one component,\n"
    "/<ns>/<process name> for a container of several; /omni_record for --record), set through\n"
    "ROS_SECURITY_ENABLE/KEYSTORE/STRATEGY=Enforce/ENCLAVE_OVERRIDE; nothing starts unless every\n"
    "enclave exists and is valid (with --check too).\n"
    "A launch over several hosts declares `hosts:` (NAME: {netns: NAMESPACE, env: {...}}) and\n"
    "gives processes `host: NAME`: each process runs in its host's Linux network namespace\n"
    "(`ip netns` name or absolute path; entered with setns(2)) with its host's env added (e.g.\n"
    "ROS_DISCOVERY_SERVER). --host NAME starts only the processes of host NAME: one\n"
    "`omni launch --host NAME` per machine of a real deployment.\n";

std::string self_exe() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the omni executable (/proc/self/exe)");
  buf[n] = 0;
  return buf;
}

int launch(const std::vector<std::string>& argv) {
  Args args("launch", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  const auto launch_args = args.values("arg");
  const bool check = args.flag("check");
  bringup::LaunchOptions o;
  o.log_dir = args.value("log-dir");
  o.profile_file = args.value("profile");
  o.verbose = args.flag("verbose");
  o.record = args.value("record");
  o.secure = args.value("secure");
  const std::string host = args.value("host");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) args.usage_error("expected one launch file");
  if (!o.log_dir.empty()) {
    struct stat st;
    if (::stat(o.log_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      args.usage_error("--log-dir " + o.log_dir + " is not a directory");
  }
  o.self_exe = self_exe();
  if (g_command_runner != nullptr)
    o.run_in_child = [](const std::vector<std::string>& a) { return g_command_runner(a.at(0), {a.begin() + 1, a.end()}); };
  try {
    auto d = bringup::load_launch(files[0], launch_args);
    // --host first (a host that is not in the file, or runs nothing, is the mistake to name),
    // then the whole file, whichever host runs here.
    const bringup::LaunchDescription share = host.empty() ? d : bringup::select_host(d, host);
    bringup::check_launch(d);
    d = share;
    if (check && !o.secure.empty()) {
      for (const auto& p : d.processes) {
        const std::string enclave = bringup::process_enclave(p);
        try {
          core::security::check_enclave(o.secure, enclave);
        } catch (const core::security::SecurityError& e) {
          throw bringup::LaunchError("--secure " + o.secure + ": process '" + p.name + "' needs enclave " + enclave + ": " + e.what());
        }
        std::printf("%s: enclave %s ok\n", p.name.c_str(), enclave.c_str());
      }
    }
    if (check) {
      for (const auto& [name, h] : d.hosts) {
        std::string procs;
        for (const auto& p : d.processes)
          if (p.host == name) procs += (procs.empty() ? "" : ", ") + p.name;
        if (!procs.empty())
          std::printf("host %s (%s): %s\n", name.c_str(), h.netns.empty() ? "this network namespace" : ("netns " + h.netns).c_str(),
                      procs.c_str());
      }
      std::printf("%s: ok (%zu processes)\n", files[0].c_str(), d.processes.size());
      return kExitOk;
    }
    return bringup::run_launch(d, o);
  } catch (const bringup::LaunchError& e) {
    std::fprintf(stderr, "omni launch: %s\n", e.what());
    return kExitUsage;
  }
}

const Register reg("launch", "start, supervise and stop the processes of a launch file", launch);

}  // namespace
}  // namespace omni::cli
