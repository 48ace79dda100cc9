// ROS 2 graph presence, checked from a second DDS implementation: a Cyclone
// DDS reader of "ros_discovery_info" (rmw_dds_common/msg/ParticipantEntitiesInfo,
// idlc types from test/interop/rmw_dds_common_<distro>/, the layout ROS 2
// <distro> uses) decodes what the omni graph announces, as `ros2 node list`
// would, and checks it against what DDS discovery itself reports.
//
// usage: cyclone_ros_graph NAMESPACE NODE... (built once per Gid size: GID_SIZE)
//
// 1. waits for the graph's ros_discovery_info and rt/<ns>/wheel_command writers;
// 2. creates a /clock reader, which the lockstep plant waits for
//    (lockstep.min_clock_subscribers = 2), so the graph stays up until then;
// 3. takes ParticipantEntitiesInfo samples until the graph's announcements
//    settle with every NODE listed, then checks the last one:
//    - the participant gid is the GUID of the participant that wrote it
//      (and, for 24-byte Gids, zero-padded),
//    - the controller node's writer gids include the GUID of the
//      wheel_command writer that Cyclone discovered,
//    - every node's gids carry that participant's GUID prefix.
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "omni_msgs/msg/WheelCommand.h"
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
// GUIDs of the writers matched to `rd`, with their participants' GUIDs.
std::map<std::string, std::string> matched_writers(dds_entity_t rd) {
  std::map<std::string, std::string> out;
  dds_instance_handle_t hs[64];
  const dds_return_t n = dds_get_matched_publications(rd, hs, 64);
  for (dds_return_t i = 0; i < n; ++i) {
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(rd, hs[i]);
    if (!ep) continue;
    out[hex(ep->key.v, 16)] = hex(ep->participant_key.v, 16);
    dds_builtintopic_free_endpoint(ep);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s NAMESPACE NODE...\n", argv[0]);
    return 2;
  }
  const std::string ns = argv[1];
  const std::set<std::string> expected(argv + 2, argv + argc);
  const char* dom = std::getenv("ROS_DOMAIN_ID");
  const dds_entity_t pp = dds_create_participant(dom ? std::atoi(dom) : 0, nullptr, nullptr);
  check(pp, "dds_create_participant");
  const dds_entity_t info_rd =
      reader(pp, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, "ros_discovery_info", true);
  const std::string cmd_topic = "rt" + ns + "/wheel_command";
  const dds_entity_t cmd_rd = reader(pp, &omni_msgs_msg_dds__WheelCommand__desc, cmd_topic.c_str(), false);

  const auto deadline = Clock::now() + std::chrono::seconds(20);
  std::map<std::string, std::string> cmd_writers;
  while ((cmd_writers = matched_writers(cmd_rd)).empty() || matched_writers(info_rd).empty()) {
    if (Clock::now() > deadline) {
      std::fprintf(stderr, "ERROR: graph writers (ros_discovery_info, %s) not discovered in 20 s\n", cmd_topic.c_str());
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  reader(pp, &rosgraph_msgs_msg_dds__Clock__desc, "rt/clock", false);  // lets the lockstep graph start

  // Participant GUID (hex) of the graph = the participant of its wheel_command writer.
  const std::string graph_participant = cmd_writers.begin()->second;
  const std::string cmd_writer_gid = cmd_writers.begin()->first;
  std::printf("graph participant %s, %s writer %s\n", graph_participant.c_str(), cmd_topic.c_str(),
              cmd_writer_gid.c_str());

  // Announcements come one per change while the graph configures; the last
  // one (nothing new for 500 ms once every node is listed) is the graph.
  struct NodeData {
    std::vector<std::string> readers, writers;
  };
  std::map<std::string, NodeData> latest;
  bool have_all = false, padding_ok = true;
  auto last_sample = Clock::now();
  while (Clock::now() < deadline && !(have_all && Clock::now() - last_sample > std::chrono::milliseconds(500))) {
    void* samples[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(info_rd, samples, infos, 16, 16);
    check(n, "dds_take");
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(samples[i]);
      static_assert(sizeof(m->gid.data) == GID_SIZE, "Gid size of this build");
      if (hex(m->gid.data, 16) != graph_participant) continue;  // another participant on the domain
      for (size_t b = 16; b < GID_SIZE; ++b) padding_ok = padding_ok && m->gid.data[b] == 0;
      latest.clear();
      for (uint32_t k = 0; k < m->node_entities_info_seq._length; ++k) {
        const auto& node = m->node_entities_info_seq._buffer[k];
        if (ns != node.node_namespace) continue;
        NodeData& d = latest[node.node_name];
        for (auto [seq, out] : {std::make_pair(&node.reader_gid_seq, &d.readers),
                                std::make_pair(&node.writer_gid_seq, &d.writers)})
          for (uint32_t g = 0; g < seq->_length; ++g) {
            out->push_back(hex(seq->_buffer[g].data, 16));
            for (size_t b = 16; b < GID_SIZE; ++b) padding_ok = padding_ok && seq->_buffer[g].data[b] == 0;
          }
      }
      have_all = true;
      for (const auto& e : expected) have_all = have_all && latest.count(e);
      last_sample = Clock::now();
      std::printf("ros_discovery_info from %s: %u nodes\n", graph_participant.c_str(),
                  m->node_entities_info_seq._length);
    }
    if (n > 0) dds_return_loan(info_rd, samples, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!have_all) fail("no ros_discovery_info sample of the graph listed every expected node within 20 s");
  if (!padding_ok) fail("a 24-byte Gid is not zero-padded after the 16 GUID bytes");
  bool found_cmd_writer = false;
  for (const auto& [name, d] : latest) {
    std::printf("  node %s/%s: %zu readers, %zu writers\n", ns.c_str(), name.c_str(), d.readers.size(),
                d.writers.size());
    if (expected.count(name) && d.readers.empty() && d.writers.empty()) fail(name + " lists no endpoint");
    for (const auto* list : {&d.readers, &d.writers})
      for (const auto& gid : *list)
        if (gid.compare(0, 24, graph_participant, 0, 24) != 0)
          fail(name + ": gid " + gid + " is not of the graph participant");
    if (name == "controller")
      for (const auto& gid : d.writers) found_cmd_writer = found_cmd_writer || gid == cmd_writer_gid;
  }
  if (expected.count("controller") && !found_cmd_writer)
    fail("controller's writer gids lack the discovered " + cmd_topic + " writer " + cmd_writer_gid);
  dds_delete(pp);
  if (failures) return 1;
  std::printf("ros_discovery_info (%d-byte Gid) lists every node of %s\n", GID_SIZE, ns.c_str());
  return 0;
}
