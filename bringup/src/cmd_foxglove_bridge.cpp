// omni foxglove-bridge: the foxglove_bridge component (components/foxglove) alone in a process
// on the domain, for watching a running graph in Foxglove; docs/foxglove.md is the user's page.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "omni/bringup/cli.hpp"
#include "omni/core/container.hpp"

namespace omni::cli {
namespace {

struct BridgeArgs {
  std::string port, address, queue, profile, clock_topic;
  std::vector<std::string> params, sets;
};

// A --flag value as a whole decimal number in [lo, hi], else a usage error naming the flag.
long whole_number(const Options& o, const std::string& flag, const std::string& v, long lo, long hi) {
  try {
    size_t used = 0;
    const long n = std::stol(v, &used);
    if (used == v.size() && n >= lo && n <= hi) return n;
  } catch (...) {
  }
  o.fail("--" + flag + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
         v + "'");
}

int foxglove_bridge(const Options& opts, const BridgeArgs& a) {
  core::ContainerOptions o;
  o.name = "omni_foxglove_bridge_container";
  o.param_files = a.params;
  o.overrides = a.sets;
  if (!a.port.empty())
    o.overrides.push_back("foxglove_bridge.port=" + std::to_string(whole_number(opts, "port", a.port, 0, 65535)));
  if (!a.queue.empty())
    o.overrides.push_back("foxglove_bridge.send_queue_messages=" +
                          std::to_string(whole_number(opts, "send-queue", a.queue, 1, 10000000)));
  if (!a.address.empty()) o.overrides.push_back("foxglove_bridge.address=" + a.address);
  if (opts.given("--clock-topic")) o.overrides.push_back("foxglove_bridge.clock_topic=" + a.clock_topic);
  if (!a.profile.empty()) {
    // The bridge's own participant reads the profile from the environment, like every Context.
    o.profile_file = a.profile;
    ::setenv("OMNI_FASTDDS_PROFILE", a.profile.c_str(), 1);
  }
  o.components.push_back({"foxglove_bridge", "", ""});
  int code = kExitFailure;
  try {
    code = core::run_container(o);
  } catch (const std::invalid_argument& e) {
    opts.fail(e.what());
  }
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);  // as omni container: skip Fast DDS's static teardown
}

Run define(Options& o) {
  auto a = std::make_shared<BridgeArgs>();
  o.description(
      "Serves the graph of the domain (ROS_DOMAIN_ID) to Foxglove over its WebSocket protocol "
      "(foxglove.websocket.v1): open ws://ADDRESS:PORT in Foxglove (\"Open connection\" -> \"Foxglove "
      "WebSocket\"). Every topic of a wire type is a channel (encoding cdr, ros2msg schema), advertised as it "
      "appears. Runs until SIGINT/SIGTERM.");
  o.option("--port", a->port, "PORT", "TCP port (default 8765; 0 picks a free one)");
  o.option("--address", a->address, "ADDRESS",
           "address to listen on (default 127.0.0.1; 0.0.0.0: every interface, anyone who reaches it reads every topic)");
  o.option("--clock-topic", a->clock_topic, "TOPIC",
           "Foxglove's timeline follows sim time from this topic (default /clock; \"\": no time capability)");
  o.option("--send-queue", a->queue, "MESSAGES",
           "each client's send queue (default 1000); a slower client loses its oldest messages, counted");
  o.list("--params", a->params, "FILE", "parameter file (the foxglove_bridge section)");
  o.list("--set", a->sets, "foxglove_bridge.key=value", "override a parameter");
  o.option("--profile", a->profile, "FASTDDS.xml", "Fast DDS XML profiles (default: $OMNI_FASTDDS_PROFILE)");
  o.footer("The same component loads into a container or a launch file as plugin foxglove_bridge (parameters "
           "address, port, clock_topic, send_queue_messages, send_queue_bytes, max_client_message_bytes, "
           "graph_period).");
  return [o, a] { return foxglove_bridge(o, *a); };
}

const Register reg("foxglove-bridge", "serve the live graph to Foxglove (its WebSocket protocol)", define);

}  // namespace
}  // namespace omni::cli
