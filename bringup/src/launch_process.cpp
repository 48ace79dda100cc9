// The processes of a launch: their enclaves under --secure, their command lines, fork/exec
// (network namespace, CPU affinity, SCHED_FIFO) and the start barrier between them.
#include "launch_internal.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "omni/core/security.hpp"

namespace omni::bringup {

std::string process_enclave(const LaunchProcess& p) {
  if (!p.enclave.empty()) return p.enclave;
  std::vector<std::string> nodes;
  for (const auto& c : p.options.components) {
    const auto* info = core::find_component(c.plugin);
    nodes.push_back(!c.node_name.empty() || info == nullptr ? c.node_name : info->default_node_name);
  }
  return core::security::default_enclave(
      nodes.size() == 1 ? core::component_namespace(p.options, p.options.components.front()) : p.options.ns, p.name, nodes);
}

namespace detail {

std::string absolute_path(const std::string& path) {
  char buf[PATH_MAX];
  return ::realpath(path.c_str(), buf) != nullptr ? std::string(buf) : path;
}

void secure_launch(LaunchDescription& d, const LaunchOptions& o) {
  const auto need = [&o](const std::string& who, const std::string& enclave) {
    try {
      core::security::check_enclave(o.secure, enclave);
    } catch (const core::security::SecurityError& e) {
      throw LaunchError("--secure " + o.secure + ": " + who + " needs enclave " + enclave + ": " + e.what());
    }
  };
  for (const auto& p : d.processes) need("process '" + p.name + "'", process_enclave(p));
  if (!o.record.empty()) need("the recorder (--record)", kRecorderEnclave);
  const std::string keystore = absolute_path(o.secure);
  for (auto& p : d.processes) {
    p.env["ROS_SECURITY_ENABLE"] = "true";
    p.env["ROS_SECURITY_STRATEGY"] = "Enforce";
    p.env["ROS_SECURITY_KEYSTORE"] = keystore;
    p.env["ROS_SECURITY_ENCLAVE_OVERRIDE"] = process_enclave(p);
  }
}

}  // namespace detail

std::vector<std::string> process_command(const LaunchProcess& p, const LaunchOptions& o, bool respawned) {
  std::vector<std::string> cmd = {o.self_exe, "container", "--name", p.name, "--ns", p.options.ns};
  for (const auto& f : p.options.param_files) { cmd.push_back("--params"); cmd.push_back(f); }
  for (const auto& s : p.options.overrides) { cmd.push_back("--set"); cmd.push_back(s); }
  for (const auto& [step, s] : p.options.set_at) {
    cmd.push_back("--set-at");
    cmd.push_back(std::to_string(step));
    cmd.push_back(s);
  }
  for (const auto& c : p.options.components) {
    cmd.push_back("--component");
    cmd.push_back((c.node_name.empty() ? c.plugin : c.plugin + ":" + c.node_name) + (c.ns.empty() ? "" : "@" + c.ns));
  }
  for (const auto& l : p.options.libraries) { cmd.push_back("--load"); cmd.push_back(l); }
  if (!o.log_dir.empty()) { cmd.push_back("--log-dir"); cmd.push_back(o.log_dir); }
  if (!o.profile_file.empty()) { cmd.push_back("--profile"); cmd.push_back(o.profile_file); }
  if (respawned) cmd.push_back("--resume");
  return cmd;
}

namespace detail {

namespace {
// The launcher has only its main thread (fork without exec is safe only then: a child
// would inherit a lock some other thread held).
bool single_threaded() {
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr) return false;
  int n = 0;
  while (const dirent* e = ::readdir(tasks))
    if (e->d_name[0] != '.') ++n;
  ::closedir(tasks);
  return n == 1;
}
}  // namespace

std::set<std::string> namespaces_of(const LaunchProcess& p) {
  std::set<std::string> out;
  for (const auto& c : p.options.components) out.insert(core::component_namespace(p.options, c));
  return out;
}

void exec_or_exit(const std::vector<std::string>& cmd) {
  std::vector<char*> argv;
  for (const auto& a : cmd) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  std::fprintf(stderr, "omni launch: cannot start %s: %s\n", argv[0], std::strerror(errno));
  ::_exit(127);
}

pid_t spawn(const LaunchProcess& p, const LaunchOptions& o, const sigset_t& original_mask, bool respawned,
            const StartBarrier* barrier, size_t index) {
  const auto cmd = process_command(p, o, respawned);
  const bool in_process = o.run_in_child && single_threaded();
  std::fflush(nullptr);  // nothing buffered is written twice, by the launcher and by its child
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // The child dies with the launcher even if the launcher is killed outright.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    ::setpgid(0, 0);
    ::sigprocmask(SIG_SETMASK, &original_mask, nullptr);
    if (!p.netns.empty()) {  // its host's network namespace (as `ip netns exec`, network only)
      const int fd = ::open(netns_path(p.netns).c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) {
        std::fprintf(stderr, "omni launch: process '%s' cannot enter network namespace %s of host '%s': %s\n",
                     p.name.c_str(), netns_path(p.netns).c_str(), p.host.c_str(), std::strerror(errno));
        ::_exit(127);
      }
      ::close(fd);
    }
    for (const auto& [k, v] : p.env) ::setenv(k.c_str(), v.c_str(), 1);
    ::unsetenv("OMNI_LAUNCH_BARRIER");
    if (barrier != nullptr) {
      ::close(barrier->ready[0]);  // the launcher's ends (a child that does not exec keeps its fds)
      ::close(barrier->go[1]);
      if (barrier->peers[index].empty()) {  // it waits for nobody, and nobody waits for it
        ::close(barrier->ready[1]);
        ::close(barrier->go[0]);
      } else {
        ::fcntl(barrier->ready[1], F_SETFD, 0);  // these two survive exec
        ::fcntl(barrier->go[0], F_SETFD, 0);
        const std::string v = barrier->token + ":" + std::to_string(index) + ":" + barrier->peers[index] + ":" +
                              std::to_string(barrier->ready[1]) + ":" + std::to_string(barrier->go[0]);
        ::setenv("OMNI_LAUNCH_BARRIER", v.c_str(), 1);
      }
    }
    if (!p.cpus.empty()) {  // every thread the process makes inherits the mask
      cpu_set_t set;
      CPU_ZERO(&set);
      for (int c : p.cpus) CPU_SET(c, &set);
      if (::sched_setaffinity(0, sizeof set, &set) != 0)
        std::fprintf(stderr, "omni launch: warning: process '%s': CPU affinity not applied: %s\n", p.name.c_str(),
                     std::strerror(errno));
    }
    if (p.fifo_priority > 0 && p.fifo_all_threads) {
      // The whole process, from before exec: every thread it makes (Fast DDS's receive,
      // event and discovery threads, the executor) inherits SCHED_FIFO.
      sched_param sp{};
      sp.sched_priority = p.fifo_priority;
      if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
        std::fprintf(stderr,
                     "omni launch: warning: process '%s': SCHED_FIFO priority %d for all its threads not permitted "
                     "(%s; needs CAP_SYS_NICE or RLIMIT_RTPRIO >= %d): running at normal priority\n",
                     p.name.c_str(), p.fifo_priority, std::strerror(errno), p.fifo_priority);
      else
        std::fprintf(stderr, "omni launch: process '%s': all threads run SCHED_FIFO priority %d\n", p.name.c_str(),
                     p.fifo_priority);
    }
    if (p.fifo_priority > 0) ::setenv("OMNI_SCHED_FIFO_PRIORITY", std::to_string(p.fifo_priority).c_str(), 1);
    if (in_process) {
      // The same command, already loaded: run it here and exit as its process would
      // (static destructors and stdio flushed by exit()).
      const int status = o.run_in_child(std::vector<std::string>(cmd.begin() + 1, cmd.end()));
      std::exit(status);
    }
    exec_or_exit(cmd);
  }
  ::setpgid(pid, pid);
  return pid;
}

void release_start_barrier(StartBarrier& b, bool verbose) {
  ::close(b.ready[1]);
  ::close(b.go[0]);
  const auto t0 = std::chrono::steady_clock::now();
  const auto deadline = t0 + std::chrono::seconds(10);
  bool eof = false;
  while (!eof) {
    sigset_t pending;
    sigpending(&pending);
    if (sigismember(&pending, SIGINT) || sigismember(&pending, SIGTERM)) break;
    siginfo_t ended{};
    if (::waitid(P_ALL, 0, &ended, WEXITED | WNOHANG | WNOWAIT) == 0 && ended.si_pid != 0) break;  // not reaped
    if (std::chrono::steady_clock::now() > deadline) {
      std::fprintf(stderr, "omni launch: not every process knew its peers within 10 s; letting them all start\n");
      break;
    }
    pollfd pfd{b.ready[0], POLLIN, 0};
    if (::poll(&pfd, 1, 20) <= 0) continue;
    char buf[64];
    const ssize_t got = ::read(b.ready[0], buf, sizeof buf);
    eof = got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN);
  }
  ::close(b.go[1]);  // EOF in every process: go
  ::close(b.ready[0]);
  if (verbose)
    std::fprintf(stderr, "omni launch: start barrier released %.1f ms after the processes were started\n",
                 std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace detail
}  // namespace omni::bringup
