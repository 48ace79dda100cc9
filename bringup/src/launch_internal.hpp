// What the files of `omni launch` share inside bringup (launch_process.cpp,
// launch_recorder.cpp, launch_supervisor.cpp). Not installed; not an API.
#pragma once

#include <signal.h>
#include <sys/types.h>

#include <set>
#include <string>
#include <vector>

#include "omni/bringup/launch.hpp"

namespace omni::bringup::detail {

// realpath(3) of `path`, or `path` itself when it cannot be resolved.
std::string absolute_path(const std::string& path);

// --secure: every enclave the launch needs exists and passes the checks each process makes
// (security.hpp) before anything starts; then each process gets ROS 2's variables.
void secure_launch(LaunchDescription& d, const LaunchOptions& o);

// The namespaces of a process's components (its robots' topics).
std::set<std::string> namespaces_of(const LaunchProcess& p);

// The start barrier of a launch (components/core/src/launch_barrier.cpp): every process
// creates its endpoints only once it knows every other process's participant, and once
// every other process knows it. Otherwise an endpoint announced to a peer that does not yet
// know its sender is dropped there, and Fast DDS repairs it only ~65 ms later. Each process
// writes one byte on `ready` and closes it when it knows its peers (or exits); the launcher
// closes `go` when `ready` reads EOF. Only processes that share a namespace (a robot's
// topics) wait for each other: the robots of a fleet, one per process, start as soon as
// each is up.
struct StartBarrier {
  std::string token;
  int ready[2] = {-1, -1};
  int go[2] = {-1, -1};
  std::vector<std::string> peers;  // per process: its peers' indices, comma-separated ("": none, no barrier)
};

// Forks and starts process `p` (`omni container ...`, or o.run_in_child in the forked child
// when the launcher is single-threaded) in its own process group, in its host's network
// namespace, with its environment, CPU affinity and scheduling. Returns its pid.
pid_t spawn(const LaunchProcess& p, const LaunchOptions& o, const sigset_t& original_mask, bool respawned = false,
            const StartBarrier* barrier = nullptr, size_t index = 0);

// In a forked child: execv(cmd) or, failing that, say so and _exit(127).
[[noreturn]] void exec_or_exit(const std::vector<std::string>& cmd);

// After the processes are started: waits until each has closed the ready pipe (it knows its
// peers, or it exited), at most 10 s; then lets them all go on. Also at once when a process
// has exited or SIGINT/SIGTERM is pending.
void release_start_barrier(StartBarrier& b, bool verbose);

// --record: starts `omni record FILE --ns <every namespace>` (with --use-sim-time for a
// lockstep simulation) and waits (up to 10 s) until it has created its readers, whose number
// it returns in `readers`. Returns its pid.
pid_t start_recorder(const LaunchDescription& d, const LaunchOptions& o, const sigset_t& original_mask,
                     size_t& readers);

// Every process of the graph creates its DDS writers only once it has discovered the
// recorder's `readers` readers (OMNI_WAIT_FOR_READERS).
void wait_for_recorder(LaunchDescription& d, size_t readers);

}  // namespace omni::bringup::detail
