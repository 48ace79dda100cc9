// omni foxglove-bridge: the foxglove_bridge component (components/foxglove) alone in a process
// on the domain, for watching a running graph in Foxglove; docs/foxglove.md is the user's page.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "omni/bringup/cli.hpp"
#include "omni/core/container.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni foxglove-bridge [--port 8765] [--address 127.0.0.1] [--clock-topic /clock]\n"
    "                            [--send-queue MESSAGES] [--params FILE ...] [--set foxglove_bridge.key=value ...]\n"
    "                            [--profile FASTDDS.xml]\n\n"
    "Serves the graph of the domain (ROS_DOMAIN_ID) to Foxglove over its WebSocket protocol\n"
    "(foxglove.websocket.v1): open ws://ADDRESS:PORT in Foxglove (\"Open connection\" ->\n"
    "\"Foxglove WebSocket\"). Every topic of a wire type is a channel (encoding cdr, ros2msg\n"
    "schema), advertised as it appears; Foxglove's timeline follows sim time from --clock-topic\n"
    "(\"\" : no time capability). Listens on loopback only unless --address says otherwise\n"
    "(0.0.0.0: every interface - anyone who reaches it reads every topic). Each client has a\n"
    "send queue of --send-queue messages (default 1000); a client that reads too slowly loses\n"
    "its oldest messages, counted and reported. Runs until SIGINT/SIGTERM.\n"
    "The same component loads into a container or a launch file as plugin foxglove_bridge\n"
    "(parameters address, port, clock_topic, send_queue_messages, send_queue_bytes,\n"
    "max_client_message_bytes, graph_period).\n";

// A --flag value as a whole decimal number in [lo, hi], else a usage error naming the flag.
long whole_number(Args& args, const std::string& flag, const std::string& v, long lo, long hi) {
  try {
    size_t used = 0;
    const long n = std::stol(v, &used);
    if (used == v.size() && n >= lo && n <= hi) return n;
  } catch (...) {
  }
  args.usage_error("--" + flag + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                   "], got '" + v + "'");
}

int foxglove_bridge(const std::vector<std::string>& argv) {
  Args args("foxglove-bridge", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  core::ContainerOptions o;
  o.name = "omni_foxglove_bridge_container";
  o.param_files = args.values("params");
  o.overrides = args.values("set");
  const std::string port = args.value("port");
  const std::string address = args.value("address");
  const std::string queue = args.value("send-queue");
  const std::string profile = args.value("profile");
  std::string clock_topic;
  bool clock_given = false;
  for (const auto& a : argv)
    if (a == "--clock-topic" || a.rfind("--clock-topic=", 0) == 0) clock_given = true;
  if (clock_given) clock_topic = args.value("clock-topic");
  const auto pos = args.positionals();
  args.finish();
  if (!pos.empty()) args.usage_error("unexpected argument '" + pos.front() + "'");
  if (!port.empty()) o.overrides.push_back("foxglove_bridge.port=" + std::to_string(whole_number(args, "port", port, 0, 65535)));
  if (!queue.empty())
    o.overrides.push_back("foxglove_bridge.send_queue_messages=" +
                          std::to_string(whole_number(args, "send-queue", queue, 1, 10000000)));
  if (!address.empty()) o.overrides.push_back("foxglove_bridge.address=" + address);
  if (clock_given) o.overrides.push_back("foxglove_bridge.clock_topic=" + clock_topic);
  if (!profile.empty()) {
    // The bridge's own participant reads the profile from the environment, like every Context.
    o.profile_file = profile;
    ::setenv("OMNI_FASTDDS_PROFILE", profile.c_str(), 1);
  }
  o.components.push_back({"foxglove_bridge", "", ""});
  int code = kExitFailure;
  try {
    code = core::run_container(o);
  } catch (const std::invalid_argument& e) {
    args.usage_error(e.what());
  }
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);  // as omni container: skip Fast DDS's static teardown
}

const Register reg("foxglove-bridge", "serve the live graph to Foxglove (its WebSocket protocol)", foxglove_bridge);

}  // namespace
}  // namespace omni::cli
