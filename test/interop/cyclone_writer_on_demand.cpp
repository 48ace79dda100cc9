// Writers on demand as ROS 2 sees them, from a second DDS implementation: a Cyclone DDS
// participant reads "ros_discovery_info" (rmw_dds_common/msg/ParticipantEntitiesInfo, idlc
// types from test/interop/rmw_dds_common_<distro>/) and DDS discovery itself (the builtin
// topics DCPSPublication and DCPSSubscription) while a graph runs with
// OMNI_DDS_WRITERS=on_demand.
//
// usage: cyclone_writer_on_demand NAMESPACE TOPIC NODE [NODE...]   (built per GID_SIZE)
//   TOPIC is relative to NAMESPACE (reference: rt/<ns>/reference); the first NODE
//   publishes it.
//
// 1. Before any outside reader of TOPIC: the graph's record (the participant whose
//    ros_discovery_info lists <ns>/NODE) lists every NODE and settles; there is no DDS
//    writer of TOPIC, and the record's gids are exactly the DDS endpoints that discovery
//    reports for that participant (ros_discovery_info's own writer aside).
// 2. This process subscribes to TOPIC. Within 10 s, discovery reports the graph's writer
//    of it, and ros_discovery_info lists that GUID as a writer of the first NODE (of no
//    other node), with the record again equal to discovery.
// 3. A /clock reader lets the lockstep graph run (lockstep.min_clock_subscribers = 2); the
//    program ends once a clock sample came and the graph has left.
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "omni_msgs/msg/Reference.h"
#include "cyclone_support.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "rosgraph_msgs/msg/Clock.h"

#ifndef GID_SIZE
#error "GID_SIZE (24 Humble, 16 Jazzy) must be defined"
#endif

namespace {
using Clock = std::chrono::steady_clock;
using omni::test::cyclone::check;
using omni::test::cyclone::fail;
using omni::test::cyclone::failures;
using omni::test::cyclone::hex;
using omni::test::cyclone::reader;
std::string joined(const std::set<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s.empty() ? "(none)" : s;
}
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }


// What DDS discovery reports: the alive endpoints of a builtin topic (DCPSPublication or
// DCPSSubscription), GUID -> (participant GUID, topic).
struct Endpoint {
  std::string participant, topic;
};
std::map<std::string, Endpoint> alive_endpoints(dds_entity_t builtin_rd) {
  std::map<std::string, Endpoint> out;
  constexpr int kMax = 512;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  const dds_return_t n = dds_read_mask(builtin_rd, samples, infos, kMax, kMax, DDS_ALIVE_INSTANCE_STATE);
  check(n, "dds_read_mask (builtin topic)");
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    out[hex(ep->key.v, 16)] = Endpoint{hex(ep->participant_key.v, 16), ep->topic_name};
  }
  if (n > 0) dds_return_loan(builtin_rd, samples, n);
  return out;
}

// The latest ros_discovery_info record of one participant: its nodes' reader and writer
// gids (the 16 GUID bytes, hex).
struct NodeData {
  std::set<std::string> readers, writers;
};
struct Record {
  std::map<std::string, NodeData> nodes;  // node name (NAMESPACE only)
  std::set<std::string> all_readers, all_writers;  // of every node, any namespace
  bool padding_ok = true;
  int samples = 0;
  Clock::time_point last_sample{};
};

class Graph {
 public:
  Graph(dds_entity_t info_rd, std::string ns, std::string first_node)
      : info_rd_(info_rd), ns_(std::move(ns)), first_node_(std::move(first_node)) {}

  // Takes the new samples; true if one of the graph's came.
  bool take() {
    bool got = false;
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    for (;;) {
      const dds_return_t n = dds_take(info_rd_, samples, infos, 16, 16);
      check(n, "dds_take");
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(samples[i]);
        static_assert(sizeof(m->gid.data) == GID_SIZE, "Gid size of this build");
        const std::string participant = hex(m->gid.data, 16);
        Record r;
        for (size_t b = 16; b < GID_SIZE; ++b) r.padding_ok = r.padding_ok && m->gid.data[b] == 0;
        bool lists_first = false;
        for (uint32_t k = 0; k < m->node_entities_info_seq._length; ++k) {
          const auto& node = m->node_entities_info_seq._buffer[k];
          const bool ours = ns_ == node.node_namespace;
          lists_first = lists_first || (ours && first_node_ == node.node_name);
          NodeData* d = ours ? &r.nodes[node.node_name] : nullptr;
          for (auto [seq, is_writer] : {std::make_pair(&node.reader_gid_seq, false), std::make_pair(&node.writer_gid_seq, true)})
            for (uint32_t g = 0; g < seq->_length; ++g) {
              const std::string gid = hex(seq->_buffer[g].data, 16);
              for (size_t b = 16; b < GID_SIZE; ++b) r.padding_ok = r.padding_ok && seq->_buffer[g].data[b] == 0;
              (is_writer ? r.all_writers : r.all_readers).insert(gid);
              if (d) (is_writer ? d->writers : d->readers).insert(gid);
            }
        }
        if (participant_.empty() && lists_first) participant_ = participant;  // the graph
        if (participant != participant_) continue;  // another participant on the domain
        r.samples = record_.samples + 1;
        r.last_sample = Clock::now();
        record_ = std::move(r);
        got = true;
      }
      if (n > 0) dds_return_loan(info_rd_, samples, n);
      if (n < 16) return got;
    }
  }
  const std::string& participant() const { return participant_; }
  const Record& record() const { return record_; }

 private:
  dds_entity_t info_rd_;
  std::string ns_, first_node_;
  std::string participant_;  // GUID (hex) of the graph's participant, once known
  Record record_;
};

// "" if the graph's record lists exactly the endpoints that discovery reports for its
// participant (ros_discovery_info's own writer aside), else what differs.
std::string difference(const Graph& graph, dds_entity_t pubs_rd, dds_entity_t subs_rd) {
  std::string out;
  for (auto [rd, listed, what] : {std::make_tuple(pubs_rd, &graph.record().all_writers, "writers"),
                                  std::make_tuple(subs_rd, &graph.record().all_readers, "readers")}) {
    std::set<std::string> discovered;
    for (const auto& [guid, ep] : alive_endpoints(rd))
      if (ep.participant == graph.participant() && ep.topic != "ros_discovery_info") discovered.insert(guid);
    if (discovered == *listed) continue;
    std::set<std::string> only_listed, only_discovered;
    for (const auto& g : *listed)
      if (!discovered.count(g)) only_listed.insert(g);
    for (const auto& g : discovered)
      if (!listed->count(g)) only_discovered.insert(g);
    out += std::string(what) + " listed, not discovered: " + joined(only_listed) + "; discovered, not listed: " +
           joined(only_discovered) + ". ";
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s NAMESPACE TOPIC NODE [NODE...]\n", argv[0]);
    return 2;
  }
  const std::string ns = argv[1];
  const std::string topic = "rt" + ns + "/" + argv[2];
  const std::string node = argv[3];
  const std::set<std::string> expected(argv + 3, argv + argc);
  const char* dom = std::getenv("ROS_DOMAIN_ID");
  const dds_entity_t pp = dds_create_participant(dom ? std::atoi(dom) : 0, nullptr, nullptr);
  check(pp, "dds_create_participant");
  const dds_entity_t info_rd =
      reader(pp, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", true, true);
  const dds_entity_t pubs_rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  check(pubs_rd, "DCPSPublication reader");
  const dds_entity_t subs_rd = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  check(subs_rd, "DCPSSubscription reader");
  Graph graph(info_rd, ns, node);
  auto writers_of_topic = [&] {
    std::set<std::string> out;
    for (const auto& [guid, ep] : alive_endpoints(pubs_rd))
      if (ep.participant == graph.participant() && ep.topic == topic) out.insert(guid);
    return out;
  };

  // 1. Before any outside reader of the topic.
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::seconds(20);
  std::string diff = "no record yet";
  for (;;) {
    graph.take();
    bool have_all = !graph.participant().empty();
    for (const auto& e : expected) have_all = have_all && graph.record().nodes.count(e);
    const bool settled = have_all && Clock::now() - graph.record().last_sample > std::chrono::milliseconds(500);
    if (settled && (diff = difference(graph, pubs_rd, subs_rd)).empty()) break;
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "ERROR: no settled ros_discovery_info record listing every node in 20 s, or it never "
                           "matched discovery: %s\n", diff.c_str());
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("graph participant %s: %d ros_discovery_info samples before any outside reader\n",
              graph.participant().c_str(), graph.record().samples);
  for (const auto& [name, d] : graph.record().nodes)
    std::printf("  node %s/%s: %zu readers, %zu writers\n", ns.c_str(), name.c_str(), d.readers.size(),
                d.writers.size());
  if (!writers_of_topic().empty()) fail("a DDS writer of " + topic + " exists before any outside reader: " + joined(writers_of_topic()));

  // 2. Subscribe: the writer comes, and its node's entry lists it.
  const int samples_before = graph.record().samples;
  const auto t0 = Clock::now();
  const dds_entity_t topic_rd = reader(pp, &omni_msgs_msg_dds__Reference__desc, topic.c_str(), false, false);
  std::optional<double> discovered_ms, listed_ms;
  std::string writer;
  const auto bound = t0 + std::chrono::seconds(10);
  for (;;) {
    graph.take();
    const auto writers = writers_of_topic();
    if (!discovered_ms && !writers.empty()) discovered_ms = ms_since(t0);
    if (writers.size() > 1) {
      fail("the graph has more than one writer of " + topic + ": " + joined(writers));
      break;
    }
    if (writers.size() == 1) writer = *writers.begin();
    const auto& nodes = graph.record().nodes;
    const bool listed = !writer.empty() && nodes.count(node) && nodes.at(node).writers.count(writer);
    if (listed && !listed_ms) listed_ms = ms_since(t0);
    if (listed && (diff = difference(graph, pubs_rd, subs_rd)).empty()) break;
    if (Clock::now() > bound) {
      const std::string seen = discovered_ms ? writer + " (after " + std::to_string(*discovered_ms) + " ms)" : "none";
      fail("within 10 s of subscribing to " + topic + ": writer in DDS discovery " + seen + "; writers of " + ns +
           "/" + node + " in ros_discovery_info " +
           (nodes.count(node) ? joined(nodes.at(node).writers) : std::string("(node not listed)")) + "; " + diff);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (listed_ms) {
    std::printf("writer %s of %s: in DDS discovery after %.1f ms, in ros_discovery_info under %s/%s after %.1f ms "
                "(%d new samples)\n",
                writer.c_str(), topic.c_str(), *discovered_ms, ns.c_str(), node.c_str(), *listed_ms,
                graph.record().samples - samples_before);
    for (const auto& [name, d] : graph.record().nodes)
      if (name != node && d.writers.count(writer)) fail("writer " + writer + " is also listed under " + name);
  }
  if (!graph.record().padding_ok) fail("a 24-byte Gid is not zero-padded after the 16 GUID bytes");

  // 3. Let the lockstep graph run (its plant waits for this /clock reader) and end.
  const dds_entity_t clock_rd = reader(pp, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", false, false);
  bool clock_seen = false;
  for (const auto clock_deadline = Clock::now() + std::chrono::seconds(20); !clock_seen && Clock::now() < clock_deadline;) {
    void* samples[1] = {nullptr};
    dds_sample_info_t infos[1];
    const dds_return_t n = dds_take(clock_rd, samples, infos, 1, 1);
    check(n, "dds_take (clock)");
    clock_seen = n > 0 && infos[0].valid_data;
    if (n > 0) dds_return_loan(clock_rd, samples, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!clock_seen) fail("no /clock sample within 20 s of subscribing (the graph did not run)");
  // Stay (and acknowledge) until the graph has left: its publishers wait for every remote
  // reader's acknowledgments at the end of the run, and a reader that vanished mid-run keeps
  // them waiting for their 2 s timeout.
  auto graph_alive = [&] {
    for (const auto& [guid, ep] : alive_endpoints(pubs_rd))
      if (ep.participant == graph.participant()) return true;
    return false;
  };
  for (const auto end_deadline = Clock::now() + std::chrono::seconds(20); clock_seen && graph_alive() && Clock::now() < end_deadline;)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  (void)topic_rd;
  dds_delete(pp);
  if (failures) return 1;
  std::printf("ros_discovery_info (%d-byte Gid) lists the on-demand writer of %s under %s/%s\n", GID_SIZE,
              topic.c_str(), ns.c_str(), node.c_str());
  return 0;
}
