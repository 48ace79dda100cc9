// Runs a program as a child process, as a user would: its output into a file, a wall-clock
// timeout after which it is killed, its exit code (128 + signal when killed by one), its wall
// time and its peak RSS. Shared by the fuzz tests.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace omni::test {

struct ChildResult {
  int code = -1;  // -1: killed after the timeout
  double seconds = 0;
  long max_rss_kb = 0;
  std::string output;
};

// `cap_address_space`: the child runs under a 4 GB address-space limit, so a loader that
// tried to expand a bomb dies instead of the host. Not under a sanitizer: its runtime
// reserves terabytes of address space for its shadow memory at start-up and could not start.
inline ChildResult run_child(const std::vector<std::string>& argv, const std::string& out_file, double timeout_s,
                             bool cap_address_space) {
  const auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  ChildResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    if (cap_address_space) {
      struct rlimit lim {4ul << 30, 4ul << 30};
      ::setrlimit(RLIMIT_AS, &lim);
    }
#else
    (void)cap_address_space;
#endif
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage ru {};
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      ::kill(pid, SIGKILL);
      ::wait4(pid, &status, 0, &ru);
      r.seconds = timeout_s;
      r.max_rss_kb = ru.ru_maxrss;
      r.output = slurp(out_file);
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.max_rss_kb = ru.ru_maxrss;
  r.output = slurp(out_file);
  return r;
}

}  // namespace omni::test
