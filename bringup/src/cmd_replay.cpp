// omni replay: publishes a recording back onto the DDS domain at its recorded pace, with
// the options of `ros2 bag play` (--rate, --start-offset, --loop, --remap, --topics, --clock).
//
// Each channel gets a raw (CDR) publisher on its topic with the type its schema names,
// so the graph's typed subscriptions and `omni record` receive the very bytes that were
// recorded. Pace: the messages in log time order; message i goes out at
// start + (log_time_i - log_time_0) / rate, so a lockstep recording (log time = sim time)
// plays at the robot's pace: 60 s for the paper's run at rate 1. --rate 0: as fast as the
// readers take it (no sleeping; the publisher waits for their acknowledgments instead).
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <thread>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/mcap.hpp"
#include "omni/core/transport.hpp"

namespace omni::cli {
namespace {

struct ReplayArgs {
  std::string file, clock, profile;
  double rate = 1.0, wait = 5.0, start_offset = 0.0;
  bool loop = false;
  std::vector<std::string> topics, remaps;
};

int replay(const Options& o, const ReplayArgs& a);

Run define(Options& o) {
  auto a = std::make_shared<ReplayArgs>();
  o.description(
      "Publishes the messages of FILE.mcap on their topics in log time order, at the recorded pace (a lockstep "
      "recording at its robot pace). Before the first message it waits until every topic has a subscriber; at "
      "the end until they acknowledged everything (RELIABLE).");
  o.positional("FILE.mcap", a->file, "the recording");
  o.option("--rate", a->rate, "R", "R times faster than recorded; 0: as fast as the readers take it (default 1)");
  o.option("--start-offset", a->start_offset, "S", "skip the first S seconds");
  o.flag("--loop", a->loop, "play it again until SIGINT/SIGTERM");
  o.optional("--clock", a->clock, "HZ",
             "publish /clock with the recording's time at HZ (default 40) instead of the recorded /clock");
  o.list("--topics,--topic", a->topics, "/NAME", "replay only this topic");
  o.list("--remap", a->remaps, "FROM:=TO", "publish topic FROM as TO");
  o.option("--wait", a->wait, "S", "how long to wait for subscribers, s (default 5)");
  o.option("--profile", a->profile, "FASTDDS.xml", "Fast DDS XML profiles (default: $OMNI_FASTDDS_PROFILE)");
  return [o, a] { return replay(o, *a); };
}

int replay(const Options& o, const ReplayArgs& a) {
  const auto non_negative = [&](const char* name, double v, bool zero_ok) {
    if (!std::isfinite(v) || v < 0 || (!zero_ok && v == 0))
      o.fail(std::string("--") + name + " must be a " + (zero_ok ? "non-negative" : "positive") + " number, got " +
             std::to_string(v));
    return v;
  };
  const double rate = non_negative("rate", a.rate, true);
  const double wait_s = non_negative("wait", a.wait, false);
  const double start_offset = non_negative("start-offset", a.start_offset, true);
  const bool loop = a.loop;
  double clock_hz = 0;
  if (o.given("--clock")) {
    clock_hz = 40.0;
    if (!a.clock.empty()) {
      try {
        size_t used = 0;
        clock_hz = std::stod(a.clock, &used);
        if (used != a.clock.size()) clock_hz = -1;
      } catch (...) {
        clock_hz = -1;
      }
      if (!(clock_hz > 0)) o.fail("--clock must be a positive frequency in Hz, got '" + a.clock + "'");
    }
  }
  const auto& only = a.topics;
  std::map<std::string, std::string> remap;
  for (const auto& r : a.remaps) {
    const auto at = r.find(":=");
    if (at == std::string::npos || at == 0 || at + 2 == r.size()) o.fail("--remap must be FROM:=TO, got '" + r + "'");
    remap[r.substr(0, at)] = r.substr(at + 2);
  }
  const std::string& profile = a.profile;
  const std::vector<std::string> files{a.file};

  bringup::mcap::Recording rec;
  try {
    rec = bringup::mcap::read(files[0]);
  } catch (const bringup::mcap::McapError& e) {
    std::fprintf(stderr, "omni replay: %s\n", e.what());
    return kExitUsage;
  }
  if (!rec.complete) std::fprintf(stderr, "omni replay: warning: %s: %s\n", files[0].c_str(), rec.problem.c_str());
  for (const auto& [from, to] : remap) {
    if (std::none_of(rec.channels.begin(), rec.channels.end(), [&](const auto& c) { return c.second.topic == from; }))
      std::fprintf(stderr, "omni replay: warning: --remap %s:=%s: %s has no topic %s\n", from.c_str(), to.c_str(),
                   files[0].c_str(), from.c_str());
  }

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
  std::map<std::string, std::shared_ptr<core::RawPublisher>> by_topic;  // channels of one topic share it
  for (const auto& [id, ch] : rec.channels) {
    if (!only.empty() && std::find(only.begin(), only.end(), ch.topic) == only.end()) continue;
    if (clock_hz > 0 && ch.topic == "/clock") continue;  // --clock publishes it
    const auto s = rec.schemas.find(ch.schema_id);
    const std::string type = s == rec.schemas.end() ? "" : s->second.name;
    if (ch.message_encoding != "cdr" || core::find_wire_type(type) == nullptr) {
      std::fprintf(stderr, "omni replay: skipping %s (%s, %s): not a wire type of this build\n", ch.topic.c_str(),
                   type.c_str(), ch.message_encoding.c_str());
      continue;
    }
    const auto r = remap.find(ch.topic);
    const std::string topic = r == remap.end() ? ch.topic : r->second;
    try {
      auto& p = by_topic[topic];
      if (!p) p = context.create_raw_publisher(core::dds_topic_name("", topic), type);
      pubs[id] = p;
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "omni replay: %s: channel %s: %s\n", files[0].c_str(), topic.c_str(), e.what());
      return kExitUsage;
    }
  }
  std::shared_ptr<core::RawPublisher> clock_pub;
  if (clock_hz > 0) {
    clock_pub = context.create_raw_publisher("rt/clock", "rosgraph_msgs/msg/Clock");
    by_topic["/clock"] = clock_pub;
  }
  if (pubs.empty()) {
    std::fprintf(stderr, "omni replay: %s: nothing to replay\n", files[0].c_str());
    return kExitUsage;
  }
  const auto wait = std::chrono::milliseconds(static_cast<long>(wait_s * 1000));
  const auto wait_deadline = std::chrono::steady_clock::now() + wait;
  for (const auto& [topic, p] : by_topic) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(wait_deadline - std::chrono::steady_clock::now());
    if (!p->wait_for_subscriptions(1, std::max(left, std::chrono::milliseconds(0))))
      std::fprintf(stderr, "omni replay: no subscriber on %s yet; publishing anyway\n", p->topic().c_str());
  }

  // Log time order (stable: arrival order among equal times).
  std::vector<size_t> order(rec.messages.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return rec.messages[a].log_time < rec.messages[b].log_time; });
  const uint64_t first = order.empty() ? 0 : rec.messages[order.front()].log_time;
  const uint64_t t0 = first + static_cast<uint64_t>(start_offset * 1e9);

  const auto publish_clock = [&](uint64_t t) {
    rosgraph_msgs::msg::Clock c;
    c.clock().sec(static_cast<int32_t>(t / 1000000000ULL));
    c.clock().nanosec(static_cast<uint32_t>(t % 1000000000ULL));
    const auto cdr = core::to_cdr(c);
    clock_pub->publish(cdr.data(), cdr.size());
  };
  const auto clock_period = std::chrono::nanoseconds(clock_hz > 0 ? static_cast<int64_t>(1e9 / clock_hz) : 0);

  const timespec no_wait{0, 0};
  uint64_t sent = 0;
  bool interrupted = false;
  do {
    const auto start = std::chrono::steady_clock::now();
    auto next_clock = start;
    // The wall time at which recording time t is due (rate > 0).
    const auto due = [&](uint64_t t) {
      return start + std::chrono::nanoseconds(static_cast<int64_t>(static_cast<double>(t >= t0 ? t - t0 : 0) / rate));
    };
    for (size_t i : order) {
      const auto& m = rec.messages[i];
      if (m.log_time < t0) continue;
      auto p = pubs.find(m.channel_id);
      if (p == pubs.end()) continue;
      if (rate > 0) {
        const auto when = due(m.log_time);
        // --clock: the recording's time at HZ while waiting for the next message.
        while (clock_pub && next_clock < when) {
          std::this_thread::sleep_until(next_clock);
          const auto since = std::chrono::duration_cast<std::chrono::nanoseconds>(next_clock - start).count();
          publish_clock(t0 + static_cast<uint64_t>(static_cast<double>(since) * rate));
          next_clock += clock_period;
        }
        std::this_thread::sleep_until(when);
      } else if (clock_pub && std::chrono::steady_clock::now() >= next_clock) {
        publish_clock(m.log_time);
        next_clock = std::chrono::steady_clock::now() + clock_period;
      }
      if (::sigtimedwait(&stop, nullptr, &no_wait) > 0) { interrupted = true; break; }
      try {
        p->second->publish(m.data.data(), m.data.size());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "omni replay: %s: %s\n", files[0].c_str(), e.what());
        return kExitFailure;
      }
      ++sent;
      // A KEEP_LAST writer overwrites samples not yet acknowledged; let the readers catch up
      // well before the history (depth 1000) wraps: often when there is no pace at all.
      if (p->second->published() % (rate > 0 ? 200 : 50) == 0)
        p->second->wait_for_acknowledgments(std::chrono::seconds(2));
    }
    if (!interrupted && loop && ::sigtimedwait(&stop, nullptr, &no_wait) > 0) interrupted = true;
  } while (loop && !interrupted);
  for (const auto& [topic, p] : by_topic) p->wait_for_acknowledgments(std::chrono::seconds(5));
  std::fprintf(stderr, "omni replay: %llu messages on %zu topics%s\n", static_cast<unsigned long long>(sent),
               by_topic.size() - (clock_pub ? 1 : 0), interrupted ? " (interrupted)" : "");
  return interrupted ? 130 : kExitOk;
}

const Register reg("replay", "publish an MCAP recording back onto the DDS domain at its recorded pace", define);

}  // namespace
}  // namespace omni::cli
