// Round trip of a ROS 2 service call between two processes against a plain topic round trip,
// measured in the same run:
//
//   get_parameters   this process -> `omni container --component controller` (the controller's
//                    node services) -> back: one rbf.eta value
//   set_parameters   the same, setting rbf.eta (alternating two valid values)
//   topic            this process publishes a Reference on rt/bench_services/ping, a child
//                    (this program, mode echo) publishes it back on rt/bench_services/pong
//
//   omni_bench_services [--calls N]        prints a table: p50, p99, max (microseconds)
//
// Both children use the loopback profile (OMNI_FASTDDS_PROFILE), the domain ROS_DOMAIN_ID.
#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "omni/core/service.hpp"
#include "omni/core/transport.hpp"

using namespace omni::core;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int devnull = ::open("/dev/null", 1);
    ::dup2(devnull, 2);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}

int echo_mode() {
  ContextOptions o;
  o.participant_name = "bench_services_echo";
  Context ctx(o);
  auto pong = ctx.create_publisher<omni_msgs::msg::Reference>("rt/bench_services/pong");
  auto ping = ctx.create_subscription<omni_msgs::msg::Reference>(
      "rt/bench_services/ping", [&](const omni_msgs::msg::Reference& r, const MessageInfo&) { pong->publish(r); });
  ctx.spin();
  return 0;
}

struct Stats {
  double p50, p99, max;
};
Stats stats(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) { return us[std::min(us.size() - 1, static_cast<size_t>(q * us.size()))]; };
  return {at(0.5), at(0.99), us.back()};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "echo") return echo_mode();
  int calls = 2000;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--calls") calls = std::atoi(argv[i + 1]);
  const char* omni = std::getenv("OMNI_CLI") ? std::getenv("OMNI_CLI") : OMNI_CLI;
  const pid_t node = spawn({omni, "container", "--params", std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml",
                            "--component", "controller"});
  char self[4096] = {0};
  if (::readlink("/proc/self/exe", self, sizeof self - 1) < 0) return 1;
  const pid_t echo = spawn({self, "echo"});
  int rc = 0;
  {
    ContextOptions o;
    o.participant_name = "bench_services";
    Context ctx(o);
    std::thread spinner([&] { ctx.spin(); });
    auto get = ctx.create_client<srv::GetParameters>("/omni/controller/get_parameters", services_qos());
    auto set = ctx.create_client<srv::SetParameters>("/omni/controller/set_parameters", services_qos());
    std::mutex m;
    std::condition_variable cv;
    uint64_t got = 0;
    auto pong = ctx.create_subscription<omni_msgs::msg::Reference>(
        "rt/bench_services/pong", [&](const omni_msgs::msg::Reference& r, const MessageInfo&) {
          std::lock_guard<std::mutex> lk(m);
          got = r.seq() + 1;
          cv.notify_all();
        });
    auto ping = ctx.create_publisher<omni_msgs::msg::Reference>("rt/bench_services/ping");
    if (!get->wait_for_service(20s) || !set->wait_for_service(20s) || !ping->wait_for_subscriptions(1, 20s) ||
        !pong->wait_for_publishers(1, 20s)) {
      std::fprintf(stderr, "omni_bench_services: the peers did not come up\n");
      rc = 1;
    } else {
      srv::GetParameters::Request gq;
      gq.names({"rbf.eta"});
      srv::SetParameters::Request sq;
      rcl_interfaces::msg::Parameter p;
      p.name("rbf.eta");
      p.value().type(rcl_interfaces::msg::ParameterType_Constants::PARAMETER_DOUBLE_ARRAY);
      sq.parameters({p});
      std::vector<double> t_get, t_set, t_topic;
      for (int i = 0; i < calls + 50 && rc == 0; ++i) {
        // Interleaved: each kind sees the same machine state.
        srv::GetParameters::Response gr;
        auto t0 = Clock::now();
        if (!get->call(gq, gr, 5s) || gr.values().size() != 1) rc = 1;
        const double g = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        sq.parameters()[0].value().double_array_value(i % 2 ? std::vector<double>{30, 30, 35}
                                                             : std::vector<double>{31, 31, 36});
        srv::SetParameters::Response sr;
        t0 = Clock::now();
        if (!set->call(sq, sr, 5s) || sr.results().size() != 1 || !sr.results()[0].successful()) rc = 1;
        const double s = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        omni_msgs::msg::Reference r;
        r.seq(static_cast<uint64_t>(i));
        t0 = Clock::now();
        ping->publish(r);
        {
          std::unique_lock<std::mutex> lk(m);
          if (!cv.wait_for(lk, 5s, [&] { return got == static_cast<uint64_t>(i) + 1; })) rc = 1;
        }
        const double tp = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
        if (i >= 50) {  // warm-up left out
          t_get.push_back(g);
          t_set.push_back(s);
          t_topic.push_back(tp);
        }
      }
      if (rc != 0) {
        std::fprintf(stderr, "omni_bench_services: a call failed or timed out\n");
      } else {
        const Stats a = stats(t_topic), b = stats(t_get), c = stats(t_set);
        std::printf("| round trip between two processes (%d calls each) | p50 us | p99 us | max us | p50 / topic |\n", calls);
        std::printf("|---|---|---|---|---|\n");
        std::printf("| topic (Reference out, echoed back) | %.0f | %.0f | %.0f | 1.00 |\n", a.p50, a.p99, a.max);
        std::printf("| get_parameters (rbf.eta) | %.0f | %.0f | %.0f | %.2f |\n", b.p50, b.p99, b.max, b.p50 / a.p50);
        std::printf("| set_parameters (rbf.eta) | %.0f | %.0f | %.0f | %.2f |\n", c.p50, c.p99, c.max, c.p50 / a.p50);
      }
    }
    ctx.shutdown();
    spinner.join();
  }
  for (pid_t pid : {node, echo}) {
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
  }
  return rc;
}
