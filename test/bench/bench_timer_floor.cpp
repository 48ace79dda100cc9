// omni_bench_timer_floor: what this machine gives a realtime thread that does nothing but
// wake up on time, the floor under the graph's deadline misses (tools/omni_bench.py prints
// it next to the 1 kHz rows). One thread per CPU, pinned, SCHED_FIFO (priority 80 where
// permitted, else a warning and normal priority), memory locked where permitted, waking at
// absolute times every period (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME) for the
// duration; lateness = wake-up time - due time. Like rt-tests' cyclictest, without its
// options.
//
//   omni_bench_timer_floor [--period-us 1000] [--seconds 60] [--priority 80]
//
// Prints one line per CPU:
//   timer-floor cpu=<n> wakeups=<n> p50_us=<x> p99_us=<x> max_us=<x> late_250us=<n> late_500us=<n> late_1000us=<n>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

int64_t to_ns(const timespec& t) { return static_cast<int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec; }
timespec of_ns(int64_t ns) { return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)}; }

struct Result {
  std::vector<int64_t> lateness_ns;
  bool fifo = false;
};

void run(int cpu, int64_t period_ns, int64_t duration_ns, int priority, Result& r) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  sched_param sp{};
  sp.sched_priority = priority;
  r.fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  r.lateness_ns.reserve(static_cast<size_t>(duration_ns / period_ns) + 1);
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const int64_t start = to_ns(now) + period_ns;
  for (int64_t due = start; due < start + duration_ns; due += period_ns) {
    const timespec t = of_ns(due);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now);
    r.lateness_ns.push_back(to_ns(now) - due);
  }
}

double arg(int argc, char** argv, const char* name, double def) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) {
      char* end = nullptr;
      const double v = std::strtod(argv[i + 1], &end);
      if (end == argv[i + 1] || *end != '\0' || v <= 0) {
        std::fprintf(stderr, "omni_bench_timer_floor: %s '%s' is not a positive number\n", name, argv[i + 1]);
        std::exit(2);
      }
      return v;
    }
  return def;
}

}  // namespace

int main(int argc, char** argv) {
  const int64_t period_ns = static_cast<int64_t>(arg(argc, argv, "--period-us", 1000) * 1e3);
  const int64_t duration_ns = static_cast<int64_t>(arg(argc, argv, "--seconds", 60) * 1e9);
  const int priority = static_cast<int>(arg(argc, argv, "--priority", 80));
  if (priority < 1 || priority > 99) {
    std::fprintf(stderr, "omni_bench_timer_floor: --priority %d is outside 1..99\n", priority);
    return 2;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "omni_bench_timer_floor: mlockall: %s (memory not locked)\n", std::strerror(errno));
  const int cpus = static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  std::vector<Result> results(static_cast<size_t>(cpus));
  std::vector<std::thread> threads;
  for (int c = 0; c < cpus; ++c)
    threads.emplace_back(run, c, period_ns, duration_ns, priority, std::ref(results[static_cast<size_t>(c)]));
  for (auto& t : threads) t.join();
  for (int c = 0; c < cpus; ++c) {
    Result& r = results[static_cast<size_t>(c)];
    if (!r.fifo) std::fprintf(stderr, "omni_bench_timer_floor: cpu %d: SCHED_FIFO not permitted: normal priority\n", c);
    std::vector<int64_t> v = r.lateness_ns;
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    auto late = [&](int64_t us) { return static_cast<long>(v.end() - std::upper_bound(v.begin(), v.end(), us * 1000)); };
    std::printf("timer-floor cpu=%d wakeups=%zu p50_us=%.1f p99_us=%.1f max_us=%.1f late_250us=%ld late_500us=%ld "
                "late_1000us=%ld fifo=%d\n",
                c, v.size(), v[v.size() / 2] / 1e3, v[v.size() * 99 / 100] / 1e3, v.back() / 1e3, late(250), late(500),
                late(1000), r.fifo ? 1 : 0);
  }
  return 0;
}
