// omni_bench_discovery: how long raw Fast DDS takes to match endpoints between processes
// that start together, without any of this project's code on the path: the floor under the
// start-up of a graph across processes (docs/performance.md, the lockstep scenario).
//
//   omni_bench_discovery [--processes 4] [--runs 8] [--profile FILE]... [--barrier]
//
// Each run forks N processes at once. Process i creates a participant (the profile file's
// default participant), one RELIABLE writer on topic i and one RELIABLE reader on topic
// i-1 (a ring, omni_msgs/msg/Reference), and polls both endpoints' matched status every
// 0.2 ms. Every process stays up for 1.5 s, so that a late peer still finds the others. Per
// run the table gives, in ms since the fork: the last participant created, the first and
// the last endpoint matched, and "lag", the last match less the median match of that run.
// Several --profile options run the runs of each profile in turn, and print one table.
// --barrier: each process creates its endpoints only once it has discovered the N-1 other
// participants and every process has (a pipe barrier through the parent), as `omni launch`
// does (components/core/src/launch_barrier.cpp); "last participant created" is then the
// time its endpoints were created.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "omni_msgs/msg/ReferencePubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Counts the other participants this one has discovered (--barrier).
class PeerCounter : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status == eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) ++peers;
  }
  std::atomic<int> peers{0};
};

// --barrier: once this participant has discovered the n-1 others, one byte on `ready`; then
// wait until the parent closes `go` (when every process has written its byte).
struct Barrier {
  int ready = -1, go = -1;
};

// One process of the ring: writes "created writer_matched reader_matched" (ms) to `out`.
int ring_member(int index, int n, int domain, const std::string& profile, Clock::time_point t0, int out,
                Barrier barrier) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  f->load_profiles();
  if (f->load_XML_profiles_file(profile) != ReturnCode_t::RETCODE_OK) return 2;
  f->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
  fdds::DomainParticipantQos pq;
  f->get_default_participant_qos(pq);
  PeerCounter counter;
  fdds::DomainParticipant* p = f->create_participant(domain, pq, barrier.ready >= 0 ? &counter : nullptr,
                                                     fdds::StatusMask::none());
  if (p == nullptr) return 3;
  fdds::TypeSupport type(new omni_msgs::msg::ReferencePubSubType());
  type->auto_fill_type_object(false);  // as the middleware registers its types
  type->auto_fill_type_information(false);
  type.register_type(p);
  fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::Topic* tw = p->create_topic("omni_bench_ring_" + std::to_string(index), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* tr =
      p->create_topic("omni_bench_ring_" + std::to_string((index + n - 1) % n), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::DataWriterQos wq = pub->get_default_datawriter_qos();
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  fdds::DataReaderQos rq = sub->get_default_datareader_qos();
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  if (barrier.ready >= 0) {
    while (counter.peers.load() < n - 1 && ms_since(t0) < 1000) std::this_thread::sleep_for(std::chrono::microseconds(100));
    if (::write(barrier.ready, "r", 1) != 1) return 6;
    char c;
    while (::read(barrier.go, &c, 1) > 0) {
    }
  }
  fdds::DataWriter* w = pub->create_datawriter(tw, wq);
  fdds::DataReader* r = sub->create_datareader(tr, rq);
  if (w == nullptr || r == nullptr) return 4;
  const double created = ms_since(t0);
  double wm = -1, rm = -1;
  while (ms_since(t0) < 1500) {
    if (wm < 0) {
      fdds::PublicationMatchedStatus s;
      w->get_publication_matched_status(s);
      if (s.current_count > 0) wm = ms_since(t0);
    }
    if (rm < 0) {
      fdds::SubscriptionMatchedStatus s;
      r->get_subscription_matched_status(s);
      if (s.current_count > 0) rm = ms_since(t0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  char line[128];
  const int len = std::snprintf(line, sizeof line, "%.3f %.3f %.3f\n", created, wm, rm);
  if (::write(out, line, static_cast<size_t>(len)) != len) return 5;
  p->delete_contained_entities();
  f->delete_participant(p);
  return 0;
}

struct Run {
  double last_created = 0, first_match = 0, last_match = 0, lag = 0;
  int unmatched = 0;
  bool ok = true;
};

Run one_run(int n, int domain, const std::string& profile, bool use_barrier) {
  int fds[2], ready[2] = {-1, -1}, go[2] = {-1, -1};
  if (::pipe(fds) != 0) return Run{0, 0, 0, 0, 0, false};
  if (use_barrier && (::pipe(ready) != 0 || ::pipe(go) != 0)) return Run{0, 0, 0, 0, 0, false};
  std::fflush(nullptr);
  const auto t0 = Clock::now();
  std::vector<pid_t> kids;
  for (int i = 0; i < n; ++i) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      if (use_barrier) {
        ::close(ready[0]);
        ::close(go[1]);
      }
      ::_exit(ring_member(i, n, domain, profile, t0, fds[1], Barrier{ready[1], go[0]}));
    }
    kids.push_back(pid);
  }
  ::close(fds[1]);
  if (use_barrier) {
    ::close(ready[1]);
    ::close(go[0]);
    char c;
    for (int got = 0; got < n && ::read(ready[0], &c, 1) == 1;) ++got;
    ::close(go[1]);  // every process goes on
    ::close(ready[0]);
  }
  Run run;
  for (pid_t k : kids) {
    int status = 0;
    ::waitpid(k, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) run.ok = false;
  }
  std::string text;
  char buf[512];
  for (ssize_t got; (got = ::read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(got));
  ::close(fds[0]);
  std::vector<double> matches;
  size_t lines = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t end = text.find('\n', pos);
    double c = 0, w = 0, r = 0;
    if (std::sscanf(text.c_str() + pos, "%lf %lf %lf", &c, &w, &r) == 3) {
      ++lines;
      run.last_created = std::max(run.last_created, c);
      for (double m : {w, r}) {
        if (m < 0) ++run.unmatched;
        else matches.push_back(m);
      }
    }
    pos = end == std::string::npos ? text.size() : end + 1;
  }
  if (lines != static_cast<size_t>(n) || matches.empty()) run.ok = false;
  if (!matches.empty()) {
    std::sort(matches.begin(), matches.end());
    run.first_match = matches.front();
    run.last_match = matches.back();
    run.lag = matches.back() - matches[matches.size() / 2];
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 4, runs = 8;
  bool barrier = false;
  std::vector<std::string> profiles;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--processes" && has_value) n = std::atoi(argv[++i]);
    else if (a == "--runs" && has_value) runs = std::atoi(argv[++i]);
    else if (a == "--profile" && has_value) profiles.emplace_back(argv[++i]);
    else if (a == "--barrier") barrier = true;
    else {
      std::fprintf(stderr, "usage: omni_bench_discovery [--processes 2..32] [--runs 1..1000] [--profile FILE]... [--barrier]\n");
      return 2;
    }
  }
  if (n < 2 || n > 32 || runs < 1 || runs > 1000) {
    std::fprintf(stderr, "omni_bench_discovery: --processes must be in [2, 32] and --runs in [1, 1000]\n");
    return 2;
  }
  if (profiles.empty()) profiles.push_back(OMNI_SOURCE_DIR "/config/fastdds_loopback.xml");
  std::printf("Raw Fast DDS discovery, %d processes forked together, a ring of one writer and one reader each "
              "(ms since the fork)\n\n", n);
  std::printf("| profile | run | last participant created | first match | last match | lag (last - median) | unmatched |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  int failed = 0;
  for (const auto& profile : profiles) {
    const std::string name = profile.substr(profile.find_last_of('/') + 1);
    std::vector<double> lags;
    for (int k = 0; k < runs; ++k) {
      // A domain of its own per run: a run's processes never see the previous run's.
      const Run r = one_run(n, 100 + (static_cast<int>(::getpid()) + k) % 100, profile, barrier);
      if (!r.ok) ++failed;
      lags.push_back(r.lag);
      std::printf("| %s | %d | %.1f | %.1f | %.1f | %.1f | %d%s |\n", name.c_str(), k + 1, r.last_created, r.first_match,
                  r.last_match, r.lag, r.unmatched, r.ok ? "" : " (a process failed)");
      std::fflush(stdout);
    }
    std::sort(lags.begin(), lags.end());
    const auto late = std::count_if(lags.begin(), lags.end(), [](double l) { return l > 30.0; });
    std::printf("| %s | median lag %.1f ms; runs with a link over 30 ms late: %ld of %d | | | | | |\n", name.c_str(),
                lags[lags.size() / 2], static_cast<long>(late), runs);
  }
  return failed == 0 ? 0 : 1;
}
