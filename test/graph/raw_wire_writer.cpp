// A writer outside the project's middleware (raw Fast DDS: its own DomainParticipant, the
// generated TopicDataTypes, hand-set seq and stamps, raw bytes) that attacks a running graph
// in namespace NS on the steps of its clock:
//
//   raw_wire_writer NS TIMEOUT_S ATTACK...
//
// ATTACK is TOPIC:KIND@STEP[xCOUNT], sent once at clock step STEP (COUNT times, on
// successive steps), or TOPIC:KIND@every to send on every step from step 5 on:
//   TOPIC  wheel_command | state_estimate | reference | measured_pose | ground_truth | clock |
//          hardware_status
//   KIND   seqmax      seq 2^63-1, stamp of the step
//          seq+N       seq = step + N (e.g. seq+1000)
//          seq=N       seq = N (e.g. seq=600: the end of a 60 s run at 10 Hz)
//          future+S    seq of the step, stamped S seconds ahead
//          restart     seq counting from 0 again, stamp of the step
//          drive       seq of the step, stamp of the step, 3 N m torque and 3000 rpm (a
//                      plausible command from a stranger)
//          junk        random bytes (61) under the topic's type name
//          random      random bytes of a random length (0 to twice the sample's), half of
//                      them behind a valid encapsulation header (CDR_LE)
//          short       the sample's first 4 bytes of CDR (encapsulation header only) + 4
//          mutate      a real sample of the step made malformed, one of at random: an
//                      encapsulation other than CDR_BE/CDR_LE, cut short by a word or more,
//                      4 or more random bytes appended, the stamp's nanosec >= 1e9, or
//                      (wheel_command, hardware_status) a mode, fault, phase or boolean byte
//                      the IDL does not list. Never a well-formed sample: a plausible one
//                      from a stranger is the input guard's and the commander token's
//                      business (drive, seq*), not a decoding matter.
// --burst N sends each due attack N times per step (1). The clock step comes from rt/clock
// (or NS/clock with --clock ns), at --rate HZ (10).
// Prints "ready" once its clock reader exists, "sent N" at the end, and exits 0 on the end
// of the run (clock step >= --steps, 600), 3 s after the clock stopped, or at TIMEOUT_S.
// Before it exits it prints the newest /diagnostics status of every node it heard:
//   diagnostics <node> level <L> "<message>": <key>=<value>; ...
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "omni/core/transport.hpp"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "omni_msgs/msg/GroundTruthPubSubTypes.h"
#include "omni_msgs/msg/HardwareStatusPubSubTypes.h"
#include "omni_msgs/msg/MeasuredPosePubSubTypes.h"
#include "omni_msgs/msg/ReferencePubSubTypes.h"
#include "omni_msgs/msg/StateEstimatePubSubTypes.h"
#include "omni_msgs/msg/WheelCommandPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

// Raw bytes under a real type's name: serialize() copies the bytes as they are (with
// their encapsulation header), so the reader gets exactly them.
struct Bytes {
  std::vector<uint8_t> b;
};
class RawType : public fdds::TopicDataType {
 public:
  RawType(const std::string& name, uint32_t max) {
    setName(name.c_str());
    m_typeSize = max + 4;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto* s = static_cast<Bytes*>(data);
    if (s->b.size() > payload->max_size) return false;
    if (!s->b.empty()) std::memcpy(payload->data, s->b.data(), s->b.size());  // a 0-byte sample has no data()
    payload->length = static_cast<uint32_t>(s->b.size());
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<Bytes*>(data)->b.size()); };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* d) override { delete static_cast<Bytes*>(d); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

builtin_interfaces::msg::Time time_of(double t) {
  builtin_interfaces::msg::Time s;
  const double sec = std::floor(t);
  s.sec(static_cast<int32_t>(std::max(-2147483648.0, std::min(2147483647.0, sec))));
  s.nanosec(static_cast<uint32_t>((t - sec) * 1e9));
  return s;
}

struct Attack {
  std::string topic, kind;
  long step = 0, count = 1;
  bool every = false;
  long sent = 0;
};

fdds::DataWriterQos writer_qos(fdds::Publisher* pub) {
  fdds::DataWriterQos q;
  pub->get_default_datawriter_qos(q);
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 100;
  // Offers what every reader of the graph may request: a short deadline and a short
  // automatic liveliness lease (a realtime plant accepts only writers with <= 0.1 s).
  q.deadline().period = eprosima::fastrtps::Duration_t(0, 5000000);
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0, 50000000);
  q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 10000000);
  q.data_sharing().off();
  return q;
}

template <class T>
std::vector<uint8_t> cdr_of(T& msg, fdds::TopicDataType& type) {
  rtps::SerializedPayload_t p(type.m_typeSize);
  type.serialize(&msg, &p);
  return std::vector<uint8_t>(p.data, p.data + p.length);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: raw_wire_writer NS TIMEOUT_S ATTACK... [--rate HZ] [--steps N] [--clock ns]\n");
    return 2;
  }
  const std::string ns = argv[1];
  const double timeout_s = std::atof(argv[2]);
  double rate = 10.0;
  long steps = 600;
  bool ns_clock = false;
  int burst = 1;
  std::vector<Attack> attacks;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rate" && i + 1 < argc) { rate = std::atof(argv[++i]); continue; }
    if (a == "--steps" && i + 1 < argc) { steps = std::atol(argv[++i]); continue; }
    if (a == "--clock" && i + 1 < argc) { ns_clock = std::string(argv[++i]) == "ns"; continue; }
    if (a == "--burst" && i + 1 < argc) { burst = std::max(1, std::atoi(argv[++i])); continue; }
    const auto colon = a.find(':'), at = a.find('@');
    if (colon == std::string::npos || at == std::string::npos) {
      std::fprintf(stderr, "raw_wire_writer: bad attack '%s'\n", a.c_str());
      return 2;
    }
    Attack x;
    x.topic = a.substr(0, colon);
    x.kind = a.substr(colon + 1, at - colon - 1);
    const std::string when = a.substr(at + 1);
    if (when == "every") {
      x.every = true;
      x.step = 5;
    } else {
      x.step = std::atol(when.c_str());
      const auto times = when.find('x');
      if (times != std::string::npos) x.count = std::atol(when.c_str() + times + 1);
    }
    attacks.push_back(x);
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // The clock is followed through the middleware (it also loads OMNI_FASTDDS_PROFILE into
  // the factory, as the graph does); every writer of an attack is raw Fast DDS.
  omni::core::ContextOptions clock_options;
  clock_options.participant_name = "raw_wire_writer_clock";
  omni::core::Context clock_context(clock_options);
  const char* dom = std::getenv("ROS_DOMAIN_ID");
  fdds::DomainParticipantQos pq;
  factory->get_default_participant_qos(pq);
  pq.name("raw_wire_writer");
  struct Disc : fdds::DomainParticipantListener {
    std::atomic<int> parts{0}, writers{0};
    void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& i) override {
      if (i.status == rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) ++parts;
    }
    void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& i) override {
      if (i.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) {
        ++writers;
        if (std::getenv("RAW_DEBUG")) std::printf("writer %s %s\n", i.info.topicName().c_str(), i.info.typeName().c_str());
      }
    }
  } disc;
  fdds::DomainParticipant* participant = factory->create_participant(dom ? std::atoi(dom) : 0, pq, &disc, fdds::StatusMask::none());
  if (!participant) {
    std::fprintf(stderr, "raw_wire_writer: no participant\n");
    return 3;
  }
  fdds::Publisher* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  const std::string prefix = "rt" + ns + "/";
  const std::string clock_topic = ns_clock ? prefix + "clock" : "rt/clock";

  // One typed and one raw writer per attacked topic (the raw one only for bytes). Both have
  // the real type name; a participant registers a type name once, so bytes go through a
  // second participant.
  fdds::DomainParticipant* raw_participant = nullptr;
  fdds::Publisher* raw_pub = nullptr;
  struct Writers {
    fdds::TypeSupport type;
    fdds::DataWriter* typed = nullptr;
    fdds::DataWriter* raw = nullptr;
  };
  std::map<std::string, Writers> writers;
  auto type_for = [](const std::string& topic) -> fdds::TopicDataType* {
    if (topic == "wheel_command") return new omni_msgs::msg::WheelCommandPubSubType();
    if (topic == "state_estimate") return new omni_msgs::msg::StateEstimatePubSubType();
    if (topic == "reference") return new omni_msgs::msg::ReferencePubSubType();
    if (topic == "measured_pose") return new omni_msgs::msg::MeasuredPosePubSubType();
    if (topic == "ground_truth") return new omni_msgs::msg::GroundTruthPubSubType();
    if (topic == "clock") return new rosgraph_msgs::msg::ClockPubSubType();
    if (topic == "hardware_status") return new omni_msgs::msg::HardwareStatusPubSubType();
    return nullptr;
  };
  // The clock reader needs the Clock type in the main participant.
  fdds::TypeSupport clock_type(new rosgraph_msgs::msg::ClockPubSubType());
  clock_type.register_type(participant);
  fdds::Topic* ct = participant->create_topic(clock_topic, clock_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  for (const Attack& x : attacks) {
    if (writers.count(x.topic)) continue;
    fdds::TopicDataType* t = type_for(x.topic);
    if (!t) {
      std::fprintf(stderr, "raw_wire_writer: unknown topic '%s'\n", x.topic.c_str());
      return 2;
    }
    Writers w;
    w.type = fdds::TypeSupport(t);
    const std::string dds_topic = x.topic == "clock" ? clock_topic : prefix + x.topic;
    if (x.topic != "clock") w.type.register_type(participant);
    fdds::Topic* topic = x.topic == "clock" ? ct : participant->create_topic(dds_topic, w.type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    w.typed = pub->create_datawriter(topic, writer_qos(pub));
    if (!raw_participant) {
      raw_participant = factory->create_participant(dom ? std::atoi(dom) : 0, pq);
      raw_pub = raw_participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    }
    fdds::TypeSupport raw_type(new RawType(w.type.get_type_name(), w.type->m_typeSize));
    raw_type.register_type(raw_participant);
    fdds::Topic* rt = raw_participant->create_topic(dds_topic, raw_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    w.raw = raw_pub->create_datawriter(rt, writer_qos(raw_pub));
    writers.emplace(x.topic, std::move(w));
  }

  auto raw_kind = [](const std::string& k) { return k == "junk" || k == "random" || k == "short" || k == "mutate"; };
  auto matched = [&](const Attack& x) {
    Writers& w = writers.at(x.topic);
    fdds::PublicationMatchedStatus st;
    (raw_kind(x.kind) ? w.raw : w.typed)->get_publication_matched_status(st);
    return st.current_count > 0;
  };
  std::mt19937_64 rng(28);
  // mutate: one structural change that makes the sample malformed (see the header).
  auto mutate = [&rng](std::vector<uint8_t>& cdr, const std::string& topic) {
    const uint32_t kNano = 1000000000u;
    int choices = 4;
    if (topic == "wheel_command" || topic == "hardware_status") ++choices;
    switch (rng() % choices) {
      case 0:  // encapsulation: neither CDR_BE nor CDR_LE
        if (rng() % 2) cdr[0] = static_cast<uint8_t>(1 + rng() % 255);
        else cdr[1] = static_cast<uint8_t>(2 + rng() % 254);
        break;
      case 1: {  // cut short inside the members, by more than RTPS's padding can hide
        // RTPS pads a serialized payload to a multiple of 4 bytes and Fast DDS 2.9's reader
        // takes the padded length (zeros where the cut was): a cut within the last word
        // gives a sample that decodes, all members there (seen: a Reference cut by 2 bytes
        // decoded with q_ddot[2] = 2.8e-310 and was used). So the cut leaves out a whole
        // word of the members at least.
        const size_t whole = cdr.size() / 4 * 4;
        cdr.resize(4 + rng() % (whole - 8 + 1));  // 4 .. whole - 4 bytes
        break;
      }
      case 2: {  // 4 .. 64 bytes more than the members (beyond any alignment padding)
        const size_t extra = 4 + rng() % 61;
        for (size_t i = 0; i < extra; ++i) cdr.push_back(static_cast<uint8_t>(rng()));
        break;
      }
      case 3: {  // the stamp's nanosec (bytes 8..11: after the header and sec) >= 1e9
        const uint32_t ns = kNano + static_cast<uint32_t>(rng() % (0xFFFFFFFFull - kNano + 1));
        std::memcpy(cdr.data() + 8, &ns, 4);
        break;
      }
      default:
        if (topic == "wheel_command") {
          cdr[4 + 64] = static_cast<uint8_t>(2 + rng() % 254);  // mode: 0 normal, 1 stop
        } else {  // hardware_status: fault (0..5), phase (0..3) or the watchdog_stop boolean
          const int field = static_cast<int>(rng() % 3);
          cdr[4 + 16 + field] = static_cast<uint8_t>((field == 0 ? 6 : field == 1 ? 4 : 2) + rng() % 200);
        }
    }
  };
  long total = 0;
  auto send = [&](Attack& x, long k) {
    Writers& w = writers.at(x.topic);
    const double t = k / rate;
    uint64_t seq = static_cast<uint64_t>(k);
    double stamp = t;
    if (x.kind == "seqmax") seq = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    else if (x.kind.rfind("seq+", 0) == 0) seq = static_cast<uint64_t>(k + std::atol(x.kind.c_str() + 4));
    else if (x.kind.rfind("seq=", 0) == 0) seq = static_cast<uint64_t>(std::atol(x.kind.c_str() + 4));
    else if (x.kind.rfind("future+", 0) == 0) stamp = t + std::atof(x.kind.c_str() + 7);
    else if (x.kind == "restart") seq = static_cast<uint64_t>(x.sent);
    const std::array<double, 3> v{0.1, 0.2, 0.3};
    std::vector<uint8_t> cdr;
    auto write = [&](auto& m) {
      if (raw_kind(x.kind)) {
        cdr = cdr_of(m, *w.type);
        const size_t size = cdr.size();
        if (x.kind == "junk") {
          cdr.assign(61, 0);
          for (auto& b : cdr) b = static_cast<uint8_t>(rng());
        } else if (x.kind == "random") {
          cdr.assign(rng() % (2 * size + 1), 0);
          for (auto& b : cdr) b = static_cast<uint8_t>(rng());
          if (cdr.size() >= 4 && rng() % 2 == 0) {
            cdr[0] = 0x00;
            cdr[1] = 0x01;
          }
        } else if (x.kind == "short") {
          cdr.resize(8);
        } else {
          mutate(cdr, x.topic);
        }
        Bytes b{cdr};
        w.raw->write(&b);
      } else {
        w.typed->write(&m);
      }
    };
    if (x.topic == "wheel_command") {
      omni_msgs::msg::WheelCommand m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      const bool drive = x.kind == "drive";
      m.torque(drive ? std::array<double, 3>{3.0, -3.0, 3.0} : v);
      m.wheel_speed_rpm(drive ? std::array<double, 3>{3000.0, -3000.0, 3000.0} : v);
      write(m);
    } else if (x.topic == "state_estimate") {
      omni_msgs::msg::StateEstimate m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      m.q(v);
      m.q_dot(v);
      write(m);
    } else if (x.topic == "reference") {
      omni_msgs::msg::Reference m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      m.t(t);
      m.q(v);
      m.q_dot(v);
      m.q_ddot(v);
      write(m);
    } else if (x.topic == "measured_pose") {
      omni_msgs::msg::MeasuredPose m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      m.q(v);
      write(m);
    } else if (x.topic == "ground_truth") {
      omni_msgs::msg::GroundTruth m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      m.q(v);
      m.q_dot(v);
      m.disturbance(v);
      write(m);
    } else if (x.topic == "clock") {
      rosgraph_msgs::msg::Clock m;
      m.clock(time_of(x.kind == "seqmax" ? 1e9 : stamp + (seq - k) / rate));
      write(m);
    } else if (x.topic == "hardware_status") {
      omni_msgs::msg::HardwareStatus m;
      m.seq(seq);
      m.stamp(time_of(stamp));
      m.phase(2);
      write(m);
    }
    ++x.sent;
    ++total;
  };

  // The clock (executor thread of clock_context); attacks run there.
  std::atomic<bool> ended{false};
  long last_step = -1;
  std::chrono::steady_clock::time_point last_step_at{};
  auto on_step = [&](long k) {
    if (k >= steps) ended = true;
    if (k <= last_step || k >= steps) return;  // retransmissions: once per step
    last_step = k;
    last_step_at = std::chrono::steady_clock::now();
    for (Attack& x : attacks) {
      const bool due = x.every ? k >= x.step : (k >= x.step && x.sent < x.count);
      // Not before its writer matched a reader of the graph (discovery may take a while on
      // a loaded machine): a sample nobody receives proves nothing.
      if (due && matched(x))
        for (int b = 0; b < burst; ++b) send(x, k);
    }
  };
  std::array<uint8_t, 12> own_prefix[2]{};
  std::memcpy(own_prefix[0].data(), participant->guid().guidPrefix.value, 12);
  if (raw_participant) std::memcpy(own_prefix[1].data(), raw_participant->guid().guidPrefix.value, 12);
  auto clock_sub = clock_context.create_subscription<rosgraph_msgs::msg::Clock>(
      clock_topic, [&](const rosgraph_msgs::msg::Clock& c, const omni::core::MessageInfo& info) {
        for (const auto& p : own_prefix)
          if (std::memcmp(p.data(), info.publisher_gid.data(), 12) == 0) return;  // our own forged ticks
        on_step(std::lround((c.clock().sec() + 1e-9 * c.clock().nanosec()) * rate));
      });
  // /diagnostics: the newest status of every node.
  std::map<std::string, std::string> diagnostics;
  omni::core::QosProfile diag_qos = omni::core::control_path_qos();
  diag_qos.depth = 4;
  diag_qos.payloads_on_demand = true;  // unbounded type: no preallocated 5 MiB payloads per sample
  auto diag_sub = clock_context.create_subscription<diagnostic_msgs::msg::DiagnosticArray>(
      "rt/diagnostics",
      [&](const diagnostic_msgs::msg::DiagnosticArray& a, const omni::core::MessageInfo&) {
        for (const auto& st : a.status()) {
          std::string line = "level " + std::to_string(st.level()) + " \"" + st.message() + "\":";
          for (const auto& kv : st.values()) line += " " + kv.key() + "=" + kv.value() + ";";
          diagnostics[st.name()] = line;
        }
      },
      diag_qos);
  std::printf("ready\n");
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  // Ends on the last step, or 3 s after the clock stopped (its last tick missed: the graph
  // is gone), or at TIMEOUT_S.
  while (!ended && std::chrono::steady_clock::now() < deadline &&
         !(last_step >= 0 && std::chrono::steady_clock::now() - last_step_at > std::chrono::seconds(3)))
    clock_context.spin_once(std::chrono::milliseconds(10));
  std::printf("clock writers matched %zu (participants %d, writers %d), last step %ld\n", clock_sub->matched_publishers(),
              disc.parts.load(), disc.writers.load(), last_step);
  std::printf("sent %ld\n", total);
  for (const Attack& x : attacks) std::printf("sent %s:%s %ld\n", x.topic.c_str(), x.kind.c_str(), x.sent);
  for (const auto& [node, line] : diagnostics) std::printf("diagnostics %s %s\n", node.c_str(), line.c_str());
  std::fflush(stdout);
  // No teardown: Fast DDS 2.9 can block deleting a participant whose peers left first.
  std::_Exit(0);
}
