// Nothing on the control path allocates per message hop after activation (issue "Scale").
//
// Each test starts alloc_hop_peer processes (alloc_hop_peer.cpp) that count every heap
// allocation of their process (malloc, calloc, realloc, the aligned allocators and
// operator new, on every thread) with its backtrace, over a window of 2000 WheelCommand
// samples at 1 kHz after a warm-up:
//   * between processes with the realtime profile (config/fastdds_realtime.xml), for the
//     control-path QoS and for the realtime QoS (deadline, 100 ms liveliness): the
//     receiving process (Fast DDS's receive and event threads, our listener, the
//     executor, the callback) allocates nothing for the hop; the publishing process
//     allocates only inside Fast DDS 2.9's StatefulWriter, exactly 10 times per
//     DataWriter::write() (two for_matched_readers() calls, each copying a std::function
//     too large for its small-object buffer through three levels: see docs/performance.md), plus
//     10 per ACKNACK (or liveliness assertion) it handles, on Fast DDS's threads. Every
//     allocation outside that one attributed site fails the test;
//   * BEST_EFFORT (sensor_qos(), a StatelessWriter) between processes: nothing in publish();
//   * intra-process (two components in one container): nothing at all.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../support/child.hpp"
#include "../support/domain.hpp"

using namespace std::chrono_literals;

namespace {

constexpr int kWarmup = 300;   // with PREALLOCATED histories the steady state starts at once
constexpr int kWindow = 2000;  // samples counted (2 s at 1 kHz)
// Fast DDS 2.9.1, StatefulWriter: allocations per DataWriter::write() to a matched
// remote reader (unsent_change_added_to_history + check_acked_status, 5 each).
constexpr long kStatefulWriterAllocationsPerWrite = 10;

struct Site {
  long count = 0;
  bool in_publish = false;
  std::vector<std::string> frames;
};
struct Report {
  bool found = false;
  long messages = 0, total = 0, scoped = 0, recorded = 0;
  std::vector<Site> sites;
};

Report parse(const std::string& out) {
  Report r;
  std::istringstream in(out);
  std::string line;
  const std::regex head(R"(alloc-report side=\w+ messages=(\d+) total=(\d+) scoped=(\d+) recorded=(\d+))");
  const std::regex site(R"(alloc-site count=(\d+) scope=([01]))");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, head)) {
      r.found = true;
      r.messages = std::stol(m[1]);
      r.total = std::stol(m[2]);
      r.scoped = std::stol(m[3]);
      r.recorded = std::stol(m[4]);
    } else if (std::regex_match(line, m, site)) {
      r.sites.push_back(Site{std::stol(m[1]), m[2] == "1", {}});
    } else if (line.rfind("  at ", 0) == 0 && !r.sites.empty()) {
      r.sites.back().frames.push_back(line.substr(5));
    }
  }
  return r;
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// The one allocation Fast DDS 2.9.1 makes that no setting removes: StatefulWriter's
// for_matched_readers(vector..., std::function<bool(ReaderProxy*)> fun) takes the
// std::function by value and passes it on by value (1-, 2- and 3-vector overloads), and
// the lambdas StatefulWriter::unsent_change_added_to_history, check_acked_status and
// process_acknack hand it capture 32 bytes (more than libstdc++'s 16-byte local buffer):
// one allocation to build it in the caller (the innermost frame is the caller), one per
// copy (std::function's manager clones the closure: an unnamed frame in libfastrtps, then
// for_matched_readers).
bool stateful_writer_std_function(const Site& s) {
  if (s.frames.empty()) return false;
  const char* callers[] = {"eprosima::fastrtps::rtps::StatefulWriter::unsent_change_added_to_history(",
                           "eprosima::fastrtps::rtps::StatefulWriter::check_acked_status(",
                           "eprosima::fastrtps::rtps::StatefulWriter::process_acknack("};
  for (const char* c : callers)
    if (starts_with(s.frames[0], c)) return true;
  return s.frames.size() > 1 && starts_with(s.frames[0], "?? [libfastrtps") &&
         starts_with(s.frames[1], "eprosima::fastrtps::rtps::for_matched_readers(");
}

std::string describe(const Site& s) {
  std::string out = std::to_string(s.count) + (s.in_publish ? " inside publish()" : " outside publish()") + ":";
  for (size_t i = 0; i < s.frames.size() && i < 8; ++i) out += "\n      " + s.frames[i].substr(0, 200);
  return out;
}

struct Split {
  long attributed = 0, attributed_in_publish = 0, other = 0;
};
// Every site is either the attributed one or a failure (printed with its frames).
Split check_sites(const Report& r, const std::string& who) {
  Split s;
  for (const Site& site : r.sites) {
    if (stateful_writer_std_function(site)) {
      s.attributed += site.count;
      if (site.in_publish) s.attributed_in_publish += site.count;
    } else {
      s.other += site.count;
      ADD_FAILURE() << who << ": allocation outside Fast DDS's StatefulWriter::for_matched_readers std::function: "
                    << describe(site);
    }
  }
  return s;
}

std::string peer_command(const std::string& profile, const std::string& mode, const std::string& topic, int domain,
                         const std::string& qos) {
  return "OMNI_FASTDDS_PROFILE=" + std::string(OMNI_SOURCE_DIR) + "/config/" + profile + " " + OMNI_ALLOC_HOP_PEER +
         " " + mode + " " + topic + " " + std::to_string(domain) + " " + std::to_string(kWarmup) + " " +
         std::to_string(kWindow) + " " + qos;
}

std::string out_file(const std::string& name) {
  return "/tmp/omni_alloc_hop_" + std::to_string(::getpid()) + "_" + name + ".txt";
}

struct Case {
  const char* qos;
  long per_write;  // allocations inside publish() per sample
};
class InterProcess : public ::testing::TestWithParam<Case> {};

TEST_P(InterProcess, RealtimeProfileHopAllocatesOnlyInsideFastDdsStatefulWriter) {
  const std::string qos = GetParam().qos;
  const long per_write = GetParam().per_write;
  const int domain = omni::test::claim_domain();
  const std::string topic = "rt/omni_alloc_" + std::to_string(::getpid()) + "_" + qos + "/wheel_command";
  const std::string sub_out = out_file("sub_" + qos), pub_out = out_file("pub_" + qos);
  Report sub_report, pub_report;
  {
    omni::test::Child sub(peer_command("fastdds_realtime.xml", "sub", topic, domain, qos), sub_out);
    omni::test::Child pub(peer_command("fastdds_realtime.xml", "pub", topic, domain, qos), pub_out);
    const int pub_rc = pub.wait(30s), sub_rc = sub.wait(30s);
    ASSERT_EQ(pub_rc, 0) << pub.output();
    ASSERT_EQ(sub_rc, 0) << sub.output();
    sub_report = parse(sub.output());
    pub_report = parse(pub.output());
  }
  std::remove(sub_out.c_str());
  std::remove(pub_out.c_str());
  ASSERT_TRUE(sub_report.found && pub_report.found);
  if (per_write == 0) {
    // BEST_EFFORT may lose samples on a loaded machine: the window counts those that arrived.
    ASSERT_LE(sub_report.messages, kWindow);
    ASSERT_GE(sub_report.messages, kWindow / 2) << "most of the window's samples arrive";
  } else {
    ASSERT_EQ(sub_report.messages, kWindow);
  }
  ASSERT_EQ(pub_report.messages, kWindow);
  ASSERT_EQ(sub_report.recorded, sub_report.total) << "backtrace buffer full";
  ASSERT_EQ(pub_report.recorded, pub_report.total) << "backtrace buffer full";

  // Receiving side: nothing for the hop. (A builtin discovery/liveliness writer of the
  // participant may handle an ACKNACK in the window: attributed like the writer's.)
  const Split sub_split = check_sites(sub_report, "receiving process");
  EXPECT_EQ(sub_split.other, 0);

  // Publishing side, inside publish(): exactly the StatefulWriter's 10 per write
  // (RELIABLE); none with BEST_EFFORT (a StatelessWriter).
  const Split pub_split = check_sites(pub_report, "publishing process");
  EXPECT_EQ(pub_split.other, 0);
  EXPECT_EQ(pub_report.scoped, per_write * kWindow);
  EXPECT_EQ(pub_split.attributed_in_publish, pub_report.scoped);
  // Outside publish(): the same site on Fast DDS's receive thread (each ACKNACK: 10) and,
  // with the realtime QoS, its event thread (each automatic liveliness assertion, every
  // 25 ms: 10). Bounded by time, not by messages: at most one event per 5 ms on average.
  const long outside = pub_report.total - pub_report.scoped;
  EXPECT_LE(outside, kStatefulWriterAllocationsPerWrite * kWindow / 5);

  std::cout << "[hop allocations, " << qos << " QoS, fastdds_realtime.xml, " << kWindow << " samples]\n"
            << "  receiving process (all threads, " << sub_report.messages << " samples): " << sub_report.total << " (attributed to StatefulWriter: "
            << sub_split.attributed << ")\n"
            << "  publishing process, inside publish(): " << pub_report.scoped << " = "
            << static_cast<double>(pub_report.scoped) / kWindow << " per sample, all in Fast DDS's StatefulWriter\n"
            << "  publishing process, other threads: " << outside << " (ACKNACKs, liveliness), all in StatefulWriter\n";
}

// control_path_qos() and realtime_qos() are RELIABLE (StatefulWriter); sensor_qos() is
// BEST_EFFORT (StatelessWriter): the same hop without the StatefulWriter allocates nothing.
INSTANTIATE_TEST_SUITE_P(HopAllocation, InterProcess,
                         ::testing::Values(Case{"control", kStatefulWriterAllocationsPerWrite},
                                           Case{"realtime", kStatefulWriterAllocationsPerWrite}, Case{"sensor", 0}));

TEST(HopAllocation, IntraProcessHopAllocatesNothing) {
  const int domain = omni::test::claim_domain();
  const std::string topic = "rt/omni_alloc_" + std::to_string(::getpid()) + "_intra/wheel_command";
  const std::string out = out_file("intra");
  Report r;
  {
    // The realtime profile: its preallocated histories size our queues in full too.
    omni::test::Child intra(peer_command("fastdds_realtime.xml", "intra", topic, domain, "control"), out);
    ASSERT_EQ(intra.wait(30s), 0) << intra.output();
    r = parse(intra.output());
  }
  std::remove(out.c_str());
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.messages, kWindow);
  EXPECT_EQ(r.scoped, 0) << "inside publish()";
  EXPECT_EQ(r.total, 0) << "whole process (publisher thread, executor, callback)";
  for (const Site& s : r.sites) ADD_FAILURE() << "intra-process hop allocation: " << describe(s);
}

// The counter's premise: what the peer counts is every allocation, on every thread, with
// stacks that name the caller (a broken counter would make every test above pass).
TEST(HopAllocation, CounterSeesEveryAllocatorAndThread) {
  const std::string out = out_file("selftest");
  Report r;
  {
    omni::test::Child self(std::string(OMNI_ALLOC_HOP_PEER) + " selftest", out);
    ASSERT_EQ(self.wait(30s), 0) << self.output();
    r = parse(self.output());
  }
  std::remove(out.c_str());
  ASSERT_TRUE(r.found);
  // malloc, calloc, realloc, operator new, the other thread's operator new (std::thread
  // allocates its own state too: at least 5).
  EXPECT_GE(r.total, 5);
  EXPECT_EQ(r.scoped, 1);  // the new inside the Scope
  EXPECT_EQ(r.recorded, r.total);
  bool named_caller = false, other_thread = false;
  for (const Site& s : r.sites) {
    if (!s.frames.empty() && starts_with(s.frames[0], "omni_selftest_allocate")) named_caller = true;
    if (!s.frames.empty() && starts_with(s.frames[0], "omni_selftest_thread_allocate")) other_thread = true;
  }
  EXPECT_TRUE(named_caller) << "the innermost frame is the allocating function";
  EXPECT_TRUE(other_thread) << "allocations on another thread are counted";
}

}  // namespace
