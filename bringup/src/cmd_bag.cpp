// omni bag: what a recording holds (`omni bag info`, like `ros2 bag info`) and the repair of a
// recording that a crash left without its summary (`omni bag reindex`, like `ros2 bag reindex`).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <ctime>
#include <map>
#include <regex>
#include <set>
#include <vector>

#include "omni/bringup/cli.hpp"
#include "omni/bringup/mcap.hpp"

namespace omni::cli {
namespace {

std::string human_size(uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

// "Jan  1 1970 00:01:00.000000000 (60.000000000)", local time as ros2 bag info prints it.
std::string when(uint64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000ULL);
  std::tm tm{};
  ::localtime_r(&s, &tm);
  char date[64], buf[128];
  std::strftime(date, sizeof date, "%b %e %Y %H:%M:%S", &tm);
  std::snprintf(buf, sizeof buf, "%s.%09llu (%llu.%09llu)", date, static_cast<unsigned long long>(ns % 1000000000ULL),
                static_cast<unsigned long long>(ns / 1000000000ULL), static_cast<unsigned long long>(ns % 1000000000ULL));
  return buf;
}

// "2 publishers: reliable, volatile" from offered_qos_profiles (Humble's integer enums).
std::string qos_summary(const std::map<std::string, std::string>& metadata) {
  const auto it = metadata.find("offered_qos_profiles");
  if (it == metadata.end()) return "unknown";
  const std::string& y = it->second;
  static const std::regex rel(R"(reliability: (\d))"), dur(R"(durability: (\d))");
  std::set<std::string> rels, durs;
  size_t publishers = 0;
  for (std::sregex_iterator i(y.begin(), y.end(), rel), e; i != e; ++i, ++publishers)
    rels.insert((*i)[1] == "1" ? "reliable" : (*i)[1] == "2" ? "best_effort" : "reliability " + (*i)[1].str());
  for (std::sregex_iterator i(y.begin(), y.end(), dur), e; i != e; ++i)
    durs.insert((*i)[1] == "1" ? "transient_local" : (*i)[1] == "2" ? "volatile" : "durability " + (*i)[1].str());
  std::string s = std::to_string(publishers) + (publishers == 1 ? " publisher" : " publishers");
  for (const auto* set : {&rels, &durs})
    for (const auto& v : *set) s += ", " + v;
  return s;
}

int info(const std::string& path) {
  bringup::mcap::Recording r;
  try {
    r = bringup::mcap::read(path);
  } catch (const bringup::mcap::McapError& e) {
    std::fprintf(stderr, "omni bag info: %s\n", e.what());
    return kExitUsage;
  }
  uint64_t start = UINT64_MAX, end = 0;
  struct TopicStats {
    uint64_t count = 0, first = UINT64_MAX, last = 0;
  };
  std::map<uint16_t, TopicStats> stats;
  // Drops: every omni_msgs message carries its publisher's seq counter after the stamp
  // (bytes 12..19 of the little-endian CDR); a gap is a sample written and not recorded.
  std::map<uint16_t, std::set<uint64_t>> seqs;
  std::set<uint16_t> counted;
  for (const auto& [id, ch] : r.channels) {
    const auto sc = r.schemas.find(ch.schema_id);
    if (sc != r.schemas.end() && sc->second.name.rfind("omni_msgs/", 0) == 0 && ch.message_encoding == "cdr")
      counted.insert(id);
  }
  for (const auto& m : r.messages) {
    if (counted.count(m.channel_id) && m.data.size() >= 20 && (m.data[1] & 1)) {
      uint64_t seq = 0;
      for (int i = 0; i < 8; ++i) seq |= static_cast<uint64_t>(m.data[12 + i]) << (8 * i);
      seqs[m.channel_id].insert(seq);
    }
    start = std::min(start, m.log_time);
    end = std::max(end, m.log_time);
    auto& s = stats[m.channel_id];
    ++s.count;
    s.first = std::min(s.first, m.log_time);
    s.last = std::max(s.last, m.log_time);
  }
  if (r.messages.empty()) start = end = 0;
  std::set<std::string> compressions, encodings;
  for (const auto& c : r.chunk_compressions) compressions.insert(c.empty() ? "none" : c);
  for (const auto& [id, s] : r.schemas) encodings.insert(s.encoding);
  auto join = [](const std::set<std::string>& s) {
    std::string out;
    for (const auto& v : s) out += (out.empty() ? "" : ", ") + v;
    return out.empty() ? std::string("none") : out;
  };
  std::string distro = "unknown";
  for (const auto& m : r.metadata)
    if (m.name == "rosbag2" && m.metadata.count("ROS_DISTRO")) distro = m.metadata.at("ROS_DISTRO");
  std::printf("Files:             %s\n", path.c_str());
  std::printf("Bag size:          %s (%llu bytes)\n", human_size(r.file_size).c_str(),
              static_cast<unsigned long long>(r.file_size));
  std::printf("Storage id:        mcap (profile %s, written by %s)\n", r.profile.c_str(), r.library.c_str());
  std::printf("ROS Distro:        %s\n", distro.c_str());
  if (r.complete && r.has_summary) {
    std::printf("Status:            complete (summary and indexes present)\n");
  } else {
    std::printf("Status:            recoverable: %s; `omni bag reindex %s` writes a complete file\n",
                r.problem.empty() ? "no summary section" : r.problem.c_str(), path.c_str());
  }
  std::printf("Compression:       %s (chunks)\n", join(compressions).c_str());
  std::printf("Schema encoding:   %s\n", join(encodings).c_str());
  std::printf("Duration:          %.9fs\n", static_cast<double>(end - start) / 1e9);
  std::printf("Start:             %s\n", when(start).c_str());
  std::printf("End:               %s\n", when(end).c_str());
  std::printf("Messages:          %zu\n", r.messages.size());
  {
    // The busiest second of log time (two pointers over the sorted times).
    std::vector<uint64_t> t;
    t.reserve(r.messages.size());
    for (const auto& m : r.messages) t.push_back(m.log_time);
    std::sort(t.begin(), t.end());
    size_t busiest = 0;
    for (size_t i = 0, j = 0; j < t.size(); ++j) {
      while (t[j] - t[i] >= 1000000000ULL) ++i;
      busiest = std::max(busiest, j - i + 1);
    }
    const double mean = end > start ? static_cast<double>(r.messages.size()) * 1e9 / static_cast<double>(end - start) : 0;
    std::printf("Rate:              %.1f msg/s mean, %zu msg/s in the busiest second\n", mean, busiest);
  }
  uint64_t gaps = 0;
  for (const auto& [id, set] : seqs) gaps += *set.rbegin() - *set.begin() + 1 - set.size();
  std::printf("Seq gaps:          %llu (omni_msgs samples missing between the first and last recorded of a topic)\n",
              static_cast<unsigned long long>(gaps));
  const char* label = "Topic information: ";
  for (const auto& [id, ch] : r.channels) {
    const auto s = r.schemas.find(ch.schema_id);
    const auto& st = stats[id];
    char freq[32] = "n/a";
    if (st.count > 1 && st.last > st.first)
      std::snprintf(freq, sizeof freq, "%.3f Hz", static_cast<double>(st.count - 1) * 1e9 / static_cast<double>(st.last - st.first));
    std::printf("%sTopic: %s | Type: %s | Count: %llu | Frequency: %s | Serialization Format: %s | QoS: %s\n", label,
                ch.topic.c_str(), s == r.schemas.end() ? "?" : s->second.name.c_str(),
                static_cast<unsigned long long>(st.count), freq, ch.message_encoding.c_str(),
                qos_summary(ch.metadata).c_str());
    label = "                   ";
  }
  return kExitOk;
}

int reindex(const std::string& path) {
  try {
    const std::string out = bringup::mcap::reindex(path);
    if (out.empty()) {
      std::fprintf(stderr, "omni bag reindex: %s is complete already; nothing to do\n", path.c_str());
    } else {
      std::fprintf(stderr, "omni bag reindex: %s -> %s (%llu messages)\n", path.c_str(), out.c_str(),
                   static_cast<unsigned long long>(bringup::mcap::read(out).messages.size()));
    }
    return kExitOk;
  } catch (const bringup::mcap::McapError& e) {
    std::fprintf(stderr, "omni bag reindex: %s\n", e.what());
    return kExitUsage;
  }
}

Run define(Options& o) {
  auto file = std::make_shared<std::string>();
  o.description("What a recording holds (info) and the repair of a crashed one (reindex).");
  Options info_cmd = o.subcommand("info", "what FILE.mcap holds, as `ros2 bag info` prints it");
  info_cmd.description(
      "The file's size, storage, compression and schema encoding, its duration, start and end (log time), "
      "message count, seq gaps (omni_msgs samples missing between the first and last recorded of a topic), and "
      "per topic its type, message count, frequency and the QoS its publishers offered. A file without its "
      "summary (a recorder that crashed) is reported as recoverable, with the messages it still holds.");
  info_cmd.positional("FILE.mcap", *file, "the recording");
  Options reindex_cmd = o.subcommand("reindex", "rewrite a crashed recording into a complete FILE.mcap");
  reindex_cmd.description(
      "Rewrites FILE.mcap.active, or a FILE.mcap missing its summary, into a complete FILE.mcap with summary and "
      "indexes that seeking readers open; the .active file is removed once FILE.mcap is in place. A complete "
      "file is left as it is.");
  reindex_cmd.positional("FILE.mcap", *file, "the recording (FILE.mcap or FILE.mcap.active)");
  o.require_subcommand();
  return [info_cmd, file] { return info_cmd.chosen() ? info(*file) : reindex(*file); };
}

const Register reg("bag", "what a recording holds (info) and the repair of a crashed one (reindex)", define);

}  // namespace
}  // namespace omni::cli
