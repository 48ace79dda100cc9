// A participant for the DDS Security tests, secured or not (--keystore/--enclave, else
// the ROS_SECURITY_* environment, else unsecured):
//
//   security_probe listen --topic DDS_NAME:ROS_TYPE ... [--expect N] --duration S
//       counts the samples it receives (raw DDS readers) and those carrying the marker
//   security_probe talk [--count N] [--rate HZ] --duration S
//       waits for a reader, then publishes N omni_msgs/Reference samples on
//       rt/omni/reference whose ten doubles are all kMarker (a known payload)
//   security_probe inject --duration S
//       publishes WheelCommand samples with a NaN torque on rt/omni/wheel_command (and
//       the marker in wheel_speed_rpm, so that a listener counts them apart)
//   security_probe call --service /NS/NODE --set KEY=X,Y,Z --duration S
//       a ROS 2 service client: sends NODE's set_parameters with KEY = [X, Y, Z], then
//       get_parameters of KEY, each waiting for the reply until --duration S. Prints
//       "set: successful=0|1 reason=..." and "get: KEY=[...]", or "set: no reply".
//
// Each runs until --duration S or SIGINT/SIGTERM. Last line: "received=N matched=M
// marker=K" (listen) or "published=N matched=M".
// Exit 3 with "security_probe: error: ..." when the Context or an endpoint is refused.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "omni/core/service.hpp"
#include "omni/core/transport.hpp"
#include "rcl_interfaces/msg/ParameterType.h"
#include "security_marker.hpp"

using namespace omni::core;

namespace {
std::atomic<bool> g_stop{false};  // SIGINT/SIGTERM: print the counts and exit 0
extern "C" void on_signal(int) { g_stop = true; }

int usage() {
  std::fprintf(stderr, "usage: security_probe listen|talk|inject|call [--keystore KS] [--enclave E] [--profile P] "
                       "[--topic DDS:TYPE ...] [--expect N] [--count N] [--rate HZ] [--service NODE --set KEY=X,Y,Z] "
                       "--duration S\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string mode = argv[1];
  ContextOptions o;
  o.participant_name = "security_probe_" + mode;
  std::vector<std::pair<std::string, std::string>> topics;
  double duration = 5, rate = 100;
  std::string service, set;
  long expect = -1, count = 50;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--keystore") o.security_keystore = v;
    else if (k == "--enclave") o.security_enclave = v;
    else if (k == "--profile") o.profile_file = v;
    else if (k == "--duration") duration = std::atof(v.c_str());
    else if (k == "--rate") rate = std::atof(v.c_str());
    else if (k == "--expect") expect = std::atol(v.c_str());
    else if (k == "--count") count = std::atol(v.c_str());
    else if (k == "--service") service = v;
    else if (k == "--set") set = v;
    else if (k == "--topic") {
      const auto colon = v.find(':');
      if (colon == std::string::npos) return usage();
      topics.emplace_back(v.substr(0, colon), v.substr(colon + 1));
    } else {
      return usage();
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  const auto running = [&deadline] { return !g_stop && std::chrono::steady_clock::now() < deadline; };
  try {
    Context ctx(o);
    if (mode == "listen") {
      std::atomic<long> received{0}, marked{0};
      std::vector<std::shared_ptr<RawSubscription>> subs;
      for (const auto& [topic, type] : topics) {
        subs.push_back(ctx.create_raw_subscription(topic, type, [&](const std::vector<uint8_t>& cdr, const MessageInfo&) {
          ++received;
          if (omni::test::count_marker(cdr.data(), cdr.size()) > 0) ++marked;
        }));
      }
      std::printf("ready\n");
      std::fflush(stdout);
      while (running() && (expect < 0 || marked.load() < expect))
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      size_t matched = 0;
      for (const auto& s : subs) matched += s->matched_publishers();
      std::printf("received=%ld matched=%zu marker=%ld\n", received.load(), matched, marked.load());
      return 0;
    }
    if (mode == "talk") {
      auto pub = ctx.create_publisher<omni_msgs::msg::Reference>("rt/omni/reference");
      std::printf("ready\n");
      std::fflush(stdout);
      while (pub->matched_subscriptions() == 0 && running())
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const size_t matched = pub->matched_subscriptions();
      if (matched > 0) {
        omni_msgs::msg::Reference m;
        m.t(omni::test::kMarker);
        for (int i = 0; i < 3; ++i) {
          m.q()[i] = omni::test::kMarker;
          m.q_dot()[i] = omni::test::kMarker;
          m.q_ddot()[i] = omni::test::kMarker;
        }
        for (long k = 0; k < count; ++k) {
          m.seq(static_cast<uint64_t>(k));
          pub->publish(m);
          std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate));
        }
        pub->wait_for_acknowledgments(std::chrono::seconds(3));
      }
      std::printf("published=%llu matched=%zu\n", static_cast<unsigned long long>(pub->published()), matched);
      return 0;
    }
    if (mode == "inject") {
      auto pub = ctx.create_publisher<omni_msgs::msg::WheelCommand>("rt/omni/wheel_command");
      std::printf("ready\n");
      std::fflush(stdout);
      size_t matched = 0;
      omni_msgs::msg::WheelCommand m;
      m.torque()[0] = std::numeric_limits<double>::quiet_NaN();  // dropped (and counted) by any plant it reaches
      for (int i = 0; i < 3; ++i) m.wheel_speed_rpm()[i] = omni::test::kMarker;  // a listener can tell them apart
      uint64_t seq = 0;
      while (running()) {
        m.seq(seq++);
        pub->publish(m);
        matched = std::max(matched, pub->matched_subscriptions());
        std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate));
      }
      std::printf("published=%llu matched=%zu\n", static_cast<unsigned long long>(pub->published()), matched);
      return 0;
    }
    if (mode == "call") {
      const auto eq = set.find('=');
      if (service.empty() || eq == std::string::npos) return usage();
      const std::string key = set.substr(0, eq);
      std::vector<double> values;
      for (size_t at = eq + 1; at <= set.size();) {
        const size_t comma = std::min(set.find(',', at), set.size());
        values.push_back(std::atof(set.substr(at, comma - at).c_str()));
        at = comma + 1;
      }
      namespace PT = rcl_interfaces::msg::ParameterType_Constants;
      auto setter = ctx.create_client<srv::SetParameters>(service + "/set_parameters", services_qos());
      auto getter = ctx.create_client<srv::GetParameters>(service + "/get_parameters", services_qos());
      std::printf("ready\n");
      std::fflush(stdout);
      const auto left = [&deadline] {
        return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      };
      srv::SetParameters::Request rq;
      rcl_interfaces::msg::Parameter p;
      p.name(key);
      p.value().type(PT::PARAMETER_DOUBLE_ARRAY);
      p.value().double_array_value(values);
      rq.parameters({p});
      srv::SetParameters::Response rs;
      // The request is written once the service is matched, or at the deadline regardless
      // (to a service that never matches, as a refused participant's is).
      setter->wait_for_service(left());
      if (!setter->call(rq, rs, std::max(left(), std::chrono::milliseconds(500))) || rs.results().size() != 1) {
        std::printf("set: no reply\n");
        return 0;
      }
      std::printf("set: successful=%d reason=%s\n", rs.results()[0].successful() ? 1 : 0,
                  rs.results()[0].reason().c_str());
      srv::GetParameters::Request gq;
      gq.names({key});
      srv::GetParameters::Response gr;
      if (!getter->wait_for_service(left()) || !getter->call(gq, gr, left()) || gr.values().size() != 1) {
        std::printf("get: no reply\n");
        return 0;
      }
      std::string list;
      for (double x : gr.values()[0].double_array_value()) list += (list.empty() ? "" : ", ") + std::to_string(x);
      std::printf("get: %s=[%s]\n", key.c_str(), list.c_str());
      return 0;
    }
    return usage();
  } catch (const std::exception& e) {
    std::printf("security_probe: error: %s\n", e.what());
    return 3;
  }
}
