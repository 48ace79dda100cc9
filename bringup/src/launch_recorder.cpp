// omni launch --record: the recorder process, started before the graph and waited for.
#include "launch_internal.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>

#include "omni/scenario/timing.hpp"

namespace omni::bringup {

namespace {
// A launch whose simulator (a plant component) runs in lockstep: its recording's log time is
// sim time (omni record --use-sim-time). Realtime graphs and hardware keep the wall clock.
bool lockstep_simulation(const LaunchDescription& d) {
  for (const auto& p : d.processes) {
    for (const auto& c : p.options.components) {
      if (c.plugin != "plant") continue;
      try {
        const auto params = core::node_parameters(p.options, core::component_namespace(p.options, c),
                                                  c.node_name.empty() ? c.plugin : c.node_name);
        if (scenario::load_timing(params).mode == scenario::TimeMode::Lockstep) return true;
      } catch (const std::exception&) {
        // validated before the launch starts; an unreadable one is reported there
      }
    }
  }
  return false;
}
}  // namespace

namespace detail {

pid_t start_recorder(const LaunchDescription& d, const LaunchOptions& o, const sigset_t& original_mask,
                     size_t& readers) {
  std::vector<std::string> cmd = {o.self_exe, "record", o.record, "--quiet"};
  std::set<std::string> namespaces;
  for (const auto& p : d.processes) namespaces.merge(namespaces_of(p));
  for (const auto& ns : namespaces) { cmd.push_back("--ns"); cmd.push_back(ns); }
  if (lockstep_simulation(d)) cmd.push_back("--use-sim-time");
  if (!o.profile_file.empty()) { cmd.push_back("--profile"); cmd.push_back(o.profile_file); }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  cmd.push_back("--ready-fd");
  cmd.push_back(std::to_string(fds[1]));
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the recorder closes its file when the launcher dies
    ::setpgid(0, 0);
    ::sigprocmask(SIG_SETMASK, &original_mask, nullptr);
    ::fcntl(fds[1], F_SETFD, 0);  // the ready pipe survives exec
    if (!o.secure.empty()) {  // checked by secure_launch()
      ::setenv("ROS_SECURITY_ENABLE", "true", 1);
      ::setenv("ROS_SECURITY_STRATEGY", "Enforce", 1);
      ::setenv("ROS_SECURITY_KEYSTORE", absolute_path(o.secure).c_str(), 1);
      ::setenv("ROS_SECURITY_ENCLAVE_OVERRIDE", kRecorderEnclave, 1);
    }
    exec_or_exit(cmd);
  }
  ::setpgid(pid, pid);
  ::close(fds[1]);
  pollfd pfd{fds[0], POLLIN, 0};
  char buf[32] = {0};
  const bool ready = ::poll(&pfd, 1, 10000) == 1 && ::read(fds[0], buf, sizeof buf - 1) > 0 &&
                     (readers = std::strtoul(buf, nullptr, 10)) > 0;
  ::close(fds[0]);
  if (!ready) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    throw LaunchError("--record " + o.record + ": the recorder did not start");
  }
  return pid;
}

void wait_for_recorder(LaunchDescription& d, size_t readers) {
  for (auto& p : d.processes) p.env["OMNI_WAIT_FOR_READERS"] = "omni_record:" + std::to_string(readers);
}

}  // namespace detail
}  // namespace omni::bringup
