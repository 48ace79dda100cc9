// omni_bench_latency: one-way hop latency of the middleware next to raw Fast DDS
// with the same message (omni_msgs/msg/Reference, 96 bytes), and the wall time of
// the 60 s lockstep paper scenario in a container, across four processes and in
// the direct runner. Prints one table with ratios.
//
//   omni_bench_latency [--hops N] [--rounds K] [--only CASES] [--reps R] [--omni PATH] [--skip-scenario]
//
// The pinger runs on CPU 0 and the ponger on CPU 1 (OMNI_BENCH_NO_PIN=1: wherever the
// scheduler puts them). --rounds K runs the whole list of cases K times, round-robin, and reports per case the
// median over the rounds of its p50 and p99, and per comparison the median over the
// rounds of the difference within a round: on a VM whose hop latency drifts by 10-20 us
// over minutes, cases measured seconds apart compare better than one pass of each.
//
// Every measurement runs in fresh processes: this executable re-executes itself
// as `--case NAME` (the pinger) which starts `--echo ...` (the ponger) for the
// cases between processes. A Fast DDS profile is loaded once per process, so
// each case gets exactly the profile it names:
//   datasharing  config/fastdds_datasharing.xml  (data sharing + SHM + UDP)
//   shm          config/fastdds_loopback.xml     (SHM transport, data sharing off)
//   udp          config/fastdds_udp_loopback.xml (UDP on 127.0.0.1 only)
// Layer "omnisec" is ours under DDS Security (PKI-DH, Access-Permissions, AES-GCM):
// the orchestrator makes a keystore with `omni security` (enclave /bench/node, every
// rt/omni_bench_* topic) and hands it to the cases in OMNI_BENCH_KEYSTORE.
//
// Hop latency:
//   * inside a container (our intra-process path) and Fast DDS's own
//     intra-process path (writer and reader in one participant): one-way, both
//     ends in one process, steady_clock at publish and in the receiving callback;
//   * between processes: ping-pong, round trip / 2, measured at the pinger.
// "Our layer" is Publisher::publish -> the subscription callback on the executor
// thread (what a component sees); "raw" is DataWriter::write -> the reader's
// on_data_available + take (Fast DDS's fastest delivery to user code: the user code
// runs on Fast DDS's receive thread); "raw WaitSet" is DataWriter::write -> take in
// an application thread blocked in a WaitSet on the reader's StatusCondition
// (data_available), the way a single-threaded executor (ours, rclcpp's over
// rmw_fastrtps) gets its samples: the receive thread wakes that thread. All three
// use the middleware's control-path QoS (RELIABLE, KEEP_LAST 1000, synchronous).
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "child_process.hpp"
#include "omni/core/transport.hpp"
#include "omni_msgs/msg/ReferencePubSubTypes.h"

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using omni_msgs::msg::Reference;
namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::string g_self;  // this executable

std::string profile_path(const std::string& name) {
  const std::string dir = OMNI_SOURCE_DIR "/config/";
  if (name == "datasharing") return dir + "fastdds_datasharing.xml";
  if (name == "shm") return dir + "fastdds_loopback.xml";
  if (name == "udp") return dir + "fastdds_udp_loopback.xml";
  throw std::invalid_argument("unknown profile " + name);
}

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

Reference make_msg(uint64_t seq) {
  Reference m;
  m.seq(seq);
  m.t(static_cast<double>(seq) * 0.0025);
  m.q({1.0, 2.0, 3.0});
  return m;
}

struct Stats {
  double p50_us = 0, p99_us = 0;
  size_t n = 0;
};
Stats stats_of(std::vector<int64_t> ns) {
  Stats s;
  if (ns.empty()) return s;
  std::sort(ns.begin(), ns.end());
  s.n = ns.size();
  s.p50_us = static_cast<double>(ns[ns.size() / 2]) / 1000.0;
  s.p99_us = static_cast<double>(ns[std::min(ns.size() - 1, ns.size() * 99 / 100)]) / 1000.0;
  return s;
}
void print_result(const std::string& name, const Stats& s) {
  std::printf("result %s %.3f %.3f %zu\n", name.c_str(), s.p50_us, s.p99_us, s.n);
  std::fflush(stdout);
}

// --- raw Fast DDS --------------------------------------------------------------

void load_profile(const std::string& file) {
  auto* f = fdds::DomainParticipantFactory::get_instance();
  // As omni::core does (Fast DDS 2.9 does not refresh its cached default participant QoS).
  f->load_profiles();
  if (f->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) throw std::runtime_error("cannot load " + file);
  f->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
}

// The middleware's control-path QoS (components/core/src/transport.cpp make_writer_qos/make_reader_qos).
eprosima::fastrtps::Duration_t ms(int32_t v) { return eprosima::fastrtps::Duration_t(v / 1000, static_cast<uint32_t>(v % 1000) * 1000000u); }
fdds::DataWriterQos writer_qos(fdds::Publisher* p) {
  fdds::DataWriterQos w = p->get_default_datawriter_qos();
  w.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  w.history().depth = 1000;
  w.resource_limits().max_instances = 1;
  w.resource_limits().max_samples_per_instance = 1000;
  w.resource_limits().max_samples = 1000;
  w.resource_limits().allocated_samples = 16;
  w.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  w.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  w.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  w.reliable_writer_qos().times.heartbeatPeriod = ms(50);
  w.reliable_writer_qos().times.nackResponseDelay = ms(0);
  w.reliable_writer_qos().times.nackSupressionDuration = ms(5);
  w.reliable_writer_qos().times.initialHeartbeatDelay = ms(0);
  return w;
}
fdds::DataReaderQos reader_qos(fdds::Subscriber* s) {
  fdds::DataReaderQos r = s->get_default_datareader_qos();
  r.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = 1000;
  r.resource_limits().max_instances = 1;
  r.resource_limits().max_samples_per_instance = 1000;
  r.resource_limits().max_samples = 1000;
  r.resource_limits().allocated_samples = 16;
  r.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  r.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  r.reliable_reader_qos().times.heartbeatResponseDelay = ms(0);
  r.reliable_reader_qos().times.initialAcknackDelay = ms(0);
  return r;
}

class RawListener : public fdds::DataReaderListener {
 public:
  std::function<void(const Reference&)> on_sample;
  void on_data_available(fdds::DataReader* reader) override {
    Reference msg;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_sample(msg);
    }
  }
};

// One participant with a writer on `out` and a reader on `in`.
struct RawNode {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::Topic* t_out = nullptr;
  fdds::Topic* t_in = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
  RawListener listener;

  // waitset: no listener; the application thread waits in `waitset` for data_available.
  fdds::WaitSet waitset;
  RawNode(int domain, const std::string& out, const std::string& in, std::function<void(const Reference&)> cb,
          bool use_waitset = false) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pq;
    f->get_default_participant_qos(pq);
    participant = f->create_participant(domain, pq);
    if (!participant) throw std::runtime_error("raw: no participant");
    fdds::TypeSupport type(new omni_msgs::msg::ReferencePubSubType());
    type.register_type(participant);
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    t_out = participant->create_topic(out, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    t_in = out == in ? t_out : participant->create_topic(in, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    listener.on_sample = std::move(cb);
    reader = use_waitset ? sub->create_datareader(t_in, reader_qos(sub), nullptr, fdds::StatusMask::none())
                         : sub->create_datareader(t_in, reader_qos(sub), &listener, fdds::StatusMask::data_available());
    writer = pub->create_datawriter(t_out, writer_qos(pub));
    if (!reader || !writer) throw std::runtime_error("raw: no endpoints");
    if (use_waitset) {
      reader->get_statuscondition().set_enabled_statuses(fdds::StatusMask::data_available());
      waitset.attach_condition(reader->get_statuscondition());
    }
  }
  // WaitSet mode: blocks until data is available (or `timeout`), then takes every
  // sample on this thread. False on timeout.
  bool wait_and_take(std::chrono::milliseconds timeout) {
    fdds::ConditionSeq active;
    const auto secs = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(secs.count()),
                                           static_cast<uint32_t>((timeout - secs).count() * 1000000));
    if (waitset.wait(active, d) != ReturnCode_t::RETCODE_OK) return false;
    Reference msg;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) listener.on_sample(msg);
    }
    return true;
  }
  ~RawNode() {
    waitset.detach_condition(reader->get_statuscondition());
    reader->set_listener(nullptr);
    sub->delete_datareader(reader);
    pub->delete_datawriter(writer);
    participant->delete_topic(t_out);
    if (t_in != t_out) participant->delete_topic(t_in);
    participant->delete_subscriber(sub);
    participant->delete_publisher(pub);
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  bool wait_matched(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      fdds::PublicationMatchedStatus ps;
      fdds::SubscriptionMatchedStatus ss;
      writer->get_publication_matched_status(ps);
      reader->get_subscription_matched_status(ss);
      if (ps.current_count > 0 && ss.current_count > 0) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
};

// --- cases ---------------------------------------------------------------------

omni::core::ContextOptions omni_options(const std::string& name, int domain, const std::string& profile,
                                        bool secure = false, bool dispatch_on_receive = false) {
  omni::core::ContextOptions o;
  o.domain_id = domain;
  o.participant_name = name;
  o.profile_file = profile;
  o.dispatch_on_receive = dispatch_on_receive ? 1 : 0;
  if (secure) {
    const char* ks = std::getenv("OMNI_BENCH_KEYSTORE");
    if (ks == nullptr) throw std::runtime_error("omnisec cases need OMNI_BENCH_KEYSTORE (set by the orchestrator)");
    o.security_keystore = ks;
    o.security_enclave = "/bench/node";
  }
  return o;
}

// Inside one container: component A publishes, component B's callback runs on
// the same executor thread and publishes back, like the lockstep graph.
Stats case_omni_intra(int hops) {
  omni::core::Context ctx(omni_options("bench_intra", 0, profile_path("shm")));
  const std::string topic = "rt/omni_bench_" + std::to_string(::getpid());
  std::vector<int64_t> lat;
  lat.reserve(static_cast<size_t>(hops));
  int64_t t_send = 0;
  std::shared_ptr<omni::core::Publisher<Reference>> ping, pong;
  int remaining = hops + 1000;  // 1000 warm-up hops
  auto on_ping = ctx.create_subscription<Reference>(topic + "/ping", [&](const Reference& m, const omni::core::MessageInfo&) {
    const int64_t t = now_ns();
    if (remaining <= hops) lat.push_back(t - t_send);
    if (--remaining <= 0) return;
    t_send = now_ns();
    pong->publish(m);
  });
  auto on_pong = ctx.create_subscription<Reference>(topic + "/pong", [&](const Reference& m, const omni::core::MessageInfo&) {
    const int64_t t = now_ns();
    if (remaining <= hops) lat.push_back(t - t_send);
    if (--remaining <= 0) return;
    t_send = now_ns();
    ping->publish(m);
  });
  ping = ctx.create_publisher<Reference>(topic + "/ping");
  pong = ctx.create_publisher<Reference>(topic + "/pong");
  t_send = now_ns();
  ping->publish(make_msg(0));
  while (remaining > 0 && ctx.spin_once(1s)) {
  }
  return stats_of(lat);
}

// Fast DDS's own intra-process path: writer and reader in one participant.
Stats case_raw_intra(int hops) {
  load_profile(profile_path("shm"));
  const std::string topic = "rt/omni_bench_raw_" + std::to_string(::getpid());
  std::atomic<int64_t> t_recv{0};
  RawNode node(0, topic, topic, [&](const Reference&) { t_recv.store(now_ns(), std::memory_order_release); });
  if (!node.wait_matched(5s)) throw std::runtime_error("raw intra: no match");
  std::vector<int64_t> lat;
  for (int i = 0; i < hops + 1000; ++i) {
    Reference m = make_msg(static_cast<uint64_t>(i));
    t_recv.store(0);
    const int64_t t0 = now_ns();
    node.writer->write(&m);
    while (t_recv.load(std::memory_order_acquire) == 0) {
    }
    if (i >= 1000) lat.push_back(t_recv.load() - t0);
  }
  return stats_of(lat);
}

// Between processes: this process pings, an --echo child pongs.
Stats case_remote(const std::string& layer, const std::string& profile, int round_trips) {
  const int domain = 10 + static_cast<int>(::getpid() % 200);
  const std::string prefix = "rt/omni_bench_" + std::to_string(::getpid());
  omni::test::ChildProcess echo({g_self, "--echo", layer, profile, std::to_string(domain), prefix});
  std::vector<int64_t> lat;
  const int warmup = 500;
  if (layer == "omni" || layer == "omnisec" || layer == "omnirx") {
    const bool rx = layer == "omnirx";
    omni::core::Context ctx(omni_options("bench_ping", domain, profile_path(profile), layer == "omnisec", rx));
    std::atomic<uint64_t> got{UINT64_MAX};
    int64_t t_recv = 0;
    auto sub = ctx.create_subscription<Reference>(prefix + "/pong", [&](const Reference& m, const omni::core::MessageInfo&) {
      t_recv = now_ns();
      got = m.seq();
    });
    auto pub = ctx.create_publisher<Reference>(prefix + "/ping");
    if (echo.read_line(10s) != std::optional<std::string>("ready")) throw std::runtime_error("echo not ready");
    if (!pub->wait_for_subscriptions(1, 10s) || !sub->wait_for_publishers(1, 10s)) throw std::runtime_error("no match");
    // Dispatch on receive: spin() on a thread of its own, the pong's callback runs on the
    // receive thread, and this thread waits for it as the raw listener case does.
    std::thread spinner;
    if (rx) spinner = std::thread([&] { ctx.spin(); });
    for (int i = 0; i < round_trips + warmup; ++i) {
      const int64_t t0 = now_ns();
      pub->publish(make_msg(static_cast<uint64_t>(i)));
      const auto deadline = Clock::now() + 2s;
      while (got.load() != static_cast<uint64_t>(i) && Clock::now() < deadline) {
        if (rx) std::this_thread::yield();
        else ctx.spin_once(100ms);
      }
      if (got.load() != static_cast<uint64_t>(i)) throw std::runtime_error("omni: pong lost");
      if (i >= warmup) lat.push_back((t_recv - t0) / 2);
    }
    if (rx) {
      ctx.shutdown();
      spinner.join();
    }
    if (pub->loaned() != pub->published()) throw std::runtime_error("omni: not every ping went through the loan path");
  } else {
    load_profile(profile_path(profile));
    std::atomic<int64_t> t_recv{0};
    std::atomic<uint64_t> got{UINT64_MAX};
    const bool ws = layer == "rawws";
    RawNode node(domain, prefix + "/ping", prefix + "/pong", [&](const Reference& m) {
      t_recv.store(now_ns(), std::memory_order_relaxed);
      got.store(m.seq(), std::memory_order_release);
    }, ws);
    if (echo.read_line(10s) != std::optional<std::string>("ready")) throw std::runtime_error("echo not ready");
    if (!node.wait_matched(10s)) throw std::runtime_error("raw: no match");
    for (int i = 0; i < round_trips + warmup; ++i) {
      Reference m = make_msg(static_cast<uint64_t>(i));
      const int64_t t0 = now_ns();
      node.writer->write(&m);
      const auto deadline = Clock::now() + 2s;
      while (got.load(std::memory_order_acquire) != static_cast<uint64_t>(i) && Clock::now() < deadline) {
        if (ws) node.wait_and_take(100ms);
        else std::this_thread::yield();
      }
      if (got.load() != static_cast<uint64_t>(i)) throw std::runtime_error("raw: pong lost");
      if (i >= warmup) lat.push_back((t_recv.load() - t0) / 2);
    }
  }
  echo.write_line("stop");
  echo.wait_exit(10s);
  return stats_of(lat);
}

int run_echo(const std::string& layer, const std::string& profile, int domain, const std::string& prefix) {
  if (layer == "omni" || layer == "omnisec" || layer == "omnirx") {
    omni::core::Context ctx(omni_options("bench_echo", domain, profile_path(profile), layer == "omnisec",
                                         layer == "omnirx"));
    std::shared_ptr<omni::core::Publisher<Reference>> pong = ctx.create_publisher<Reference>(prefix + "/pong");
    auto sub = ctx.create_subscription<Reference>(prefix + "/ping", [&](const Reference& m, const omni::core::MessageInfo&) {
      pong->publish(m);
    });
    if (!pong->wait_for_subscriptions(1, 10s) || !sub->wait_for_publishers(1, 10s)) return 2;
    std::thread spinner([&] { ctx.spin(); });
    std::printf("ready\n");
    std::fflush(stdout);
    char line[64];
    while (std::fgets(line, sizeof line, stdin) != nullptr && std::strncmp(line, "stop", 4) != 0) {
    }
    ctx.shutdown();
    spinner.join();
    return 0;
  }
  load_profile(profile_path(profile));
  RawNode* self = nullptr;
  const bool ws = layer == "rawws";
  RawNode node(domain, prefix + "/pong", prefix + "/ping", [&](const Reference& m) {
    Reference copy = m;
    self->writer->write(&copy);
  }, ws);
  self = &node;
  if (!node.wait_matched(10s)) return 2;
  std::atomic<bool> stop{false};
  std::thread taker;  // WaitSet mode: the application thread that answers
  if (ws) taker = std::thread([&] {
      while (!stop.load()) node.wait_and_take(100ms);
    });
  std::printf("ready\n");
  std::fflush(stdout);
  char line[64];
  while (std::fgets(line, sizeof line, stdin) != nullptr && std::strncmp(line, "stop", 4) != 0) {
  }
  stop = true;
  if (taker.joinable()) taker.join();
  return 0;
}

// Runs `argv` as a child, returns its wall time (s) or -1 on a non-zero exit.
double timed_run(const std::vector<std::string>& argv, const std::vector<std::string>& env_extra = {}) {
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  for (const auto& e : env_extra) env_store.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    ::execve(args[0], args.data(), envp.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? s : -1.0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? -1 : v[v.size() / 2];
}

// Runs one case in a fresh process of its own, returns its stats.
std::optional<Stats> run_case(const std::string& name, int hops) {
  omni::test::ChildProcess child({g_self, "--case", name, "--hops", std::to_string(hops)});
  for (;;) {
    auto line = child.read_line(120s);
    if (!line) break;
    char n[128];
    Stats s;
    if (std::sscanf(line->c_str(), "result %127s %lf %lf %zu", n, &s.p50_us, &s.p99_us, &s.n) == 4) {
      child.wait_exit(20s);
      return s;
    }
  }
  std::fprintf(stderr, "case %s failed (exit %d)\n", name.c_str(), child.wait_exit(20s).value_or(-999));
  return std::nullopt;
}

std::string fmt(double v, const char* f = "%.2f") {
  if (v < 0) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  g_self = argv[0];
  if (g_self.find('/') == std::string::npos) g_self = "/proc/self/exe";
  char resolved[4096];
  if (ssize_t n = ::readlink("/proc/self/exe", resolved, sizeof resolved - 1); n > 0) g_self.assign(resolved, static_cast<size_t>(n));
  std::vector<std::string> args(argv + 1, argv + argc);
  auto opt = [&](const std::string& name, const std::string& def) {
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == name) return args[i + 1];
    return def;
  };
  auto has = [&](const std::string& name) { return std::find(args.begin(), args.end(), name) != args.end(); };
  const int hops = std::atoi(opt("--hops", "5000").c_str());
  // Pinger on CPU 0, ponger on CPU 1 (the whole process, set before any thread exists),
  // unless OMNI_BENCH_NO_PIN is set or the machine has one CPU. Left to the scheduler, a
  // case ran with both ends on one CPU in some runs and on two in others, and its p50 moved
  // by 20 us between runs; pinned, every case (ours and raw alike) gets the same placement.
  if ((has("--echo") || has("--case")) && std::getenv("OMNI_BENCH_NO_PIN") == nullptr &&
      ::sysconf(_SC_NPROCESSORS_ONLN) >= 2) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(has("--echo") ? 1 : 0, &set);
    if (::sched_setaffinity(0, sizeof set, &set) != 0) std::perror("omni_bench_latency: sched_setaffinity");
  }
  try {
    if (has("--echo")) {
      return run_echo(args.at(1), args.at(2), std::atoi(args.at(3).c_str()), args.at(4));
    }
    if (has("--case")) {
      const std::string c = opt("--case", "");
      Stats s;
      if (c == "omni_intra") s = case_omni_intra(hops);
      else if (c == "raw_intra") s = case_raw_intra(hops);
      else {
        const auto us = c.find('_');
        s = case_remote(c.substr(0, us), c.substr(us + 1), hops);
      }
      print_result(c, s);
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni_bench_latency: %s\n", e.what());
    return 1;
  }

  // --- orchestrator ---
  const std::string omni = opt("--omni", OMNI_CLI);
  // A keystore for the secured cases and scenario runs (made here, never committed).
  const std::string keystore = "/tmp/omni_bench_keystore_" + std::to_string(::getpid());
  {
    const double a = timed_run({omni, "security", "create-keystore", keystore});
    const double b = timed_run({omni, "security", "create-enclave", keystore, "/bench/node", "--publish", "rt/omni_bench_*",
                                "--subscribe", "rt/omni_bench_*"});
    const double c = timed_run({omni, "security", "create-enclave", keystore, "--launch",
                                std::string(OMNI_SOURCE_DIR) + "/bringup/paper_processes.yaml"});
    if (a < 0 || b < 0 || c < 0) std::fprintf(stderr, "cannot create the keystore %s: the secured cases fail\n", keystore.c_str());
    ::setenv("OMNI_BENCH_KEYSTORE", keystore.c_str(), 1);
  }
  struct RemoveAtExit {
    std::string dir;
    ~RemoveAtExit() { timed_run({"/bin/rm", "-rf", dir}); }
  } remove_keystore{keystore};
  std::map<std::string, std::vector<Stats>> rounds_of;  // per case, one Stats per round
  // Cases compared with each other run next to each other, in groups; odd rounds run each
  // group backwards (A B B A over two rounds), so neither side of a comparison always runs
  // first or after the other transports' cases (measured here: moving the dispatch-on-receive
  // case five cases away from the raw one it is compared with moved the difference by 10-20 us).
  const std::vector<std::vector<std::string>> groups = {
      {"omni_intra", "raw_intra"},
      {"omni_datasharing", "raw_datasharing", "rawws_datasharing", "omnirx_datasharing"},
      {"omni_shm", "raw_shm", "rawws_shm", "omnirx_shm", "omnisec_shm"},
      {"omni_udp", "raw_udp", "rawws_udp", "omnirx_udp", "omnisec_udp"}};
  const std::string only = opt("--only", "");  // comma-separated case names: run just those
  const int rounds = std::max(1, std::atoi(opt("--rounds", "1").c_str()));
  for (int k = 0; k < rounds; ++k) {
    for (auto group : groups) {
      if (k % 2 == 1) std::reverse(group.begin(), group.end());
      for (const auto& c : group) {
        if (!only.empty() && ("," + only + ",").find("," + c + ",") == std::string::npos) continue;
        std::fprintf(stderr, "running %s (round %d of %d) ...\n", c.c_str(), k + 1, rounds);
        auto s = run_case(c, hops);
        rounds_of[c].push_back(s ? *s : Stats{});  // n == 0: that round failed
      }
    }
  }
  // Median over the rounds that measured the case (and, for a difference, both cases).
  auto med_of = [&](const std::string& c, bool p99) {
    std::vector<double> v;
    if (rounds_of.count(c))
      for (const auto& st : rounds_of[c])
        if (st.n > 0) v.push_back(p99 ? st.p99_us : st.p50_us);
    return median(v);
  };
  auto paired = [&](const std::string& a, const std::string& b, bool as_ratio) {
    std::vector<double> v;
    if (rounds_of.count(a) && rounds_of.count(b))
      for (size_t k = 0; k < rounds_of[a].size() && k < rounds_of[b].size(); ++k) {
        const Stats& x = rounds_of[a][k];
        const Stats& y = rounds_of[b][k];
        if (x.n > 0 && y.n > 0 && y.p50_us > 0) v.push_back(as_ratio ? x.p50_us / y.p50_us : x.p50_us - y.p50_us);
      }
    return v;
  };
  auto cell = [&](const std::string& c, bool p99) {
    const double m = med_of(c, p99);
    return m >= 0 ? fmt(m) : std::string("n/a");
  };
  auto ratio = [&](const std::string& a, const std::string& b) {
    const auto v = paired(a, b, true);
    return v.empty() ? std::string("n/a") : fmt(median(v), "%.3f");
  };
  auto diff = [&](const std::string& a, const std::string& b) {
    const auto v = paired(a, b, false);
    if (v.empty()) return std::string("n/a");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.2f", median(v));  // may be negative: not fmt()
    return std::string(buf);
  };
  std::printf("\nOne-way hop latency, omni_msgs/msg/Reference (96 B), RELIABLE KEEP_LAST 1000, %d hops per case%s\n", hops,
              rounds > 1 ? (", " + std::to_string(rounds) + " rounds (medians over the rounds; differences and ratios "
                            "within a round, then their median)").c_str()
                         : "");
  std::printf("(our layer: Publisher::publish -> subscription callback, by default run on Fast DDS's receive thread (dispatch on "
              "receive), or on the executor's thread (dispatch: executor); raw: DataWriter::write -> on_data_available, or a "
              "WaitSet thread's take)\n\n");
  std::printf("| hop | ours p50 us | ours p99 us | raw Fast DDS p50 us | raw p99 us | ours/raw p50 | ours-raw p50 us "
              "| raw WaitSet p50 us | raw WaitSet p99 us | ours-WaitSet p50 us |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  struct Row { const char* label; const char* ours; const char* raw; const char* ws; };
  const Row rows[] = {
      {"inside a container (ours: intra-process; raw: Fast DDS intra-process, one participant)", "omni_intra", "raw_intra", ""},
      {"between processes, data sharing (fastdds_datasharing.xml), RTT/2", "omnirx_datasharing", "raw_datasharing", "rawws_datasharing"},
      {"between processes, shared memory transport (fastdds_loopback.xml), RTT/2", "omnirx_shm", "raw_shm", "rawws_shm"},
      {"between processes, UDP on 127.0.0.1 (fastdds_udp_loopback.xml), RTT/2", "omnirx_udp", "raw_udp", "rawws_udp"},
      {"between processes, data sharing, ours with dispatch: executor, RTT/2", "omni_datasharing", "raw_datasharing", "rawws_datasharing"},
      {"between processes, shared memory transport, ours with dispatch: executor, RTT/2", "omni_shm", "raw_shm", "rawws_shm"},
      {"between processes, UDP on 127.0.0.1, ours with dispatch: executor, RTT/2", "omni_udp", "raw_udp", "rawws_udp"},
      {"between processes, shared memory transport, secured (DDS Security), ours with dispatch: executor, RTT/2",
       "omnisec_shm", "raw_shm", "rawws_shm"},
      {"between processes, UDP on 127.0.0.1, secured (DDS Security), ours with dispatch: executor, RTT/2", "omnisec_udp",
       "raw_udp", "rawws_udp"},
      {"DDS Security (ours secured vs ours plain), shared memory transport, RTT/2", "omnisec_shm", "omni_shm", ""},
      {"DDS Security (ours secured vs ours plain), UDP on 127.0.0.1, RTT/2", "omnisec_udp", "omni_udp", ""},
  };
  for (const auto& row : rows) {
    const bool ws = *row.ws != '\0';
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", row.label, cell(row.ours, false).c_str(),
                cell(row.ours, true).c_str(), cell(row.raw, false).c_str(), cell(row.raw, true).c_str(),
                ratio(row.ours, row.raw).c_str(), diff(row.ours, row.raw).c_str(), ws ? cell(row.ws, false).c_str() : "-",
                ws ? cell(row.ws, true).c_str() : "-", ws ? diff(row.ours, row.ws).c_str() : "-");
  }
  std::fflush(stdout);

  if (has("--skip-scenario")) return 0;
  const int reps = std::atoi(opt("--reps", "5").c_str());
  const std::string src = OMNI_SOURCE_DIR;
  const std::string logdir = "/tmp/omni_bench_latency_" + std::to_string(::getpid());
  const std::vector<std::string> profile_env = {"OMNI_FASTDDS_PROFILE=" + profile_path("shm")};
  const std::vector<std::string> ds_env = {"OMNI_FASTDDS_PROFILE=" + profile_path("datasharing")};
  struct Scn { std::string label; std::vector<std::string> argv; std::vector<std::string> env; };
  ::mkdir(logdir.c_str(), 0755);
  std::vector<Scn> scns = {
      {"direct runner (omni simulate)", {omni, "simulate", "--scenario", src + "/config/paper_scenario.yaml", "--quiet", "--log", logdir + "/direct.log"}, {}},
      {"one container (paper_container.yaml), fastdds_loopback.xml", {omni, "launch", src + "/bringup/paper_container.yaml", "--log-dir", logdir + "/container"}, profile_env},
      {"four processes (paper_processes.yaml), fastdds_loopback.xml", {omni, "launch", src + "/bringup/paper_processes.yaml", "--log-dir", logdir + "/processes"}, profile_env},
      {"four processes (paper_processes.yaml), fastdds_datasharing.xml", {omni, "launch", src + "/bringup/paper_processes.yaml", "--log-dir", logdir + "/processes_ds"}, ds_env},
      {"four processes (paper_processes.yaml), fastdds_loopback.xml, --secure", {omni, "launch", src + "/bringup/paper_processes.yaml", "--secure", keystore, "--log-dir", logdir + "/processes_sec"}, profile_env},
  };
  std::printf("\nWall time of the 60 s lockstep paper scenario, median of %d runs, incl. process start-up, discovery and teardown\n", reps);
  std::printf("(run `OMNI_DEBUG_COUNTERS=1 omni launch ...` for the per-process breakdown: setup, wait for first publish, run, ack wait)\n\n");
  std::printf("| run | median ms | min ms | max ms | vs direct |\n|---|---|---|---|---|\n");
  double direct = -1;
  for (const auto& s : scns) {
    std::vector<double> t;
    bool failed = false;
    for (size_t k = 0; k < s.argv.size(); ++k)
      if (s.argv[k] == "--log-dir" && k + 1 < s.argv.size()) ::mkdir(s.argv[k + 1].c_str(), 0755);
    for (int i = 0; i < reps; ++i) {
      const double w = timed_run(s.argv, s.env);
      if (w < 0) failed = true;
      else t.push_back(w * 1000.0);
    }
    const double med = median(t);
    if (direct < 0) direct = med;
    std::printf("| %s | %s | %s | %s | %s |\n", s.label.c_str(), failed ? "FAILED" : fmt(med, "%.1f").c_str(),
                t.empty() ? "n/a" : fmt(*std::min_element(t.begin(), t.end()), "%.1f").c_str(),
                t.empty() ? "n/a" : fmt(*std::max_element(t.begin(), t.end()), "%.1f").c_str(),
                direct > 0 && !t.empty() ? fmt(med / direct, "%.1fx").c_str() : "n/a");
    std::fflush(stdout);
  }
  return 0;
}
