// omni launch: start a graph from a launch file.
#include <unistd.h>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/launch.hpp"
#include "omni/core/container.hpp"
#include "omni/core/security.hpp"

namespace omni::cli {
namespace {

std::string self_exe() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find the omni executable (/proc/self/exe)");
  buf[n] = 0;
  return buf;
}

struct LaunchArgs {
  std::string file, host;
  std::vector<std::string> args, set_at;
  bool check = false;
  bringup::LaunchOptions o;
};

int launch(const Options& opts, LaunchArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<LaunchArgs>();
  o.description(
      "Starts the processes of a launch file (bringup/*.yaml), supervises them and stops them all on Ctrl-C / "
      "SIGTERM, or when one of them fails (on_exit: shutdown). Prints a line when a process starts, exits or "
      "respawns, and one with the outcome.");
  o.positional("FILE", a->file, "the launch file");
  o.list("--arg", a->args, "NAME=VALUE", "a launch argument");
  o.flag("--check", a->check, "validate the file and everything it names; start nothing");
  o.pairs("--set-at", a->set_at, "STEP [/NS/]NODE.KEY=VALUE",
          "change a run-time parameter of NODE at the start of control step STEP (the process that runs it)");
  o.option("--log-dir", a->o.log_dir, "DIR", "each namespace's controller writes <namespace>.log here (created when missing)");
  o.option("--profile", a->o.profile_file, "FASTDDS.xml", "Fast DDS XML profiles (default: $OMNI_FASTDDS_PROFILE)");
  o.option("--record", a->o.record, "FILE.mcap", "record every topic of the graph from its first message (docs/recording.md)");
  o.option("--secure", a->o.secure, "KEYSTORE", "run with DDS Security, each process with its enclave (docs/security.md)");
  o.option("--host", a->host, "NAME", "start only the processes of host NAME (docs/fleets.md)");
  o.flag("-q,--quiet", a->o.quiet, "print errors only, not the processes' start and exit lines");
  o.flag("-v,--verbose", a->o.verbose, "also print the start barrier and the recorder");
  o.footer(
      "Processes that share a namespace start together: each creates its DDS endpoints once all of them know "
      "each other (at most 3 s, then a warning). With --record, log time is sim time in lockstep, else the wall "
      "clock. --secure: nothing starts unless every enclave exists and is valid (with --check too).");
  return [o, a] { return launch(o, *a); };
}

int launch(const Options& opts, LaunchArgs& a) {
  bringup::LaunchOptions& o = a.o;
  const auto& launch_args = a.args;
  const bool check = a.check;
  const std::string& host = a.host;
  const std::vector<std::string> files{a.file};
  if (o.quiet && o.verbose) opts.fail("--quiet and --verbose exclude each other");
  if (!check) make_directory(opts, "--log-dir", o.log_dir);
  if (!check) make_parent_directory(opts, "--record", o.record);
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
    // --set-at: to the process(es) running that node.
    for (size_t i = 0; i + 1 < a.set_at.size(); i += 2) {
      char* end = nullptr;
      const long step = std::strtol(a.set_at[i].c_str(), &end, 10);
      if (a.set_at[i].empty() || *end != '\0' || step < 0)
        opts.fail("--set-at " + a.set_at[i] + ": the step is a whole number >= 0");
      const std::string& text = a.set_at[i + 1];
      const auto [ns, rest] = core::split_override_namespace(text);
      const std::string node = rest.substr(0, rest.find('.'));
      bool found = false;
      for (auto& p : d.processes)
        for (const auto& c : p.options.components) {
          const core::ComponentInfo* info = core::find_component(c.plugin);
          const std::string n = !c.node_name.empty() ? c.node_name : info ? info->default_node_name : c.plugin;
          if (n != node || (!ns.empty() && ns != core::component_namespace(p.options, c))) continue;
          p.options.set_at.emplace_back(step, text);
          found = true;
          break;
        }
      if (!found) throw bringup::LaunchError("--set-at " + text + ": no process of this launch runs node " + node);
    }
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

const Register reg("launch", "start, supervise and stop the processes of a launch file", define);

}  // namespace
}  // namespace omni::cli
