// run_launch: starts the processes, releases the start barrier, respawns failed ones and
// stops the launch (SIGINT/SIGTERM, a process that exits with on_exit: shutdown).
#include "launch_internal.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

namespace omni::bringup {

using namespace detail;

namespace {
struct Child {
  const LaunchProcess* process = nullptr;
  pid_t pid = -1;
  bool running = false;
  int status = 0;
  int respawns = 0;
  bool respawn_pending = false;
  std::chrono::steady_clock::time_point respawn_at;
};

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  return "ended";
}
}  // namespace

int run_launch(const LaunchDescription& launch, const LaunchOptions& o) {
  const auto launch_start = std::chrono::steady_clock::now();
  check_launch(launch);  // nothing starts unless everything is valid
  for (const auto& p : launch.processes) {  // ... and every host's network namespace exists
    if (p.netns.empty()) continue;
    if (!o.record.empty())  // the recorder would sit in the launcher's namespace and wait for nobody
      throw LaunchError(launch.file + ": key 'hosts." + p.host + ".netns': --record records in the launcher's network "
                        "namespace, and process '" + p.name + "' runs in " + p.netns + " (run omni record on that host)");
    const int fd = ::open(netns_path(p.netns).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      throw LaunchError(launch.file + ": key 'hosts." + p.host + ".netns': process '" + p.name + "': cannot open network namespace " +
                        netns_path(p.netns) + ": " + std::strerror(errno) +
                        (p.netns[0] == '/' ? std::string() : " (create it with: ip netns add " + p.netns + ")"));
    ::close(fd);
  }
  const long cpus_here = ::sysconf(_SC_NPROCESSORS_CONF);
  for (size_t i = 0; i < launch.processes.size(); ++i)  // ... and every CPU a process is pinned to exists
    for (int c : launch.processes[i].cpus)
      if (c >= cpus_here)
        throw LaunchError(launch.file + ": process '" + launch.processes[i].name + "': scheduling.cpus names CPU " +
                          std::to_string(c) + ", and this machine has CPUs 0-" + std::to_string(cpus_here - 1));
  LaunchDescription d = launch;
  if (!o.secure.empty()) secure_launch(d, o);
  sigset_t stop_signals, original;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGCHLD);
  ::sigprocmask(SIG_BLOCK, &stop_signals, &original);

  pid_t recorder = -1;
  int recorder_status = 0;
  if (!o.record.empty()) {
    size_t readers = 0;
    try {
      recorder = start_recorder(d, o, original, readers);
    } catch (...) {
      ::sigprocmask(SIG_SETMASK, &original, nullptr);
      throw;
    }
    wait_for_recorder(d, readers);
    if (o.verbose) std::fprintf(stderr, "omni launch: recording into %s (pid %d)\n", o.record.c_str(), recorder);
  }

  // The commander token (docs/security.md "One commander per robot"): every process of the
  // launch gets the same OMNI_COMMAND_TOKEN; the controller's wheel_command samples carry it
  // and the plant or bridge accepts commands only with it (others: foreign_writer). Set in
  // the launcher's environment, it is passed on (the same secret on every host); else it is
  // derived from the launch file's text, so that the per-host launches of one file agree.
  {
    std::string token;
    if (const char* env = std::getenv("OMNI_COMMAND_TOKEN"); env != nullptr && *env != '\0') {
      token = env;
    } else {
      std::ifstream in(d.file, std::ios::binary);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      uint64_t h1 = 1469598103934665603ULL, h2 = 0x9e3779b97f4a7c15ULL;
      for (unsigned char c : text) {
        h1 = (h1 ^ c) * 1099511628211ULL;
        h2 = (h2 ^ c) * 0x100000001b3ULL + 0x7f4a7c15ULL;
      }
      char hex[33];
      std::snprintf(hex, sizeof hex, "%016llx%016llx", (unsigned long long)h1, (unsigned long long)h2);
      token = hex;
    }
    if (d.commanders.empty()) {
      for (auto& p : d.processes) {
        p.env["OMNI_COMMAND_TOKEN"] = token;
        p.env["OMNI_COMMANDERS"] = "";  // not one inherited from the launcher's environment
      }
    } else {
      // Several commanders: each named process its own token (the launch's, and its name),
      // and every process the table of names, priorities, holds and tokens
      // (runtime/origin.hpp parse_commanders). A process the table does not name carries the
      // launch's bare token, which is no commander's: its commands are foreign.
      std::string table;
      for (const auto& c : d.commanders) {
        char hold[32];
        std::snprintf(hold, sizeof hold, "%.9g", c.hold);
        table += (table.empty() ? "" : ";") + c.process + "=" + std::to_string(c.priority) + "," + hold + "," + token + "/" + c.process;
      }
      for (auto& p : d.processes) {
        const bool commands = std::any_of(d.commanders.begin(), d.commanders.end(),
                                          [&](const LaunchCommander& c) { return c.process == p.name; });
        p.env["OMNI_COMMAND_TOKEN"] = commands ? token + "/" + p.name : token;
        p.env["OMNI_COMMANDERS"] = table;
      }
    }
  }

  // The start barrier, between processes that share a namespace (a respawned process does
  // without: its peers are running, and they go on without waiting for it).
  StartBarrier barrier;
  bool use_barrier = false;
  {
    std::vector<std::set<std::string>> namespaces;
    for (const auto& p : d.processes) namespaces.push_back(namespaces_of(p));
    barrier.peers.resize(d.processes.size());
    for (size_t i = 0; i < d.processes.size(); ++i)
      for (size_t j = 0; j < d.processes.size(); ++j) {
        if (i == j || std::none_of(namespaces[i].begin(), namespaces[i].end(),
                                   [&](const std::string& ns) { return namespaces[j].count(ns) != 0; }))
          continue;
        barrier.peers[i] += (barrier.peers[i].empty() ? "" : ",") + std::to_string(j);
        use_barrier = true;
      }
  }
  if (use_barrier) {
    barrier.token = std::to_string(::getpid()) + "-" +
                    std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
    if (::pipe2(barrier.ready, O_CLOEXEC) != 0 || ::pipe2(barrier.go, O_CLOEXEC) != 0) {
      ::sigprocmask(SIG_SETMASK, &original, nullptr);
      throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
    }
  }
  std::vector<Child> children;
  for (size_t i = 0; i < d.processes.size(); ++i) {
    const auto& p = d.processes[i];
    Child c;
    c.process = &p;
    c.pid = spawn(p, o, original, false, use_barrier ? &barrier : nullptr, i);
    c.running = true;
    if (!o.quiet)
      std::fprintf(stderr, "omni launch: started '%s' (pid %d)%s\n", p.name.c_str(), c.pid,
                   p.host.empty() ? "" : (" on host " + p.host + (p.netns.empty() ? "" : " (netns " + p.netns + ")")).c_str());
    children.push_back(c);
  }
  if (use_barrier) release_start_barrier(barrier, o.verbose);

  int exit_code = 0;
  bool stopping = false;
  std::string failure;  // what ended the launch with a failure, for its last line
  int stop_signal = 0;
  auto stop_all = [&](int sig) {
    for (auto& c : children)
      if (c.running) ::kill(-c.pid, sig);  // the whole process group of the child
  };
  std::chrono::steady_clock::time_point kill_deadline;
  auto running = [&] {
    for (const auto& c : children)
      if (c.running || (c.respawn_pending && !stopping)) return true;
    return false;
  };
  while (running()) {
    // Reap whatever ended.
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      if (pid == recorder) {  // the recording was asked for: losing it stops the launch
        recorder = -1;
        recorder_status = status;
        std::fprintf(stderr, "omni launch: the recorder %s\n", describe_status(status).c_str());
        if (!stopping) {
          failure = "the recorder " + describe_status(status);
          stopping = true;
          exit_code = 1;
          kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
          stop_all(SIGTERM);
        }
        continue;
      }
      for (auto& c : children) {
        if (c.pid != pid || !c.running) continue;
        c.running = false;
        c.status = status;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok || !o.quiet)
          std::fprintf(stderr, "omni launch: process '%s' (pid %d) %s\n", c.process->name.c_str(), pid,
                       describe_status(status).c_str());
        if (!ok && !stopping && c.process->respawn && c.respawns < c.process->respawn_limit) {
          // Supervision: restart it after a back-off; the others go on.
          const double delay = std::min(8.0, c.process->respawn_delay * (1 << std::min(c.respawns, 10)));
          c.respawn_pending = true;
          c.respawn_at = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<long>(delay * 1e6));
          if (!o.quiet)
            std::fprintf(stderr, "omni launch: respawning '%s' in %.3g s (%d of at most %d)\n", c.process->name.c_str(),
                         delay, c.respawns + 1, c.process->respawn_limit);
        } else if (!ok && !stopping) {
          exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
          if (failure.empty())
            failure = "'" + c.process->name + "' " + describe_status(status) +
                      (c.respawns > 0 ? " (respawned " + std::to_string(c.respawns) + " times)" : "");
          if (c.process->on_exit == OnExit::Shutdown) {
            std::fprintf(stderr, "omni launch: stopping the launch (on_exit: shutdown)\n");
            stopping = true;
            kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
            stop_all(SIGTERM);
          }
        }
      }
    }
    for (auto& c : children) {
      if (!c.respawn_pending || stopping || std::chrono::steady_clock::now() < c.respawn_at) continue;
      c.respawn_pending = false;
      ++c.respawns;
      c.pid = spawn(*c.process, o, original, true);
      c.running = true;
      if (!o.quiet)
        std::fprintf(stderr, "omni launch: respawned '%s' (pid %d) with --resume\n", c.process->name.c_str(), c.pid);
    }
    if (!running()) break;
    if (stopping && std::chrono::steady_clock::now() > kill_deadline) {
      std::fprintf(stderr, "omni launch: processes still running 5 s after SIGTERM: SIGKILL\n");
      stop_all(SIGKILL);
      kill_deadline = std::chrono::steady_clock::now() + std::chrono::hours(1);
    }
    const timespec timeout{0, 100 * 1000 * 1000};
    const int sig = ::sigtimedwait(&stop_signals, nullptr, &timeout);
    if ((sig == SIGINT || sig == SIGTERM) && !stopping) {
      std::fprintf(stderr, "omni launch: %s: stopping every process\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
      stopping = true;
      stop_signal = sig;
      exit_code = 128 + sig;
      kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      stop_all(SIGTERM);
    }
  }
  if (recorder > 0) {
    // Stopped last, after every process of the graph (which waited for the recorder's
    // acknowledgments before exiting): SIGINT makes it close the file cleanly.
    ::kill(recorder, SIGINT);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    pid_t r = 0;
    while ((r = ::waitpid(recorder, &recorder_status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (r == 0) {
      std::fprintf(stderr, "omni launch: the recorder did not stop within 10 s: SIGKILL (%s.active is incomplete)\n",
                   o.record.c_str());
      ::kill(recorder, SIGKILL);
      ::waitpid(recorder, &recorder_status, 0);
    }
  }
  if (!o.record.empty() && !(WIFEXITED(recorder_status) && WEXITSTATUS(recorder_status) == 0) && exit_code == 0) {
    exit_code = 1;
    if (failure.empty()) failure = "the recorder " + describe_status(recorder_status);
  }
  ::sigprocmask(SIG_SETMASK, &original, nullptr);
  // The last line: the outcome (a failure is said with --quiet too).
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - launch_start).count();
  if (stop_signal != 0) {
    if (!o.quiet)
      std::fprintf(stderr, "omni launch: stopped by %s after %.1f s\n", stop_signal == SIGINT ? "SIGINT" : "SIGTERM", took);
  } else if (exit_code != 0) {
    std::fprintf(stderr, "omni launch: failed: %s, after %.1f s\n",
                 failure.empty() ? ("exit status " + std::to_string(exit_code)).c_str() : failure.c_str(), took);
  } else if (!o.quiet) {
    std::fprintf(stderr, "omni launch: done: %zu process%s exited with status 0 in %.1f s\n", children.size(),
                 children.size() == 1 ? "" : "es", took);
  }
  return exit_code;
}

}  // namespace omni::bringup
