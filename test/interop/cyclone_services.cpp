// Cyclone DDS (the second vendor) discovers the ROS 2 services of a running omni node under
// their rmw_fastrtps names and types: for every service of node NODE, a reader of
// rq/<node>/<srv>Request of type <pkg>::srv::dds_::<Srv>_Request_ and a writer of
// rr/<node>/<srv>Reply of type <pkg>::srv::dds_::<Srv>_Response_, both RELIABLE and VOLATILE,
// plus the node's transition_event writer and /parameter_events.
//
//   cyclone_services NODE TIMEOUT_S       e.g. cyclone_services /omni/controller 20
//
// Prints "CYCLONE SERVICES OK" and exits 0 when every endpoint was seen, else names the
// missing ones and exits 1.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "cyclone_support.hpp"

using namespace omni::test::cyclone;

namespace {
struct Seen {
  std::string type;
  bool reliable = false, volatile_ = false;
};
void collect(dds_entity_t rd, std::map<std::string, Seen>& out) {
  constexpr int kMax = 256;
  void* samples[kMax] = {nullptr};
  dds_sample_info_t infos[kMax];
  const dds_return_t n = dds_read_mask(rd, samples, infos, kMax, kMax, DDS_ALIVE_INSTANCE_STATE);
  check(n, "dds_read_mask");
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    Seen s;
    s.type = ep->type_name;
    dds_reliability_kind_t r;
    dds_duration_t b;
    s.reliable = dds_qget_reliability(ep->qos, &r, &b) && r == DDS_RELIABILITY_RELIABLE;
    dds_durability_kind_t d;
    s.volatile_ = dds_qget_durability(ep->qos, &d) && d == DDS_DURABILITY_VOLATILE;
    out[ep->topic_name] = s;
  }
  if (n > 0) dds_return_loan(rd, samples, n);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: cyclone_services NODE TIMEOUT_S\n");
    return 2;
  }
  const std::string node = argv[1];
  const int timeout_s = std::atoi(argv[2]);
  const char* dom = std::getenv("ROS_DOMAIN_ID");
  const dds_entity_t pp = dds_create_participant(dom ? std::atoi(dom) : 0, nullptr, nullptr);
  check(pp, "dds_create_participant");
  const dds_entity_t subs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  const dds_entity_t pubs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  check(subs, "DCPSSubscription reader");
  check(pubs, "DCPSPublication reader");

  struct Want {
    std::string topic, type;
    bool reader;
  };
  std::vector<Want> want;
  const auto service = [&](const std::string& name, const std::string& pkg, const std::string& srv) {
    want.push_back({"rq" + node + "/" + name + "Request", pkg + "::srv::dds_::" + srv + "_Request_", true});
    want.push_back({"rr" + node + "/" + name + "Reply", pkg + "::srv::dds_::" + srv + "_Response_", false});
  };
  service("describe_parameters", "rcl_interfaces", "DescribeParameters");
  service("get_parameters", "rcl_interfaces", "GetParameters");
  service("get_parameter_types", "rcl_interfaces", "GetParameterTypes");
  service("list_parameters", "rcl_interfaces", "ListParameters");
  service("set_parameters", "rcl_interfaces", "SetParameters");
  service("set_parameters_atomically", "rcl_interfaces", "SetParametersAtomically");
  service("change_state", "lifecycle_msgs", "ChangeState");
  service("get_state", "lifecycle_msgs", "GetState");
  service("get_available_states", "lifecycle_msgs", "GetAvailableStates");
  service("get_available_transitions", "lifecycle_msgs", "GetAvailableTransitions");
  service("get_transition_graph", "lifecycle_msgs", "GetAvailableTransitions");

  std::map<std::string, Seen> readers, writers;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  std::vector<std::string> missing;
  for (;;) {
    collect(subs, readers);
    collect(pubs, writers);
    missing.clear();
    for (const auto& w : want) {
      const auto& m = w.reader ? readers : writers;
      const auto it = m.find(w.topic);
      if (it == m.end()) missing.push_back(w.topic + " (" + (w.reader ? "reader" : "writer") + ", not discovered)");
      else if (it->second.type != w.type) missing.push_back(w.topic + ": type " + it->second.type + ", not " + w.type);
      else if (!it->second.reliable || !it->second.volatile_) missing.push_back(w.topic + ": not RELIABLE VOLATILE");
    }
    // transition_event (volatile writer), /parameter_events.
    if (!writers.count("rt" + node + "/transition_event")) missing.push_back("rt" + node + "/transition_event");
    else if (writers["rt" + node + "/transition_event"].type != "lifecycle_msgs::msg::dds_::TransitionEvent_")
      missing.push_back("transition_event type " + writers["rt" + node + "/transition_event"].type);
    if (!writers.count("rt/parameter_events")) missing.push_back("rt/parameter_events");
    else if (writers["rt/parameter_events"].type != "rcl_interfaces::msg::dds_::ParameterEvent_")
      missing.push_back("parameter_events type " + writers["rt/parameter_events"].type);
    if (missing.empty() || std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (const auto& m : missing) fail(m);
  dds_delete(pp);
  if (failures == 0) std::printf("CYCLONE SERVICES OK: %zu service endpoints of %s\n", want.size(), node.c_str());
  return failures == 0 ? 0 : 1;
}
