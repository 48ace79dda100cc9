// omni replay: publishes a recording back onto the DDS domain at its recorded pace.
//
// Each channel gets a raw (CDR) publisher on its topic with the type its schema names,
// so the graph's typed subscriptions and `omni record` receive the very bytes that were
// recorded. Pace: message i goes out at start + (log_time_i - log_time_0) / rate.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/mcap.hpp"
#include "omni/core/transport.hpp"

namespace omni::cli {
namespace {

constexpr const char* kHelp =
    "usage: omni replay FILE.mcap [--rate R] [--wait SECONDS] [--topic /name ...] [--profile FASTDDS.xml]\n\n"
    "Publishes the messages of FILE.mcap on their topics, at the recorded pace (--rate R:\n"
    "R times faster). Before the first message it waits up to --wait seconds (default 5)\n"
    "until every topic has a subscriber; at the end it waits until they acknowledged\n"
    "everything (RELIABLE). --topic limits the replay to the named topics. Stops on\n"
    "SIGINT/SIGTERM.\n";

double positive(Args& args, const std::string& name, double fallback) {
  const std::string v = args.value(name);
  if (v.empty()) return fallback;
  try {
    size_t used = 0;
    const double d = std::stod(v, &used);
    if (used != v.size() || !(d > 0)) throw std::invalid_argument(v);
    return d;
  } catch (...) {
    args.usage_error("--" + name + " must be a positive number, got '" + v + "'");
  }
}

int replay(const std::vector<std::string>& argv) {
  Args args("replay", argv);
  if (args.flag("help")) { std::printf("%s", kHelp); return kExitOk; }
  const double rate = positive(args, "rate", 1.0);
  const double wait_s = positive(args, "wait", 5.0);
  const auto only = args.values("topic");
  const std::string profile = args.value("profile");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 1) args.usage_error("expected one recording FILE.mcap");

  bringup::mcap::Recording rec;
  try {
    rec = bringup::mcap::read(files[0]);
  } catch (const bringup::mcap::McapError& e) {
    std::fprintf(stderr, "omni replay: %s\n", e.what());
    return kExitUsage;
  }
  if (!rec.complete) std::fprintf(stderr, "omni replay: warning: %s: %s\n", files[0].c_str(), rec.problem.c_str());

  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  core::ContextOptions co;
  co.participant_name = "omni_replay";
  co.profile_file = profile;
  co.intra_process = false;
  core::Context context(co);
  std::map<uint16_t, std::shared_ptr<core::RawPublisher>> pubs;
  for (const auto& [id, ch] : rec.channels) {
    if (!only.empty() && std::find(only.begin(), only.end(), ch.topic) == only.end()) continue;
    const auto s = rec.schemas.find(ch.schema_id);
    const std::string type = s == rec.schemas.end() ? "" : s->second.name;
    if (ch.message_encoding != "cdr" || core::find_wire_type(type) == nullptr) {
      std::fprintf(stderr, "omni replay: skipping %s (%s, %s): not a wire type of this build\n", ch.topic.c_str(),
                   type.c_str(), ch.message_encoding.c_str());
      continue;
    }
    try {
      pubs[id] = context.create_raw_publisher(core::dds_topic_name("", ch.topic), type);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "omni replay: %s: channel %s: %s\n", files[0].c_str(), ch.topic.c_str(), e.what());
      return kExitUsage;
    }
  }
  if (pubs.empty()) {
    std::fprintf(stderr, "omni replay: %s: nothing to replay\n", files[0].c_str());
    return kExitUsage;
  }
  const auto wait = std::chrono::milliseconds(static_cast<long>(wait_s * 1000));
  const auto wait_deadline = std::chrono::steady_clock::now() + wait;
  for (const auto& [id, p] : pubs) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(wait_deadline - std::chrono::steady_clock::now());
    if (!p->wait_for_subscriptions(1, std::max(left, std::chrono::milliseconds(0))))
      std::fprintf(stderr, "omni replay: no subscriber on %s yet; publishing anyway\n", p->topic().c_str());
  }

  const timespec no_wait{0, 0};
  uint64_t sent = 0;
  bool interrupted = false;
  const auto start = std::chrono::steady_clock::now();
  const uint64_t t0 = rec.messages.empty() ? 0 : rec.messages.front().log_time;
  for (const auto& m : rec.messages) {
    auto p = pubs.find(m.channel_id);
    if (p == pubs.end()) continue;
    const auto offset = std::chrono::nanoseconds(static_cast<int64_t>(
        static_cast<double>(m.log_time >= t0 ? m.log_time - t0 : 0) / rate));
    std::this_thread::sleep_until(start + offset);
    if (::sigtimedwait(&stop, nullptr, &no_wait) > 0) { interrupted = true; break; }
    try {
      p->second->publish(m.data.data(), m.data.size());
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "omni replay: %s: %s\n", files[0].c_str(), e.what());
      return kExitFailure;
    }
    ++sent;
    // A KEEP_LAST writer overwrites samples not yet acknowledged; at high --rate let
    // the readers catch up well before the history (depth 1000) wraps.
    if (p->second->published() % 200 == 0) p->second->wait_for_acknowledgments(std::chrono::seconds(2));
  }
  for (const auto& [id, p] : pubs) p->wait_for_acknowledgments(std::chrono::seconds(5));
  std::fprintf(stderr, "omni replay: %llu messages on %zu topics%s\n", static_cast<unsigned long long>(sent),
               pubs.size(), interrupted ? " (interrupted)" : "");
  return interrupted ? 130 : kExitOk;
}

const Register reg("replay", "publish an MCAP recording back onto the DDS domain at its recorded pace", replay);

}  // namespace
}  // namespace omni::cli
