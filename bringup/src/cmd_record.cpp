// omni record: records the topics of a running graph into MCAP files as rosbag2 does
// (profile ros2, ros2msg schemas, cdr messages, offered_qos_profiles, a rosbag2 Metadata
// record); docs/recording.md is the user's page.
//
// Which topics. By default every topic of the graph: the wire contract's topics of each --ns
// (default /omni), their clocks, the standard ROS 2 topics (<ns>/odom, <ns>/reference_path,
// /tf, /tf_static, /diagnostics) are subscribed before anything else, so that `omni launch
// --record` (which makes its processes wait for these readers, OMNI_WAIT_FOR_READERS)
// records them from their first sample; any other topic of a wire type is subscribed when DDS
// discovery shows its writer (from the moment it is matched), with the QoS its writers offer
// (as rosbag2 adapts to the offers). --topic selects topics instead; --exclude REGEX drops
// topics whose ROS name it matches (std::regex_search, ECMAScript).
//
// Time. Every sample is written as it arrives on the DDS listener thread: the CDR bytes as
// on the wire (with the encapsulation header, like rosbag2) and publish_time = the writer's
// source timestamp (wall clock). log_time is the reception time (wall clock), or with
// --use-sim-time (what `omni launch --record` passes for a lockstep graph) the simulation
// time of the message's step: the stamp it carries when that is a sim-time stamp (nearer its
// namespace's latest /clock than the wall clock), else the latest /clock of its namespace
// (<ns>/clock, else /clock) when it arrived, e.g. /diagnostics, stamped in wall time.
//
// Stops on SIGINT/SIGTERM or after --duration, takes what the readers still hold, then
// writes the summary and footer and renames FILE.mcap.active to FILE.mcap.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <regex>
#include <set>

#include "bag_writer.hpp"
#include "mcap_ros.hpp"
#include "omni/bringup/cli.hpp"
#include "omni/bringup/mcap.hpp"
#include "omni/core/transport.hpp"

namespace omni::cli {
namespace {

// The namespace of a ROS name ("/omni/odom" -> "/omni", "/tf" -> "").
std::string namespace_of(const std::string& topic) { return topic.substr(0, topic.rfind('/')); }

bool is_clock(const std::string& topic) {
  return topic == "/clock" || (topic.size() > 6 && topic.compare(topic.size() - 6, 6, "/clock") == 0);
}

bringup::OfferedQos offered(const core::QosProfile& q) {
  bringup::OfferedQos o;
  o.reliable = q.reliability == core::QosProfile::Reliability::Reliable;
  o.transient_local = q.durability == core::QosProfile::Durability::TransientLocal;
  o.deadline_ns = q.deadline.count();
  o.liveliness_manual_by_topic = q.liveliness == core::QosProfile::Liveliness::ManualByTopic;
  o.liveliness_lease_ns = q.liveliness_lease.count();
  return o;
}

struct RecordArgs {
  std::string file, profile, schema_encoding = "ros2msg", compression;
  std::vector<std::string> namespaces, topics, excludes;
  double duration = 0, max_duration = 0;
  double max_size = 0;  // bytes
  int ready_fd = -1;
  bool best_effort = false, quiet = false, use_sim_time = false;
};

int record(const Options& o, RecordArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<RecordArgs>();
  o.description(
      "Records every topic of the graph into FILE.mcap as rosbag2 does (profile ros2, ros2msg schemas, cdr "
      "messages, offered_qos_profiles per channel, a rosbag2 Metadata record): the topics of each namespace, "
      "/clock, /tf, /tf_static, /diagnostics from their first sample, and any other topic of a wire type from "
      "the moment DDS discovery shows its publisher. Runs until SIGINT/SIGTERM or --duration.");
  o.positional("FILE.mcap", a->file, "the recording (FILE.mcap.active while it runs)");
  o.list("--ns", a->namespaces, "NAMESPACE", "record this namespace's topics (default /omni)");
  o.list("--topics,--topic", a->topics, "/NAME[:PKG/msg/TYPE]",
         "record only the named topics (the type from the name, else from discovery)");
  o.list("--exclude", a->excludes, "REGEX", "drop the topics whose name matches");
  o.flag("--use-sim-time", a->use_sim_time,
         "log time is the simulation time (each message's step, from its namespace's clock); default: wall clock");
  o.choice("--schema-encoding", a->schema_encoding, {"ros2msg", "ros2idl"}, "schemas as .msg text or IDL (default ros2msg)");
  o.option("--compression", a->compression, "none|zstd|lz4", "chunk compression (default none, like rosbag2)");
  o.option("--max-bag-size", a->max_size, "BYTES", "split into FILE_0.mcap, FILE_1.mcap... at this size");
  o.option("--max-bag-duration", a->max_duration, "S", "split at this many seconds of log time");
  o.option("--duration", a->duration, "S", "stop after S seconds");
  o.flag("--best-effort", a->best_effort, "subscribe BEST_EFFORT");
  o.option("--profile", a->profile, "FASTDDS.xml", "Fast DDS XML profiles (default: $OMNI_FASTDDS_PROFILE)");
  o.option("--ready-fd", a->ready_fd, "FD", "write the number of readers to FD once they exist (omni launch --record)");
  o.flag("-q,--quiet", a->quiet, "print nothing but errors");
  o.footer("A leftover FILE.mcap.active is a recording that did not finish (chunks are flushed every second): "
           "`omni bag reindex` repairs it. See docs/recording.md.");
  return [o, a] { return record(o, *a); };
}

int record(const Options& o, RecordArgs& a) {
  auto& namespaces = a.namespaces;
  const auto& topic_specs = a.topics;
  const auto& exclude_specs = a.excludes;
  const auto positive = [&](const char* name, double v) {
    if (v < 0 || !std::isfinite(v)) o.fail(std::string("--") + name + " must be a positive number, got " + std::to_string(v));
    return v;
  };
  const double duration = positive("duration", a.duration);
  const bool best_effort = a.best_effort;
  const bool quiet = a.quiet;
  const bool use_sim_time = a.use_sim_time;
  const std::string& profile = a.profile;
  const std::string& schema_encoding = a.schema_encoding;
  const double max_duration = positive("max-bag-duration", a.max_duration);
  const std::vector<std::string> files{a.file};
  if (o.given("--duration") && !(duration > 0)) o.fail("--duration must be a positive number");
  if (o.given("--max-bag-size") && a.max_size <= 0)
    o.fail("--max-bag-size must be a positive number of bytes, got " + std::to_string(a.max_size));
  make_parent_directory(o, "FILE.mcap", a.file);
  bringup::BagWriter::Options bag_options;
  bag_options.schema_encoding = schema_encoding;
  try {
    bag_options.compression = bringup::mcap::parse_compression(a.compression);
  } catch (const std::invalid_argument& e) {
    o.fail(std::string("--compression: ") + e.what());
  }
  if (a.max_size > 0) bag_options.max_bytes = static_cast<uint64_t>(a.max_size);
  bag_options.max_duration_ns = static_cast<uint64_t>(max_duration * 1e9);
  const int ready_fd = a.ready_fd;
  std::vector<std::regex> excludes;
  for (const auto& e : exclude_specs) {
    try {
      excludes.emplace_back(e, std::regex::ECMAScript);
    } catch (const std::regex_error& err) {
      o.fail("--exclude '" + e + "' is not a regular expression: " + err.what());
    }
  }
  const auto excluded = [&](const std::string& topic) {
    return std::any_of(excludes.begin(), excludes.end(), [&](const std::regex& r) { return std::regex_search(topic, r); });
  };

  // Subscribed before anything else: the selected topics, or the graph's known ones.
  const bool everything = topic_specs.empty();
  std::vector<bringup::RecordedTopic> known;
  std::set<std::string> selected;  // --topic names (those of unknown type come from discovery)
  try {
    if (everything) {
      if (namespaces.empty()) namespaces.push_back("/omni");
      for (const auto& ns : namespaces) {
        for (const auto& t : bringup::namespace_topics(ns)) known.push_back(t);
        for (const auto& t : bringup::standard_topics(ns)) known.push_back(t);
      }
      for (const auto& t : bringup::graph_topics()) known.push_back(t);
    } else {
      for (const auto& ns : namespaces)
        for (const auto& t : bringup::namespace_topics(ns)) known.push_back(t);
      for (const auto& s : topic_specs) {
        const auto t = bringup::parse_topic_spec(s);
        selected.insert(t.ros_name);
        if (!t.ros_type.empty()) known.push_back(t);
      }
    }
  } catch (const std::invalid_argument& e) {
    o.fail(e.what());
  }

  // Stop signals are taken synchronously (sigtimedwait) so the file is closed from this
  // thread, never from a signal handler.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &stop, nullptr);  // before any DDS thread exists

  std::unique_ptr<bringup::BagWriter> bag;
  try {
    bag = std::make_unique<bringup::BagWriter>(files[0], bag_options);
  } catch (const bringup::mcap::McapError& e) {
    std::fprintf(stderr, "omni record: %s\n", e.what());
    return kExitUsage;
  }

  core::ContextOptions co;
  co.participant_name = "omni_record";
  co.profile_file = profile;
  co.intra_process = false;  // raw endpoints only
  co.observe_graph = true;   // offered QoS of the writers, and topics to record as they appear
  core::Context context(co);

  std::mutex mutex;  // bag, topic table, clocks (callbacks come from several DDS threads)
  struct Topic {
    bringup::RecordedTopic t;
    int index = -1;  // in the bag, once its first message came
    std::shared_ptr<core::RawSubscription> sub;
  };
  std::vector<std::unique_ptr<Topic>> topics;
  std::set<std::string> subscribed, skipped;
  std::map<std::string, int64_t> clocks;  // namespace of the clock topic ("" for /clock) -> latest sim time
  bool closing = false;
  std::string failure;  // a write that failed on a DDS thread (the main loop reports it)

  // The sim time current in `ns` (its own clock, else /clock, else the latest of any).
  const auto sim_now = [&](const std::string& ns) -> int64_t {
    auto it = clocks.find(ns);
    if (it == clocks.end()) it = clocks.find("");
    if (it != clocks.end()) return it->second;
    int64_t latest = 0;
    for (const auto& [n, t] : clocks) latest = std::max(latest, t);
    return latest;
  };

  const auto on_sample = [&](Topic& topic, const std::vector<uint8_t>& cdr, const core::MessageInfo& info) {
    std::lock_guard<std::mutex> lk(mutex);
    if (closing) return;
    const auto recv = static_cast<uint64_t>(info.reception_timestamp_ns);
    const auto sent = info.source_timestamp_ns > 0 ? static_cast<uint64_t>(info.source_timestamp_ns) : recv;
    uint64_t log_time = recv;
    if (use_sim_time) {
      const std::string ns = namespace_of(topic.t.ros_name);
      const int64_t stamp = bringup::leading_stamp_ns(topic.t.ros_type, cdr.data(), cdr.size());
      if (is_clock(topic.t.ros_name) && stamp >= 0) {
        int64_t& c = clocks[ns];
        c = std::max(c, stamp);
      }
      const int64_t now = sim_now(ns);
      // A sim-time stamp is nearer the sim clock than the wall clock (by decades, for a
      // simulation that starts at t = 0); the recorder's /clock reader may lag the others.
      const int64_t wall = info.reception_timestamp_ns;
      const bool sim_stamp = stamp >= 0 && std::llabs(stamp - now) < std::llabs(stamp - wall);
      log_time = static_cast<uint64_t>(sim_stamp ? stamp : now);
    }
    if (topic.index < 0) {
      // The QoS of the topic's writers, from discovery (rosbag2: one entry per publisher).
      std::vector<bringup::OfferedQos> offers;
      for (const auto& e : context.discovered_endpoints())
        if (e.is_writer && e.dds_topic == "rt" + topic.t.ros_name) offers.push_back(offered(e.qos));
      topic.index = static_cast<int>(
          bag->add_topic({topic.t.ros_name, topic.t.ros_type, bringup::offered_qos_profiles_yaml(offers)}));
    }
    try {
      bag->write(static_cast<size_t>(topic.index), log_time, sent, cdr.data(), cdr.size());
    } catch (const std::exception& e) {  // a full disk: stop recording, and say so
      failure = e.what();
      closing = true;
    }
  };

  const auto subscribe = [&](const bringup::RecordedTopic& t, const core::QosProfile& qos) {
    if (!subscribed.insert(t.ros_name).second) return;
    topics.push_back(std::make_unique<Topic>());
    Topic* topic = topics.back().get();
    topic->t = t;
    // Unbounded types (Path, TFMessage, DiagnosticArray): payloads sized to each sample, not
    // the type's bound (megabytes) times the history depth.
    core::QosProfile q = qos;
    const auto* w = core::find_wire_type(t.ros_type);
    if (w != nullptr && w->max_cdr_size > 64 * 1024) q.payloads_on_demand = true;
    auto sub = context.create_raw_subscription(
        "rt" + t.ros_name, t.ros_type,
        [&, topic](const std::vector<uint8_t>& cdr, const core::MessageInfo& info) { on_sample(*topic, cdr, info); }, q);
    std::lock_guard<std::mutex> lk(mutex);
    topic->sub = std::move(sub);
  };

  core::QosProfile qos = core::control_path_qos();
  if (best_effort) qos.reliability = core::QosProfile::Reliability::BestEffort;
  size_t readers = 0;
  for (const auto& t : known) {
    if (excluded(t.ros_name) || subscribed.count(t.ros_name)) continue;
    core::QosProfile q = qos;
    if (t.ros_name == "/tf_static") q.durability = core::QosProfile::Durability::TransientLocal;  // latched, as in ROS 2
    subscribe(t, q);
    ++readers;
  }

  // Topics that DDS discovery shows: subscribed with the QoS their writers offer.
  const auto discover = [&] {
    std::map<std::string, std::vector<core::DiscoveredEndpoint>> writers;
    for (const auto& e : context.discovered_endpoints())
      if (e.is_writer && e.dds_topic.rfind("rt/", 0) == 0) writers[e.dds_topic.substr(2)].push_back(e);
    for (const auto& [name, ws] : writers) {
      if (subscribed.count(name) || skipped.count(name)) continue;
      if (!everything && selected.count(name) == 0) continue;
      if (excluded(name)) continue;
      const std::string type = bringup::ros_type_of_dds(ws.front().dds_type);
      if (core::find_wire_type(type) == nullptr) {
        skipped.insert(name);
        if (!quiet)
          std::fprintf(stderr, "omni record: not recording %s: its type %s is not a wire type of this build\n",
                       name.c_str(), ws.front().dds_type.c_str());
        continue;
      }
      core::QosProfile q = core::control_path_qos();
      const bool all_reliable = std::all_of(ws.begin(), ws.end(), [](const auto& e) {
        return e.qos.reliability == core::QosProfile::Reliability::Reliable;
      });
      const bool all_latched = std::all_of(ws.begin(), ws.end(), [](const auto& e) {
        return e.qos.durability == core::QosProfile::Durability::TransientLocal;
      });
      if (!all_reliable || best_effort) q.reliability = core::QosProfile::Reliability::BestEffort;
      if (all_latched) q.durability = core::QosProfile::Durability::TransientLocal;
      try {
        subscribe({name, type}, q);
        if (!quiet) std::fprintf(stderr, "omni record: recording %s (%s), discovered\n", name.c_str(), type.c_str());
      } catch (const std::exception& e) {
        skipped.insert(name);
        std::fprintf(stderr, "omni record: cannot subscribe to %s: %s\n", name.c_str(), e.what());
      }
    }
  };

  if (!quiet) {
    std::string what = everything ? "every topic" : std::to_string(topic_specs.size()) + " topics";
    std::fprintf(stderr, "omni record: recording %s (%zu subscribed up front) into %s%s\n", what.c_str(), readers,
                 files[0].c_str(), use_sim_time ? " (log time: sim time)" : "");
  }
  if (ready_fd >= 0) {
    // "<readers>\n": omni launch --record makes the graph wait until it knows them all.
    const std::string ready = std::to_string(readers) + "\n";
    if (::write(ready_fd, ready.data(), ready.size()) != static_cast<ssize_t>(ready.size()))
      std::perror("omni record: --ready-fd");
    ::close(ready_fd);
  }
  const auto start = std::chrono::steady_clock::now();
  auto last_flush = start;
  int exit_code = kExitOk;
  for (;;) {
    const timespec tick{0, 100 * 1000 * 1000};
    const int sig = ::sigtimedwait(&stop, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
    {
      std::lock_guard<std::mutex> lk(mutex);
      if (!failure.empty()) {
        std::fprintf(stderr, "omni record: %s\n", failure.c_str());
        exit_code = kExitFailure;
        break;
      }
    }
    discover();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_flush >= std::chrono::seconds(1)) {
      last_flush = now;
      std::lock_guard<std::mutex> lk(mutex);
      try {
        bag->flush();  // a crash loses at most the last second
      } catch (const std::exception& e) {
        std::fprintf(stderr, "omni record: %s\n", e.what());
        closing = true;
        exit_code = kExitFailure;
        break;
      }
    }
    if (duration > 0 && now - start >= std::chrono::duration<double>(duration)) break;
  }
  std::vector<std::shared_ptr<core::RawSubscription>> subs;
  {
    std::lock_guard<std::mutex> lk(mutex);
    for (auto& t : topics) subs.push_back(t->sub);
  }
  for (auto& s : subs)
    if (s) s->drain();  // samples that arrived but were not taken yet
  {
    std::lock_guard<std::mutex> lk(mutex);
    closing = true;
    for (auto& t : topics) t->sub.reset();
  }
  subs.clear();
  try {
    std::lock_guard<std::mutex> lk(mutex);
    bag->close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni record: %s\n", e.what());
    exit_code = kExitFailure;
  }
  if (!quiet) {
    std::string list;
    for (const auto& f : bag->files()) list += " " + f;
    std::fprintf(stderr, "omni record: %llu messages in%s\n", static_cast<unsigned long long>(bag->message_count()),
                 list.c_str());
  }
  return exit_code;
}

const Register reg("record", "record every topic of a running graph into MCAP files (rosbag2's layout)", define);

}  // namespace
}  // namespace omni::cli
