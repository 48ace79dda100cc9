// ros_discovery_info (Context::add_ros_node_publisher) as an outside reader sees it: a raw
// Fast DDS participant, not this middleware, reads rmw_dds_common/msg/ParticipantEntitiesInfo
// and decodes it by rmw_dds_common's definitions (Gid: Humble char[24], Jazzy char[16];
// NodeEntitiesInfo: namespace, name, reader and writer Gid sequences), and its
// on_publisher_discovery reports the DDS writers that exist. A node's writers in the record
// must be the writers that discovery reports, also when they are created on demand and when
// they are deleted.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include "child_process.hpp"
#include "mw_samples.hpp"
#include "mw_spin.hpp"

using namespace std::chrono_literals;
using omni::core::Context;
using omni::core::Gid;
using omni::core::MessageInfo;
using omni_msgs::msg::Reference;

namespace {
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

std::string hex(const uint8_t* p, size_t n) {
  std::string s;
  char b[3];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", p[i]);
    s += b;
  }
  return s;
}
std::string hex(const Gid& g) { return hex(g.data(), g.size()); }
std::string hex(const rtps::GUID_t& g) {
  return hex(g.guidPrefix.value, rtps::GuidPrefix_t::size) + hex(g.entityId.value, rtps::EntityId_t::size);
}

// One decoded ParticipantEntitiesInfo: GUID bytes (hex) of the participant and of each node's
// endpoints.
struct NodeEntities {
  std::vector<std::string> readers, writers;
};
struct EntitiesInfo {
  std::string participant;
  std::map<std::string, NodeEntities> nodes;  // "<ns>/<name>"
  bool padding_zero = true;                   // Humble: bytes 16..23 of every Gid are 0
};

// XCDR1, little endian, alignment from the end of the 4-byte encapsulation header.
class CdrReader {
 public:
  CdrReader(const std::vector<uint8_t>& b, size_t gid_size) : b_(b), gid_size_(gid_size) {}
  bool ok() const { return ok_; }
  bool padding_zero() const { return padding_zero_; }
  uint32_t u32() {
    at_ += (4 - (at_ - 4) % 4) % 4;
    if (!room(4)) return 0;
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v |= static_cast<uint32_t>(b_[at_ + i]) << (8 * i);
    at_ += 4;
    return v;
  }
  std::string string() {  // length (with the NUL), characters, NUL
    const uint32_t n = u32();
    if (n == 0 || !room(n)) return ok_ = false, std::string();
    std::string s(reinterpret_cast<const char*>(&b_[at_]), n - 1);
    at_ += n;
    return s;
  }
  std::string gid() {  // the 16 GUID bytes (hex); Humble pads them to 24
    if (!room(gid_size_)) return std::string();
    for (size_t i = 16; i < gid_size_; ++i) padding_zero_ = padding_zero_ && b_[at_ + i] == 0;
    const std::string g = hex(&b_[at_], 16);
    at_ += gid_size_;
    return g;
  }

 private:
  bool room(size_t n) {
    if (at_ + n > b_.size()) ok_ = false;
    return ok_;
  }
  const std::vector<uint8_t>& b_;
  const size_t gid_size_;
  size_t at_ = 4;
  bool ok_ = true;
  bool padding_zero_ = true;
};

// ParticipantEntitiesInfo: Gid gid, NodeEntitiesInfo[] node_entities_info_seq.
std::optional<EntitiesInfo> decode(const std::vector<uint8_t>& bytes, size_t gid_size) {
  if (bytes.size() < 4 || bytes[0] != 0x00 || bytes[1] != 0x01) return std::nullopt;  // CDR_LE
  CdrReader in(bytes, gid_size);
  EntitiesInfo out;
  out.participant = in.gid();
  const uint32_t nodes = in.u32();
  for (uint32_t k = 0; in.ok() && k < nodes; ++k) {
    const std::string ns = in.string();
    const std::string name = in.string();
    NodeEntities& node = out.nodes[ns + "/" + name];
    for (auto* list : {&node.readers, &node.writers}) {
      const uint32_t n = in.u32();
      for (uint32_t i = 0; in.ok() && i < n; ++i) list->push_back(in.gid());
    }
  }
  if (!in.ok()) return std::nullopt;
  out.padding_zero = in.padding_zero();
  return out;
}

// The sample's bytes, as received (the type is rmw_dds_common's by name only).
class BytesType : public dds::TopicDataType {
 public:
  BytesType() {
    setName("rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
    m_typeSize = 64 * 1024;  // a test's record is well under 1 KiB
    m_isGetKeyDefined = false;
  }
  bool serialize(void*, rtps::SerializedPayload_t*) override { return false; }  // read only
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<std::vector<uint8_t>*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return 0u; };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

// A raw Fast DDS participant on the test's domain: the latest ros_discovery_info record of
// each participant, and the DDS writers that discovery reports (alive ones, by topic).
class OutsideReader : public dds::DomainParticipantListener {
 public:
  OutsideReader(int domain, size_t gid_size) : gid_size_(gid_size) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    dds::DomainParticipantQos pqos;
    factory->get_default_participant_qos(pqos);  // the test profile (loaded by the first Context)
    pqos.name("ros_graph_outside_reader");
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(domain), pqos, this, dds::StatusMask::none());
    if (participant_ == nullptr) throw std::runtime_error("cannot create the outside participant");
    dds::TypeSupport type(new BytesType());
    type.register_type(participant_);
    topic_ = participant_->create_topic("ros_discovery_info", type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    dds::DataReaderQos rq = subscriber_->get_default_datareader_qos();
    rq.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;  // as the rmw layers read it
    rq.history().kind = dds::KEEP_ALL_HISTORY_QOS;  // keyless: every participant writes the one instance
    rq.data_sharing().off();
    rq.endpoint().history_memory_policy = rtps::DYNAMIC_REUSABLE_MEMORY_MODE;  // payloads sized to the samples
    reader_ = subscriber_->create_datareader(topic_, rq, &samples_, dds::StatusMask::data_available());
    if (reader_ == nullptr) throw std::runtime_error("cannot create the ros_discovery_info reader");
  }
  ~OutsideReader() override {
    participant_->set_listener(nullptr);
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lk(mutex_);
    auto& alive = writers_[info.info.topicName().to_string()];
    if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
      alive.erase(hex(info.info.guid()));
    } else {
      alive.insert(hex(info.info.guid()));
    }
  }

  // Alive writers of `topic` (GUID hex) that discovery reports.
  std::set<std::string> writers(const std::string& topic) {
    std::lock_guard<std::mutex> lk(mutex_);
    return writers_[topic];
  }
  // The latest record of `participant` (GUID hex), if any came; samples() counts them.
  std::optional<EntitiesInfo> record(const std::string& participant) {
    std::lock_guard<std::mutex> lk(mutex_);
    const auto it = records_.find(participant);
    if (it == records_.end()) return std::nullopt;
    return it->second;
  }
  int samples(const std::string& participant) {
    std::lock_guard<std::mutex> lk(mutex_);
    return counts_[participant];
  }
  bool undecodable() {
    std::lock_guard<std::mutex> lk(mutex_);
    return undecodable_;
  }
  size_t matched_info_writers() {
    dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return static_cast<size_t>(st.current_count);
  }

 private:
  struct Samples : dds::DataReaderListener {
    OutsideReader* self;
    explicit Samples(OutsideReader* s) : self(s) {}
    void on_data_available(dds::DataReader* reader) override {
      std::vector<uint8_t> bytes;
      dds::SampleInfo info;
      while (reader->take_next_sample(&bytes, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const auto decoded = decode(bytes, self->gid_size_);
        std::lock_guard<std::mutex> lk(self->mutex_);
        if (!decoded) {
          self->undecodable_ = true;
          continue;
        }
        ++self->counts_[decoded->participant];
        self->records_[decoded->participant] = *decoded;
      }
    }
  };
  const size_t gid_size_;
  Samples samples_{this};
  dds::DomainParticipant* participant_ = nullptr;
  dds::Topic* topic_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, std::set<std::string>> writers_;
  std::map<std::string, EntitiesInfo> records_;
  std::map<std::string, int> counts_;
  bool undecodable_ = false;
};

omni::core::ContextOptions options(const std::string& name, const std::string& distro, bool on_demand) {
  auto o = omni::test::test_options(name);
  o.ros_distro = distro;
  o.writers_on_demand = on_demand ? 1 : 0;
  return o;
}
size_t gid_size(const std::string& distro) { return distro == "humble" ? 24 : 16; }

constexpr const char* kNs = "/mw_graph";
constexpr const char* kNode = "talker";
const std::string kKey = std::string(kNs) + "/" + kNode;

// The talker's entry in `ctx`'s latest record (nullopt: no record listing it yet).
std::optional<NodeEntities> talker(OutsideReader& outside, Context& ctx) {
  const auto r = outside.record(hex(ctx.gid()));
  if (!r || r->nodes.count(kKey) == 0) return std::nullopt;
  return r->nodes.at(kKey);
}
std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s.empty() ? "(none)" : s;
}
std::string joined(const std::set<std::string>& v) { return joined(std::vector<std::string>(v.begin(), v.end())); }
// For failure messages: the talker's writers in the record and the topic's writers in discovery.
std::string state(OutsideReader& outside, Context& ctx, const std::string& topic) {
  const auto t = talker(outside, ctx);
  return "record: " + (t ? joined(t->writers) : std::string("(no record of the talker)")) +
         "; discovery: " + joined(outside.writers(topic));
}

class RosGraphWriters : public ::testing::TestWithParam<std::string> {};
}  // namespace

// Writers on demand: no writer and no writer gid before a reader in another process; once
// one subscribes, the record lists the writer discovery reports (within 10 s, the same GUID
// as Publisher::gid()); the writer stays when that reader goes; once the Publisher is
// destroyed, neither the record nor discovery has it.
TEST_P(RosGraphWriters, OnDemandWriterIsListedWhenCreatedAndTakenOutWhenDeleted) {
  const std::string distro = GetParam();
  Context ctx(options("ros_graph_on_demand", distro, /*on_demand=*/true));
  OutsideReader outside(ctx.domain_id(), gid_size(distro));
  const std::string topic = omni::test::unique_topic("ros_graph_on_demand");
  ctx.add_ros_node(kNs, kNode);
  auto local = ctx.create_subscription<Reference>(topic, [](const Reference&, const MessageInfo&) {});
  ctx.add_ros_node_endpoint(kNs, kNode, local->gid(), /*is_writer=*/false);
  auto pub = ctx.create_publisher<Reference>(topic);
  ctx.add_ros_node_publisher(kNs, kNode, *pub);

  ASSERT_TRUE(omni::test::wait_until([&] { return talker(outside, ctx) && !talker(outside, ctx)->readers.empty(); }, 10s))
      << "no ros_discovery_info record of the talker with its reader";
  EXPECT_EQ(pub->gid(), Gid{});
  EXPECT_TRUE(talker(outside, ctx)->writers.empty()) << state(outside, ctx, topic);
  EXPECT_TRUE(outside.writers(topic).empty()) << state(outside, ctx, topic);

  // A reader in another process: mw_peer sub says "ready" once our writer matched it, and
  // exits after kSamples samples. (It exits by itself: a SIGKILLed peer's shared-memory
  // ports made Fast DDS 2.9 crash now and then in this process's participant teardown.)
  constexpr int kSamples = 5;
  const auto t0 = std::chrono::steady_clock::now();
  omni::test::ChildProcess peer(
      {OMNI_TEST_MW_PEER, "sub", topic, std::to_string(kSamples), std::to_string(ctx.domain_id())});
  ASSERT_EQ(peer.read_line(10s), std::optional<std::string>("ready"));
  const bool listed = omni::test::wait_until(
      [&] {
        const auto t = talker(outside, ctx);
        const auto discovered = outside.writers(topic);
        return t && t->writers.size() == 1 && discovered.size() == 1 && t->writers.front() == *discovered.begin();
      },
      10s);
  const auto ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(listed) << state(outside, ctx, topic);
  std::printf("%s: writer listed under %s and discovered %.0f ms after the outside reader's process started\n",
              distro.c_str(), kKey.c_str(), ms);
  EXPECT_EQ(talker(outside, ctx)->writers.front(), hex(pub->gid()));
  EXPECT_EQ(talker(outside, ctx)->readers, std::vector<std::string>{hex(local->gid())});

  // The outside reader goes; the writer stays, and so does its entry.
  for (int i = 0; i < kSamples; ++i) {
    Reference m;
    omni::test::fill_header(m.stamp(), m.seq(), static_cast<uint64_t>(i));
    m.t(static_cast<double>(i) * 0.0025);  // what mw_peer sub checks
    pub->publish(m);
  }
  EXPECT_EQ(peer.read_line(10s), std::optional<std::string>("ok " + std::to_string(kSamples)));
  ASSERT_EQ(peer.wait_exit(10s), std::optional<int>(0));
  ASSERT_TRUE(omni::test::wait_until([&] { return pub->matched_subscriptions() == 1; }, 10s));  // the local one only
  EXPECT_NE(pub->gid(), Gid{});
  EXPECT_EQ(talker(outside, ctx)->writers, std::vector<std::string>{hex(pub->gid())});

  pub.reset();
  ASSERT_TRUE(omni::test::wait_until(
      [&] { return talker(outside, ctx) && talker(outside, ctx)->writers.empty() && outside.writers(topic).empty(); }, 10s))
      << state(outside, ctx, topic);
  EXPECT_EQ(talker(outside, ctx)->readers, std::vector<std::string>{hex(local->gid())});  // the node stays
  EXPECT_FALSE(outside.undecodable());
  EXPECT_TRUE(outside.record(hex(ctx.gid()))->padding_zero);
}

// An eager writer is listed at once and taken out when its Publisher goes; a Publisher that
// outlives its Context goes quietly (the participant left with its record).
TEST_P(RosGraphWriters, EagerWriterIsListedAtOnceAndTakenOutWhenDeleted) {
  const std::string distro = GetParam();
  std::shared_ptr<omni::core::Publisher<Reference>> survivor;
  Context ctx(options("ros_graph_eager", distro, /*on_demand=*/false));
  OutsideReader outside(ctx.domain_id(), gid_size(distro));
  const std::string topic = omni::test::unique_topic("ros_graph_eager");
  ctx.add_ros_node(kNs, kNode);
  auto pub = ctx.create_publisher<Reference>(topic);
  ctx.add_ros_node_publisher(kNs, kNode, *pub);
  survivor = ctx.create_publisher<Reference>(omni::test::unique_topic("ros_graph_survivor"));
  ctx.add_ros_node_publisher(kNs, kNode, *survivor);
  ASSERT_NE(pub->gid(), Gid{});
  const std::set<std::string> both{hex(pub->gid()), hex(survivor->gid())};
  ASSERT_TRUE(omni::test::wait_until(
      [&] {
        const auto t = talker(outside, ctx);
        return t && std::set<std::string>(t->writers.begin(), t->writers.end()) == both;
      },
      10s))
      << state(outside, ctx, topic);
  pub.reset();
  ASSERT_TRUE(omni::test::wait_until(
      [&] { return talker(outside, ctx) && talker(outside, ctx)->writers == std::vector<std::string>{hex(survivor->gid())}; },
      10s))
      << state(outside, ctx, topic);
}

// Writers created on demand while announcements are held (a container configuring its
// components) are announced with everything else when the hold is released.
TEST_P(RosGraphWriters, OnDemandWritersCreatedWhileHeldAreAnnouncedAtRelease) {
  const std::string distro = GetParam();
  Context ctx(options("ros_graph_held", distro, /*on_demand=*/true));
  OutsideReader outside(ctx.domain_id(), gid_size(distro));
  const std::string topic = omni::test::unique_topic("ros_graph_held");
  ctx.hold_ros_graph_announcements(true);
  ctx.add_ros_node(kNs, kNode);
  auto pub = ctx.create_publisher<Reference>(topic);
  ctx.add_ros_node_publisher(kNs, kNode, *pub);
  Context other(omni::test::test_options("ros_graph_held_sub"));  // another participant, eager
  auto remote = other.create_subscription<Reference>(topic, [](const Reference&, const MessageInfo&) {});
  ASSERT_TRUE(pub->wait_for_subscriptions(1, 10s));  // the writer exists and matched
  ASSERT_NE(pub->gid(), Gid{});
  ASSERT_TRUE(omni::test::wait_until([&] { return outside.matched_info_writers() >= 1; }, 10s));
  EXPECT_EQ(outside.samples(hex(ctx.gid())), 0) << "announced while held";
  ctx.hold_ros_graph_announcements(false);
  ASSERT_TRUE(omni::test::wait_until(
      [&] { return talker(outside, ctx) && talker(outside, ctx)->writers == std::vector<std::string>{hex(pub->gid())}; },
      10s));
  EXPECT_EQ(outside.samples(hex(ctx.gid())), 1);  // one sample for the node and its writer
}

INSTANTIATE_TEST_SUITE_P(Distros, RosGraphWriters, ::testing::Values("humble", "jazzy"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });
