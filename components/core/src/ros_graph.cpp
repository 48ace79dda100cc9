// ROS 2 graph presence: the ros_discovery_info topic (rmw_dds_common).
//
// ROS 2 does not learn node names from DDS discovery: every rmw (rmw_fastrtps,
// rmw_cyclonedds, rmw_connextdds) publishes one
// rmw_dds_common/msg/ParticipantEntitiesInfo per participant on the DDS topic
// "ros_discovery_info" (no rt/ prefix), and `ros2 node list` / `ros2 node info`
// read it. The message, as rmw_dds_common defines it:
//
//   Gid.msg                      Humble (and Foxy/Galactic): char[24] data
//                                Iron, Jazzy and later:      char[16] data
//   NodeEntitiesInfo.msg         string<=256 node_namespace
//                                string<=256 node_name
//                                Gid[] reader_gid_seq
//                                Gid[] writer_gid_seq
//   ParticipantEntitiesInfo.msg  Gid gid
//                                NodeEntitiesInfo[] node_entities_info_seq
//
// The type name is the same in every distribution but the Gid size is not, so
// the layout is chosen at run time (ContextOptions::ros_distro) and the sample
// is serialised here by hand (plain XCDR1, little endian) rather than through
// two fastddsgen types with clashing C++ names. A Gid carries the 16 GUID
// bytes (prefix + entity id), zero-padded to 24 in Humble, which is what
// rmw_fastrtps and rmw_cyclonedds put there.
//
// QoS as the rmw layers use for it: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, so
// a ROS 2 tool that starts later still gets the current state.
#include <algorithm>
#include <map>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "transport_impl.hpp"

namespace omni::core {
namespace detail {

namespace {

constexpr const char* kTopic = "ros_discovery_info";
constexpr const char* kTypeName = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
// Bound of one sample: a robot of the fleet (4 nodes, 21 endpoints: Humble's 24-byte Gids)
// takes ~0.75 KiB, so the old 64 KiB bound held 87 robots and a container of 1000 takes
// ~750 KiB. The type is unbounded to Fast DDS (getSerializedSizeProvider); announce()
// refuses larger samples.
constexpr uint32_t kMaxSample = 8 * 1024 * 1024;

// The sample is kept already serialised (encapsulation header included).
class ParticipantEntitiesInfoType : public dds::TopicDataType {
 public:
  ParticipantEntitiesInfoType() {
    setName(kTypeName);
    m_typeSize = kMaxSample;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<const std::vector<uint8_t>*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<uint32_t>(bytes.size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    auto& bytes = *static_cast<std::vector<uint8_t>*>(data);
    bytes.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto size = static_cast<uint32_t>(static_cast<const std::vector<uint8_t>*>(data)->size());
    return [size] { return size; };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

// XCDR1 little endian; alignment counts from after the 4-byte header.
class CdrWriter {
 public:
  CdrWriter() : b_{0x00, 0x01, 0x00, 0x00} {}  // CDR_LE, options 0
  void u32(uint32_t v) {
    while ((b_.size() - 4) % 4 != 0) b_.push_back(0);
    for (int i = 0; i < 4; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void string(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void gid(const Gid& g, size_t size) {
    // The GUID bytes, zero-padded to `size` (Humble: 16 GUID bytes + 8 zero bytes). Resize
    // and copy: GCC 12 warned (-Warray-bounds, falsely) about the two inserts this was.
    const size_t at = b_.size();
    b_.resize(at + std::max(size, g.size()), 0);
    std::copy(g.begin(), g.end(), b_.begin() + static_cast<std::ptrdiff_t>(at));
  }
  std::vector<uint8_t>& bytes() { return b_; }

 private:
  std::vector<uint8_t> b_;
};

}  // namespace

std::string resolve_ros_distro(const std::string& requested) {
  std::string d = requested;
  if (d.empty()) {
    if (const char* e = std::getenv("OMNI_ROS_DISTRO"); e != nullptr && *e != '\0') {
      d = e;
    } else if (const char* r = std::getenv("ROS_DISTRO"); r != nullptr && *r != '\0') {
      // A sourced ROS 2 environment names its distribution; follow it when known.
      const std::string rd = r;
      if (rd == "foxy" || rd == "galactic" || rd == "humble") d = "humble";
      if (rd == "iron" || rd == "jazzy" || rd == "kilted" || rd == "rolling") d = "jazzy";
    }
  }
  if (d.empty()) return "humble";
  if (d == "humble" || d == "jazzy" || d == "off") return d;
  throw std::invalid_argument("omni::core: ros_distro / OMNI_ROS_DISTRO must be humble, jazzy or off, not '" + d +
                              "'");
}

class RosGraph : public EndpointBase {
 public:
  // entity_mutex must be held.
  RosGraph(ContextCore& core, size_t gid_size) : core_(core), gid_size_(gid_size) {
    if (core_.participant == nullptr) throw std::logic_error("omni::core: Context already destroyed");
    TopicEntry& entry = core_.acquire_topic_locked(kTopic, dds::TypeSupport(new ParticipantEntitiesInfoType()));
    QosProfile qos;
    qos.reliability = QosProfile::Reliability::Reliable;
    qos.durability = QosProfile::Durability::TransientLocal;
    qos.depth = 1;
    writer_ = core_.publisher->create_datawriter(entry.topic, make_writer_qos(core_.publisher, qos));
    if (writer_ == nullptr) {
      core_.release_topic_locked(kTopic);
      throw std::runtime_error("omni::core: cannot create the ros_discovery_info DataWriter");
    }
    participant_gid_ = gid_of(core_.participant->guid());
    core_.endpoints.insert(this);
  }

  void detach_locked() override {
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return;
    core_.publisher->delete_datawriter(writer_);
    writer_ = nullptr;
    core_.release_topic_locked(kTopic);
  }

  // All with ContextCore::ros_graph_mutex held.
  void add_node(const std::string& ns, const std::string& name) {
    node(ns, name);
    announce();
  }
  void add_endpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_writer) {
    record(ns, name, gid, is_writer, /*listed=*/true);
    announce();
  }
  // Node (ns, name) exists in the record; true if it did not.
  bool ensure_node(const std::string& ns, const std::string& name) {
    const size_t before = nodes_.size();
    node(ns, name);
    return nodes_.size() != before;
  }
  // The record only (announce() publishes it): `gid` in or out of the node's readers or
  // writers. True if that changed anything. A node stays listed when its last endpoint
  // goes: it is still a node.
  bool record(const std::string& ns, const std::string& name, const Gid& gid, bool is_writer, bool listed) {
    NodeInfo& n = node(ns, name);
    auto& list = is_writer ? n.writers : n.readers;
    const auto at = std::find(list.begin(), list.end(), gid);
    if (listed == (at != list.end())) return false;
    if (listed) {
      list.push_back(gid);
    } else {
      list.erase(at);
    }
    return true;
  }
  void hold(bool on) {
    held_ = on;
    if (!on && pending_) announce();
  }

  void announce() {
    if (held_) {
      pending_ = true;
      return;
    }
    pending_ = false;
    CdrWriter w;
    w.gid(participant_gid_, gid_size_);
    w.u32(static_cast<uint32_t>(nodes_.size()));
    for (const auto& n : nodes_) {
      w.string(n.ns);
      w.string(n.name);
      w.u32(static_cast<uint32_t>(n.readers.size()));
      for (const auto& g : n.readers) w.gid(g, gid_size_);
      w.u32(static_cast<uint32_t>(n.writers.size()));
      for (const auto& g : n.writers) w.gid(g, gid_size_);
    }
    if (w.bytes().size() > kMaxSample)
      throw std::length_error("omni::core: ros_discovery_info sample exceeds " + std::to_string(kMaxSample) + " bytes");
    std::lock_guard<std::mutex> wl(write_mutex_);
    if (writer_ == nullptr) return;
    writer_->write(&w.bytes());
  }

 private:
  struct NodeInfo {
    std::string ns, name;
    std::vector<Gid> readers, writers;
  };
  NodeInfo& node(const std::string& ns, const std::string& name) {
    // ROS 2 spells the root namespace "/".
    const std::string n = ns.empty() ? "/" : ns;
    const auto key = std::make_pair(n, name);
    const auto found = index_.find(key);
    if (found != index_.end()) return nodes_[found->second];
    index_.emplace(key, nodes_.size());
    nodes_.push_back(NodeInfo{n, name, {}, {}});
    return nodes_.back();
  }

  ContextCore& core_;  // owns this object
  const size_t gid_size_;
  Gid participant_gid_{};
  std::mutex write_mutex_;
  dds::DataWriter* writer_ = nullptr;
  std::vector<NodeInfo> nodes_;
  std::map<std::pair<std::string, std::string>, size_t> index_;  // (ns, name) -> nodes_ index
  bool held_ = false, pending_ = false;
};

namespace {
// Returns the graph (creating its writer on first use) or nullptr when "off".
RosGraph* ros_graph_locked(ContextCore& core) {
  if (core.ros_distro == "off") return nullptr;
  if (!core.ros_graph) {
    std::lock_guard<std::mutex> lk(core.entity_mutex);
    core.ros_graph = std::make_shared<RosGraph>(core, core.ros_distro == "humble" ? 24 : 16);
  }
  return core.ros_graph.get();
}
}  // namespace

bool ContextCore::ros_graph_ensure_locked() { return ros_graph_locked(*this) != nullptr; }

bool ContextCore::ros_graph_node_locked(const std::string& ns, const std::string& name) {
  return ros_graph && ros_graph->ensure_node(ns, name);
}

bool ContextCore::ros_graph_record_locked(const std::string& ns, const std::string& name, const Gid& gid,
                                          bool is_writer, bool listed) {
  return ros_graph && ros_graph->record(ns, name, gid, is_writer, listed);
}

void ContextCore::ros_graph_announce_locked() {
  if (ros_graph) ros_graph->announce();
}

}  // namespace detail

void Context::add_ros_node(const std::string& ns, const std::string& name) {
  std::lock_guard<std::mutex> lk(core_->ros_graph_mutex);
  if (auto* g = detail::ros_graph_locked(*core_)) g->add_node(ns, name);
}

void Context::add_ros_node_endpoint(const std::string& ns, const std::string& name, const Gid& gid, bool is_writer) {
  if (gid == Gid{}) return;  // no DDS entity (a Publisher's writer on demand: add_ros_node_publisher)
  std::lock_guard<std::mutex> lk(core_->ros_graph_mutex);
  if (auto* g = detail::ros_graph_locked(*core_)) g->add_endpoint(ns, name, gid, is_writer);
}

void Context::hold_ros_graph_announcements(bool hold) {
  std::lock_guard<std::mutex> lk(core_->ros_graph_mutex);
  if (auto* g = detail::ros_graph_locked(*core_)) g->hold(hold);
}

std::string Context::ros_distro() const { return core_->ros_distro; }

Gid Context::gid() const {
  std::lock_guard<std::mutex> lk(core_->entity_mutex);
  if (core_->participant == nullptr) return Gid{};
  return detail::gid_of(core_->participant->guid());
}

// Publisher<T>::gid / Subscription<T>::gid for every wire type (the class
// templates themselves are instantiated in message_types.cpp).
template <class T>
Gid Publisher<T>::gid() const {
  return impl_->gid();
}
template <class T>
Gid Subscription<T>::gid() const {
  return impl_->gid();
}
#define OMNI_CORE_INSTANTIATE_GID(pkg, Type)               \
  template Gid Publisher<pkg::msg::Type>::gid() const; \
  template Gid Subscription<pkg::msg::Type>::gid() const;
OMNI_CORE_MESSAGE_TYPES(OMNI_CORE_INSTANTIATE_GID)
#undef OMNI_CORE_INSTANTIATE_GID

}  // namespace omni::core
