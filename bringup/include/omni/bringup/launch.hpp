// Launch files (YAML, in the spirit of ROS 2's YAML launch files): which components run,
// in which process, in which namespace, with which parameter files and environment.
//
//   arguments:                        # launch arguments: --arg name=value
//     controller: {default: intelligent, choices: [intelligent, conventional]}
//   hosts:                            # optional: the machines of a launch spread over several hosts
//     robot: {netns: $(arg ns_robot), env: {ROS_DISCOVERY_SERVER: "10.77.0.1:11811"}}
//     laptop: {}                      # netns: run its processes in this Linux network namespace
//                                     #   (a name of `ip netns`, or an absolute path such as
//                                     #   /proc/PID/ns/net; empty: the launcher's); env: added
//                                     #   to each of its processes (their own env wins)
//   processes:
//     - name: graph                   # unique
//       host: robot                   # one of `hosts:` (default: no host, the launcher's machine);
//                                     #   omni launch --host NAME starts only NAME's processes
//       type: container               # container (several components) | component (one)
//       namespace: /omni
//       parameters: [../config/paper_scenario.yaml]   # relative to this file
//       overrides: ["controller.type=$(arg controller)"]
//       env: {OMNI_EXAMPLE: "1"}
//       on_exit: shutdown             # shutdown (default): the launch stops when it exits | continue
//       respawn: on_failure           # never (default) | on_failure: restart it when it fails,
//       respawn_delay: 0.5            #   after this many seconds, doubling each time (max 8 s),
//       respawn_limit: 5              #   at most this many times; a respawned process gets
//                                     #   --resume (its controller loads its last checkpoint)
//       enclave: /omni/graph          # DDS Security enclave under omni launch --secure
//                                     #   (default: see process_enclave())
//       scheduling:                   # optional: the executor thread (every callback: the
//         fifo_priority: 80           #   control path) runs SCHED_FIFO at this priority (1-99)
//         threads: executor           #   where permitted (else a warning); threads: all puts
//                                     #   every thread of the process (Fast DDS's receive and
//                                     #   event threads too) under it, from before exec
//         cpus: [1]                   #   cpus pins the whole process (a CPU the machine
//                                     #   lacks is refused)
//       components:
//         - plugin: trajectory        # node: optional node name (default: the plugin's)
//         - plugin: plant
//           namespace: /robot_1       # optional: this component's own namespace (default: the process's)
//           overrides: ["rate=800"]   # optional: key=value for this component only
//         - components: [{plugin: trajectory}, {plugin: plant}]   # a group: components sharing a
//           namespace: /robot_$(index)                            #   namespace (a robot), with
//           overrides: ["trajectory.circle.center=[$(index 1.5), 0.0]"]  # node.key / *.key in it only
//           repeat: 10                #   10 copies, $(index) = the group's copy (0..9)
//           spread: blocks            #   optional, with a process repeat: K: the 10 copies are dealt out
//                                     #   over the K processes (blocks | round_robin) instead of each
//                                     #   process getting all 10
//
// A `component` process names one plugin with `plugin:` (and optional `node:`) instead
// of `components:`. Substitutions: $(arg NAME), $(env NAME), $(dirname) (this file's folder).
// `repeat: N` (N may be an argument) makes N copies of a process, a fleet: in copy i,
// $(index) is i and $(index SCALE) is i * SCALE (e.g. a per-robot offset); a name without
// $(index) get _<i> appended. The same repeat: on an entry of `components:` makes copies
// inside one container (several robots in one process, each in its own namespace).
// bringup/fleet.yaml is an example of both.
#pragma once

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "omni/core/container.hpp"

namespace omni::bringup {

class LaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LaunchArgument {
  std::string name, default_value, description;
  std::vector<std::string> choices;
  bool has_default = false;
};

enum class OnExit { Shutdown, Continue };

struct LaunchProcess {
  std::string name;
  bool container = true;
  core::ContainerOptions options;
  std::map<std::string, std::string> env;
  OnExit on_exit = OnExit::Shutdown;
  bool respawn = false;        // restart on failure (ROS 2 launch's respawn)
  double respawn_delay = 0.5;  // s before the first restart; doubles each time, up to 8 s
  int respawn_limit = 5;
  std::string enclave;         // DDS Security enclave ("" -> process_enclave()'s rule)
  std::string host;            // a key of LaunchDescription::hosts, or "" (no host)
  std::string netns;           // its host's network namespace ("" -> the launcher's)
  // scheduling: the control path's real-time priority and the process's CPUs.
  int fifo_priority = 0;       // SCHED_FIFO priority 1-99 of the executor thread (0: normal)
  bool fifo_all_threads = false;  // threads: all -- every thread of the process at that priority
  std::vector<int> cpus;       // CPU affinity of the whole process (empty: all CPUs)
};

// A host of a launch spread over several machines (or network namespaces standing for them).
struct LaunchHost {
  std::string name;
  std::string netns;  // network namespace its processes enter (ip netns name or absolute path); "": the launcher's
  std::map<std::string, std::string> env;  // added to each of its processes (a process's own env wins)
};

// A process that may command the robot (the launch file's `commanders:`), with its priority
// (the higher commands over the lower) and the time it holds the robot after its newest
// command (graph seconds). See docs/security.md "Several commanders".
struct LaunchCommander {
  std::string process;
  int priority = 0;
  double hold = 0.0;
};

struct LaunchDescription {
  std::string file;
  std::vector<LaunchCommander> commanders;  // empty: one commander token for the whole launch
  std::vector<LaunchArgument> arguments;
  std::map<std::string, std::string> argument_values;  // resolved
  std::vector<LaunchProcess> processes;
  std::map<std::string, LaunchHost> hosts;
  // One host's share (select_host): the graph-wide checks of check_launch (every input has a
  // publisher, every "/**" key is read, every parameter-file section names a node) were made
  // on the whole file and are not repeated on the share.
  bool one_host_only = false;
};

// Parses and resolves a launch file with "name=value" arguments. Throws LaunchError naming
// the file and the key for any mistake (unknown key, bad argument, duplicate names...).
LaunchDescription load_launch(const std::string& file, const std::vector<std::string>& arguments);

// Everything a launch needs, checked without starting anything: every process's components
// exist, node names are unique per namespace across the launch, parameter files load and
// validate, every input topic of every component has a publisher in the launch, every
// "/**" key is read by some node and every parameter-file section names a node.
// Throws LaunchError.
void check_launch(const LaunchDescription& launch);

// --host NAME: the launch with only the processes of host NAME (a real multi-host deployment
// runs one `omni launch --host NAME` per machine). Throws LaunchError for a host the file does
// not declare, or one that runs no process.
LaunchDescription select_host(const LaunchDescription& launch, const std::string& host);

// The path of a host's network namespace: /run/netns/NAME for an `ip netns` name.
std::string netns_path(const std::string& netns);

struct LaunchOptions {
  std::string log_dir;
  std::string profile_file;
  std::string self_exe;  // the omni executable to start processes with
  // When set (omni launch, from omni::cli::g_command_runner), a process runs its command
  // (process_command() without argv[0]) through this in the forked child, instead of
  // exec'ing self_exe: the executable is already loaded, so each process saves its
  // dynamic linking and library initialisation (Fast DDS is linked BIND_NOW). Only while the launcher has one thread (else fork + exec).
  std::function<int(const std::vector<std::string>& args)> run_in_child;
  // What the launcher prints on stderr. Default: one line when a process starts (name, pid),
  // exits or respawns, and a last line with the outcome. quiet: errors only. verbose: also
  // the start barrier and the recorder.
  bool verbose = false;
  bool quiet = false;
  // --record FILE.mcap: an `omni record` child records every namespace of the launch from
  // its first message (started and matched before the graph, stopped after it).
  std::string record;
  // --secure DIR: DDS Security with this keystore (omni security create-keystore); every
  // process gets its enclave (process_enclave()) through ROS 2's ROS_SECURITY_* variables.
  std::string secure;
};

// The DDS Security enclave of a process: its `enclave:` key if given, else
// core::security::default_enclave(): /<ns>/<node> for a process with one component,
// /<ns>/<process name> for a container of several. The --record recorder uses
// kRecorderEnclave.
std::string process_enclave(const LaunchProcess& p);
inline constexpr const char* kRecorderEnclave = "/omni_record";

// Starts every process, supervises them, stops all on SIGINT/SIGTERM or (by default) when
// one exits; returns 0 when every process ended with status 0.
int run_launch(const LaunchDescription& launch, const LaunchOptions& options);

// The command line a process of the launch runs ("omni container ...").
// A respawned process also gets --resume.
std::vector<std::string> process_command(const LaunchProcess& p, const LaunchOptions& options, bool respawned = false);

}  // namespace omni::bringup
