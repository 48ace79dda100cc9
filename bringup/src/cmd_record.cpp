// omni record: records topics of a running graph into an MCAP file (ROS 2 conventions).
//
// Topics: the wire contract's topics of each --ns (default /omni) plus /clock and
// <ns>/clock, and any --topic NAME[:TYPE]. We subscribe by name with the type the wire
// contract gives it rather than discovering topics through Fast DDS's builtin topics:
// the recorder is then matched before the graph starts (omni launch --record waits for
// it), so a recording holds the graph from its first message, and a topic of an unknown
// type can never appear in a recording without a schema.
//
// Every sample is written as it arrives on the DDS listener thread: the CDR bytes as on
// the wire (with the encapsulation header, like rosbag2), log_time = reception time,
// publish_time = the writer's source timestamp (ns since the epoch). Stops on
// SIGINT/SIGTERM or after --duration, takes what the readers still hold, then writes
// the summary and footer and renames FILE.mcap.active to FILE.mcap.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>

#include "mcap_ros.hpp"
#include "omni/bringup/cli.hpp"
#include "omni/bringup/mcap.hpp"
#include "omni/core/transport.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni record FILE.mcap [--ns /omni ...] [--topic /name[:pkg/msg/Type] ...] [--duration SECONDS]\n"
    "                   [--best-effort] [--profile FASTDDS.xml] [--ready-fd FD] [--quiet]\n\n"
    "Records into FILE.mcap (profile ros2, schemas ros2idl, messages cdr) every topic of each\n"
    "namespace of the wire contract (default /omni: reference, measured_pose, state_estimate,\n"
    "wheel_command, controller_status, ground_truth, clock) plus /clock, or only the --topic\n"
    "list when one is given (the type is inferred from the last name token if omitted).\n"
    "Runs until SIGINT/SIGTERM or --duration, then closes the file (summary, footer). While\n"
    "it runs the file is FILE.mcap.active; a leftover *.active is a recording that did not\n"
    "finish (chunks are flushed every second; read it with `omni report`/`mcap recover`).\n"
    "--ready-fd: write the number of readers to FD once they exist (used by omni launch --record).\n";

int record(const std::vector<std::string>& argv) {
  Args args("record", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  auto namespaces = args.values("ns");
  const auto topic_specs = args.values("topic");
  const std::string duration_s = args.value("duration");
  const bool best_effort = args.flag("best-effort");
  const bool quiet = args.flag("quiet");
  const std::string profile = args.value("profile");
  const std::string ready_fd_s = args.value("ready-fd");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) args.usage_error("expected one output file FILE.mcap");
  double duration = 0;
  if (!duration_s.empty()) {
    try {
      size_t used = 0;
      duration = std::stod(duration_s, &used);
      if (used != duration_s.size() || !(duration > 0)) throw std::invalid_argument(duration_s);
    } catch (...) {
      args.usage_error("--duration must be a positive number of seconds, got '" + duration_s + "'");
    }
  }
  int ready_fd = -1;
  if (!ready_fd_s.empty()) {
    try {
      ready_fd = std::stoi(ready_fd_s);
    } catch (...) {
      args.usage_error("--ready-fd must be a file descriptor number");
    }
  }

  std::vector<bringup::RecordedTopic> topics;
  try {
    if (namespaces.empty() && topic_specs.empty()) namespaces.push_back("/omni");
    for (const auto& ns : namespaces)
      for (const auto& t : bringup::namespace_topics(ns)) topics.push_back(t);
    for (const auto& s : topic_specs) topics.push_back(bringup::parse_topic_spec(s));
  } catch (const std::invalid_argument& e) {
    args.usage_error(e.what());
  }
  // Each topic once.
  {
    std::vector<bringup::RecordedTopic> unique;
    for (const auto& t : topics)
      if (std::none_of(unique.begin(), unique.end(), [&](const auto& u) { return u.ros_name == t.ros_name; }))
        unique.push_back(t);
    topics = std::move(unique);
  }

  // Stop signals are taken synchronously (sigtimedwait) so the file is closed from this
  // thread, never from a signal handler.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &stop, nullptr);  // before any DDS thread exists

  bringup::mcap::Writer writer(files[0]);
  std::mutex mutex;  // writer, channel table (callbacks come from several DDS threads)
  std::map<std::string, uint16_t> schema_ids;
  struct ChannelState {
    int id = -1;
    uint32_t sequence = 0;
  };
  std::vector<ChannelState> channels(topics.size());
  bool closing = false;

  core::ContextOptions co;
  co.participant_name = "omni_record";
  co.profile_file = profile;
  co.intra_process = false;  // raw endpoints only
  core::Context context(co);
  core::QosProfile qos = core::control_path_qos();
  if (best_effort) qos.reliability = core::QosProfile::Reliability::BestEffort;

  std::vector<std::shared_ptr<core::RawSubscription>> subs;
  const auto subscribe = [&](size_t i) {
    const auto& t = topics[i];
    subs.push_back(context.create_raw_subscription(
        "rt" + t.ros_name, t.ros_type,
        [&, i](const std::vector<uint8_t>& cdr, const core::MessageInfo& info) {
          std::lock_guard<std::mutex> lk(mutex);
          if (closing) return;
          ChannelState& ch = channels[i];
          if (ch.id < 0) {  // channels appear with their first message, as in ros2 bag
            auto s = schema_ids.find(topics[i].ros_type);
            if (s == schema_ids.end()) {
              s = schema_ids
                      .emplace(topics[i].ros_type,
                               writer.add_schema(topics[i].ros_type, "ros2idl",
                                                 bringup::ros2idl_schema(topics[i].ros_type)))
                      .first;
            }
            ch.id = writer.add_channel(s->second, topics[i].ros_name, "cdr");
          }
          const auto recv = static_cast<uint64_t>(info.reception_timestamp_ns);
          const auto sent = info.source_timestamp_ns > 0 ? static_cast<uint64_t>(info.source_timestamp_ns) : recv;
          writer.write(static_cast<uint16_t>(ch.id), ch.sequence++, recv, sent, cdr.data(), cdr.size());
        },
        qos));
  };
  for (size_t i = 0; i < topics.size(); ++i) subscribe(i);
  if (!quiet)
    std::fprintf(stderr, "omni record: recording %zu topics into %s\n", topics.size(), files[0].c_str());
  if (ready_fd >= 0) {
    // "<readers>\n": omni launch --record makes the graph wait until it knows them all.
    const std::string ready = std::to_string(subs.size()) + "\n";
    if (::write(ready_fd, ready.data(), ready.size()) != static_cast<ssize_t>(ready.size()))
      std::perror("omni record: --ready-fd");
    ::close(ready_fd);
  }
  const auto start = std::chrono::steady_clock::now();
  int exit_code = kExitOk;
  for (;;) {
    const timespec one_second{1, 0};
    const int sig = ::sigtimedwait(&stop, nullptr, &one_second);
    if (sig == SIGINT || sig == SIGTERM) break;
    {
      std::lock_guard<std::mutex> lk(mutex);
      writer.flush();  // a crash loses at most the last second
    }
    if (duration > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(duration))
      break;
  }
  for (auto& s : subs) s->drain();  // samples that arrived but were not taken yet
  {
    std::lock_guard<std::mutex> lk(mutex);
    closing = true;
  }
  subs.clear();
  try {
    std::lock_guard<std::mutex> lk(mutex);
    writer.close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni record: %s\n", e.what());
    exit_code = kExitFailure;
  }
  if (!quiet)
    std::fprintf(stderr, "omni record: %llu messages in %s\n",
                 static_cast<unsigned long long>(writer.message_count()), files[0].c_str());
  return exit_code;
}

const Register reg("record", "record the topics of a running graph into an MCAP file (ROS 2 bag layout)", record);

}  // namespace
}  // namespace omni::cli
