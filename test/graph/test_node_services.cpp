// The ROS 2 parameter and lifecycle services of a running container, called by a client
// written directly on Fast DDS's DataWriter/DataReader API (not through the project's
// middleware): requests laid out as rmw_fastrtps_cpp lays them out (rq/<node>/<srv>Request,
// rr/<node>/<srv>Reply, <pkg>::srv::dds_::<Srv>_Request_, the client's reply reader GUID
// in the request's related sample identity), and the replies checked for their correlation
// ({that GUID, the request's sequence number}) and their contents.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/rtps/common/WriteParams.h>

#include "../support/child.hpp"
#include "../support/run_command.hpp"
#include "graph_env.hpp"
#include "lifecycle_msgs/srv/ChangeStatePubSubTypes.h"
#include "lifecycle_msgs/srv/GetAvailableStatesPubSubTypes.h"
#include "lifecycle_msgs/srv/GetAvailableTransitionsPubSubTypes.h"
#include "lifecycle_msgs/srv/GetStatePubSubTypes.h"
#include "rcl_interfaces/msg/ParameterType.h"
#include "rcl_interfaces/srv/DescribeParametersPubSubTypes.h"
#include "rcl_interfaces/srv/GetParameterTypesPubSubTypes.h"
#include "rcl_interfaces/srv/GetParametersPubSubTypes.h"
#include "rcl_interfaces/srv/ListParametersPubSubTypes.h"
#include "rcl_interfaces/srv/SetParametersAtomicallyPubSubTypes.h"
#include "rcl_interfaces/srv/SetParametersPubSubTypes.h"
#include "omni/core/service.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using namespace std::chrono_literals;
using omni::test::Child;
namespace PT = rcl_interfaces::msg::ParameterType_Constants;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";

int64_t seq_of(const rtps::SequenceNumber_t& s) { return (static_cast<int64_t>(s.high) << 32) | s.low; }

fdds::DomainParticipant* raw_participant() {
  static fdds::DomainParticipant* p = [] {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    f->load_XML_profiles_file(OMNI_LOOPBACK_PROFILE);
    fdds::DomainParticipantQos q;
    f->get_default_participant_qos(q);
    q.name("raw_service_client");
    return f->create_participant(omni::test::claim_domain(), q);
  }();
  return p;
}

// One service client on raw Fast DDS. `name_reader` false: the request's related sample
// identity is left unknown (a client that names no reader), so the service must answer to
// the request writer's GUID.
template <class ReqType, class RespType, class Req, class Resp>
class RawClient : public fdds::DataReaderListener, public fdds::DataWriterListener {
 public:
  RawClient(const std::string& service, bool name_reader = true) : name_reader_(name_reader) {
    auto* p = raw_participant();
    fdds::TypeSupport rq(new ReqType()), rs(new RespType());
    rq.register_type(p);
    rs.register_type(p);
    const std::string rq_name = "rq" + service + "Request", rr_name = "rr" + service + "Reply";
    rq_topic_ = p->find_topic(rq_name, eprosima::fastrtps::Duration_t(0, 0));
    if (!rq_topic_) rq_topic_ = p->create_topic(rq_name, rq.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    rr_topic_ = p->find_topic(rr_name, eprosima::fastrtps::Duration_t(0, 0));
    if (!rr_topic_) rr_topic_ = p->create_topic(rr_name, rs.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    pub_ = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    // rmw_qos_profile_services_default: RELIABLE, VOLATILE, KEEP_LAST 10.
    fdds::DataWriterQos wq = pub_->get_default_datawriter_qos();
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 10;
    wq.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    fdds::DataReaderQos rqos = sub_->get_default_datareader_qos();
    rqos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rqos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    rqos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rqos.history().depth = 10;
    rqos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    reader_ = sub_->create_datareader(rr_topic_, rqos, this);
    writer_ = pub_->create_datawriter(rq_topic_, wq, this);
  }
  ~RawClient() override {
    sub_->delete_datareader(reader_);
    pub_->delete_datawriter(writer_);
    raw_participant()->delete_subscriber(sub_);
    raw_participant()->delete_publisher(pub_);
  }
  bool wait_matched(std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lk(m_);
    return cv_.wait_for(lk, t, [&] { return w_matched_ > 0 && r_matched_ > 0; });
  }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    std::lock_guard<std::mutex> lk(m_);
    w_matched_ = s.current_count;
    cv_.notify_all();
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    std::lock_guard<std::mutex> lk(m_);
    r_matched_ = s.current_count;
    cv_.notify_all();
  }
  void on_data_available(fdds::DataReader* r) override {
    Resp resp;
    fdds::SampleInfo info;
    while (r->take_next_sample(&resp, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lk(m_);
      replies_.push_back({resp, info.related_sample_identity});
      cv_.notify_all();
    }
  }
  // Sends and waits for the reply addressed to this request; checks its correlation.
  Resp call(const Req& req, std::chrono::milliseconds t = 5s) {
    rtps::WriteParams wp;
    if (name_reader_) wp.related_sample_identity().writer_guid() = reader_->guid();
    EXPECT_TRUE(writer_->write(const_cast<Req*>(&req), wp));
    const int64_t seq = seq_of(wp.sample_identity().sequence_number());
    const rtps::GUID_t expect = name_reader_ ? reader_->guid() : writer_->guid();
    EXPECT_EQ(wp.sample_identity().writer_guid(), writer_->guid());
    std::unique_lock<std::mutex> lk(m_);
    Resp out;
    const bool got = cv_.wait_for(lk, t, [&] {
      for (auto it = replies_.begin(); it != replies_.end(); ++it)
        if (seq_of(it->second.sequence_number()) == seq) {
          EXPECT_EQ(it->second.writer_guid(), expect) << "the reply names another endpoint than this client's";
          out = it->first;
          replies_.erase(it);
          return true;
        }
      return false;
    });
    EXPECT_TRUE(got) << "no reply to request " << seq;
    return out;
  }

 private:
  bool name_reader_;
  fdds::Topic* rq_topic_ = nullptr;
  fdds::Topic* rr_topic_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::mutex m_;
  std::condition_variable cv_;
  int w_matched_ = 0, r_matched_ = 0;
  std::vector<std::pair<Resp, rtps::SampleIdentity>> replies_;
};

#define OMNI_RAW_CLIENT(pkg, Srv)                                                                            \
  using Srv##Client = RawClient<pkg::srv::Srv##_RequestPubSubType, pkg::srv::Srv##_ResponsePubSubType,     \
                                pkg::srv::Srv##_Request, pkg::srv::Srv##_Response>;
OMNI_RAW_CLIENT(rcl_interfaces, GetParameters)
OMNI_RAW_CLIENT(rcl_interfaces, SetParameters)
OMNI_RAW_CLIENT(rcl_interfaces, SetParametersAtomically)
OMNI_RAW_CLIENT(rcl_interfaces, ListParameters)
OMNI_RAW_CLIENT(rcl_interfaces, DescribeParameters)
OMNI_RAW_CLIENT(rcl_interfaces, GetParameterTypes)
OMNI_RAW_CLIENT(lifecycle_msgs, ChangeState)
OMNI_RAW_CLIENT(lifecycle_msgs, GetState)
OMNI_RAW_CLIENT(lifecycle_msgs, GetAvailableStates)
OMNI_RAW_CLIENT(lifecycle_msgs, GetAvailableTransitions)

rcl_interfaces::msg::Parameter double_array(const std::string& name, std::vector<double> v) {
  rcl_interfaces::msg::Parameter p;
  p.name(name);
  p.value().type(PT::PARAMETER_DOUBLE_ARRAY);
  p.value().double_array_value(v);
  return p;
}
rcl_interfaces::msg::Parameter number(const std::string& name, double v) {
  rcl_interfaces::msg::Parameter p;
  p.name(name);
  p.value().type(PT::PARAMETER_DOUBLE);
  p.value().double_value(v);
  return p;
}

// A controller alone in a container: it serves its services while it waits for its inputs.
struct Controller {
  std::string dir = ::testing::TempDir() + "omni_services_" + std::to_string(::getpid());
  std::unique_ptr<Child> child;
  Controller() {
    omni::test::run_command("rm -rf " + dir + " && mkdir -p " + dir);
    child = std::make_unique<Child>(omni::test::graph_env() + kOmni + " container --params " + kPaper +
                                        " --component controller --log-dir " + dir,
                                    dir + "/container.txt");
  }
};

}  // namespace

TEST(NodeServices, ParametersOverRawFastDdsAreCorrelatedAndAnswered) {
  Controller c;
  GetParametersClient get("/omni/controller/get_parameters");
  ASSERT_TRUE(get.wait_matched(15s)) << c.child->output();

  // get: the values the loader read (the paper's eta and lambda).
  rcl_interfaces::srv::GetParameters_Request gq;
  gq.names({"rbf.eta", "lambda", "type"});
  auto gr = get.call(gq);
  ASSERT_EQ(gr.values().size(), 3u);
  EXPECT_EQ(gr.values()[0].type(), PT::PARAMETER_DOUBLE_ARRAY);
  EXPECT_EQ(gr.values()[0].double_array_value(), (std::vector<double>{30.0, 30.0, 35.0}));
  EXPECT_EQ(gr.values()[1].type(), PT::PARAMETER_DOUBLE_ARRAY);
  EXPECT_EQ(gr.values()[2].type(), PT::PARAMETER_STRING);
  EXPECT_EQ(gr.values()[2].string_value(), "intelligent");
  // An unknown name: rclcpp answers with no values.
  gq.names({"rbf.eta", "no_such_key"});
  EXPECT_TRUE(get.call(gq).values().empty());

  // A client that names no reader is answered on its request writer's GUID.
  GetParametersClient by_writer("/omni/controller/get_parameters", /*name_reader=*/false);
  ASSERT_TRUE(by_writer.wait_matched(10s));
  gq.names({"torque_limit"});
  auto bw = by_writer.call(gq);
  ASSERT_EQ(bw.values().size(), 1u);
  EXPECT_EQ(bw.values()[0].type(), PT::PARAMETER_DOUBLE);

  // set: valid, invalid (the loader's text), read-only, unknown, wrong type, non-finite.
  SetParametersClient set("/omni/controller/set_parameters");
  ASSERT_TRUE(set.wait_matched(10s));
  rcl_interfaces::srv::SetParameters_Request sq;
  sq.parameters({double_array("rbf.eta", {40.0, 40.0, 45.0}), double_array("rbf.eta", {-1.0, 40.0, 45.0}),
                 number("inertia_scale", 1.2), number("no_such_key", 1.0),
                 [] {
                   rcl_interfaces::msg::Parameter p;
                   p.name("torque_limit");
                   p.value().type(PT::PARAMETER_STRING);
                   p.value().string_value("big");
                   return p;
                 }(),
                 number("torque_limit", std::nan(""))});
  auto sr = set.call(sq);
  ASSERT_EQ(sr.results().size(), 6u);
  EXPECT_TRUE(sr.results()[0].successful()) << sr.results()[0].reason();
  EXPECT_FALSE(sr.results()[1].successful());
  EXPECT_NE(sr.results()[1].reason().find("key 'controller.rbf.eta': element 0 = -1 is outside the allowed range (0, 1000000]"),
            std::string::npos)
      << sr.results()[1].reason();
  EXPECT_FALSE(sr.results()[2].successful());
  EXPECT_NE(sr.results()[2].reason().find("read-only"), std::string::npos) << sr.results()[2].reason();
  EXPECT_FALSE(sr.results()[3].successful());
  EXPECT_NE(sr.results()[3].reason().find("not declared"), std::string::npos) << sr.results()[3].reason();
  EXPECT_FALSE(sr.results()[4].successful());
  EXPECT_NE(sr.results()[4].reason().find("Wrong parameter type"), std::string::npos) << sr.results()[4].reason();
  EXPECT_FALSE(sr.results()[5].successful());
  EXPECT_NE(sr.results()[5].reason().find("expected a number in (0, 1000000], got .nan"), std::string::npos)
      << sr.results()[5].reason();
  // The accepted value is what get serves from now on.
  gq.names({"rbf.eta"});
  gr = get.call(gq);
  ASSERT_EQ(gr.values().size(), 1u);
  EXPECT_EQ(gr.values()[0].double_array_value(), (std::vector<double>{40.0, 40.0, 45.0}));

  // set_parameters_atomically: one bad value, nothing changes.
  SetParametersAtomicallyClient atomic("/omni/controller/set_parameters_atomically");
  ASSERT_TRUE(atomic.wait_matched(10s));
  rcl_interfaces::srv::SetParametersAtomically_Request aq;
  aq.parameters({double_array("lambda", {2.0, 2.0, 2.0}), number("torque_limit", -5.0)});
  auto ar = atomic.call(aq);
  EXPECT_FALSE(ar.result().successful());
  EXPECT_NE(ar.result().reason().find("torque_limit"), std::string::npos) << ar.result().reason();
  gq.names({"lambda", "torque_limit"});
  gr = get.call(gq);
  ASSERT_EQ(gr.values().size(), 2u);
  EXPECT_EQ(gr.values()[0].double_array_value(), (std::vector<double>{1.0, 1.0, 1.0}));
  aq.parameters({double_array("lambda", {2.0, 2.0, 2.0}), number("torque_limit", 5.0)});
  EXPECT_TRUE(atomic.call(aq).result().successful());
  gr = get.call(gq);
  ASSERT_EQ(gr.values().size(), 2u);
  EXPECT_EQ(gr.values()[0].double_array_value(), (std::vector<double>{2.0, 2.0, 2.0}));
  EXPECT_EQ(gr.values()[1].double_value(), 5.0);

  // list: every key, and under a prefix.
  ListParametersClient list("/omni/controller/list_parameters");
  ASSERT_TRUE(list.wait_matched(10s));
  rcl_interfaces::srv::ListParameters_Request lq;
  auto lr = list.call(lq);
  const auto& names = lr.result().names();
  for (const char* k : {"rbf.eta", "lambda", "torque_limit", "limits.max_age", "type"})
    EXPECT_NE(std::find(names.begin(), names.end(), k), names.end()) << k;
  lq.prefixes({"rbf"});
  lr = list.call(lq);
  for (const auto& n : lr.result().names()) EXPECT_EQ(n.rfind("rbf.", 0), 0u) << n;
  EXPECT_NE(std::find(lr.result().prefixes().begin(), lr.result().prefixes().end(), "rbf"), lr.result().prefixes().end());

  // describe: type, range from the loader, read-only flags.
  DescribeParametersClient describe("/omni/controller/describe_parameters");
  ASSERT_TRUE(describe.wait_matched(10s));
  rcl_interfaces::srv::DescribeParameters_Request dq;
  dq.names({"rbf.eta", "inertia_scale"});
  auto dr = describe.call(dq);
  ASSERT_EQ(dr.descriptors().size(), 2u);
  EXPECT_EQ(dr.descriptors()[0].name(), "rbf.eta");
  EXPECT_EQ(dr.descriptors()[0].type(), PT::PARAMETER_DOUBLE_ARRAY);
  EXPECT_FALSE(dr.descriptors()[0].read_only());
  ASSERT_EQ(dr.descriptors()[0].floating_point_range().size(), 1u);
  EXPECT_EQ(dr.descriptors()[0].floating_point_range()[0].from_value(), 0.0);
  EXPECT_EQ(dr.descriptors()[0].floating_point_range()[0].to_value(), 1e6);
  EXPECT_EQ(dr.descriptors()[0].additional_constraints(), "range (0, 1000000]");
  EXPECT_TRUE(dr.descriptors()[1].read_only());

  GetParameterTypesClient types("/omni/controller/get_parameter_types");
  ASSERT_TRUE(types.wait_matched(10s));
  rcl_interfaces::srv::GetParameterTypes_Request tq;
  tq.names({"torque_limit", "no_such_key"});
  auto tr = types.call(tq);
  EXPECT_EQ(tr.types(), (std::vector<uint8_t>{PT::PARAMETER_DOUBLE, PT::PARAMETER_NOT_SET}));

  c.child->signal(SIGINT);
  c.child->wait(10s);
  const std::string out = c.child->output();
  // Refused and counted; the bad ones never reached the controller.
  EXPECT_NE(out.find("/omni/controller: parameter services: 6 set(s) refused, 5 bad request(s)"), std::string::npos)
      << out;
}

TEST(NodeServices, EveryLifecycleTransitionOverRawFastDds) {
  Controller c;
  GetStateClient get_state("/omni/controller/get_state");
  ChangeStateClient change("/omni/controller/change_state");
  GetAvailableTransitionsClient available("/omni/controller/get_available_transitions");
  GetAvailableTransitionsClient graph("/omni/controller/get_transition_graph");
  GetAvailableStatesClient states("/omni/controller/get_available_states");
  for (bool ok : {get_state.wait_matched(15s), change.wait_matched(10s), available.wait_matched(10s),
                   graph.wait_matched(10s), states.wait_matched(10s)})
    ASSERT_TRUE(ok) << c.child->output();
  lifecycle_msgs::srv::GetState_Request sq;
  const auto state = [&] { return get_state.call(sq).current_state(); };
  EXPECT_EQ(state().id(), 3);
  EXPECT_EQ(state().label(), "active");

  lifecycle_msgs::srv::GetAvailableStates_Request asq;
  EXPECT_EQ(states.call(asq).available_states().size(), 11u);
  lifecycle_msgs::srv::GetAvailableTransitions_Request atq;
  EXPECT_EQ(graph.call(atq).available_transitions().size(), 25u);
  auto from_active = available.call(atq).available_transitions();
  ASSERT_EQ(from_active.size(), 2u);  // deactivate, shutdown
  EXPECT_EQ(from_active[0].transition().id(), 4);
  EXPECT_EQ(from_active[0].transition().label(), "deactivate");
  EXPECT_EQ(from_active[0].goal_state().label(), "deactivating");
  EXPECT_EQ(from_active[1].transition().id(), 7);

  const auto take = [&](uint8_t id, const std::string& label = "") {
    lifecycle_msgs::srv::ChangeState_Request r;
    r.transition().id(id);
    r.transition().label(label);
    return change.call(r).success();
  };
  EXPECT_FALSE(take(3));  // activate from active: invalid
  EXPECT_FALSE(take(1));  // configure: not from active
  EXPECT_TRUE(take(4));   // deactivate
  EXPECT_EQ(state().id(), 2);
  EXPECT_FALSE(take(2));  // cleanup: refused (configured once)
  EXPECT_EQ(state().id(), 2);
  EXPECT_TRUE(take(0, "activate"));  // by label
  EXPECT_EQ(state().id(), 3);
  EXPECT_TRUE(take(7));  // active shutdown: finalized (the process runs on until SIGINT)
  EXPECT_EQ(state().id(), 4);
  EXPECT_EQ(state().label(), "finalized");
  EXPECT_FALSE(take(3));
  EXPECT_TRUE(available.call(atq).available_transitions().empty());
  c.child->signal(SIGINT);
  c.child->wait(10s);
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A lockstep run of the paper's graph in one container (6000 steps), which waits for a second
// clock subscriber (the test's) before its first step.
std::unique_ptr<Child> lockstep_run(const std::string& dir, const std::string& extra) {
  omni::test::run_command("rm -rf " + dir + " && mkdir -p " + dir);
  return std::make_unique<Child>(omni::test::graph_env() + kOmni + " container --params " + kPaper +
                                     " --set '*.duration=600' --set plant.lockstep.min_clock_subscribers=2"
                                     " --component trajectory --component plant --component observer --component controller"
                                     " --log-dir " + dir + " " + extra,
                                 dir + "/container.txt");
}
}  // namespace

// A gain and the trajectory's speed set live (set_parameters, from another process, while the
// lockstep run goes) take effect at a step each, which the sidecars name; the same changes
// scripted with --set-at at those steps give exactly the same log.
TEST(NodeServices, LiveSetInLockstepGivesTheLogOfTheSameChangeScripted) {
  namespace core = omni::core;
  const std::string base = ::testing::TempDir() + "omni_services_live_" + std::to_string(::getpid());
  core::ContextOptions co;
  co.domain_id = omni::test::claim_domain();
  co.profile_file = OMNI_LOOPBACK_PROFILE;
  core::Context ctx(co);

  auto live = lockstep_run(base + "/live", "");
  auto client = ctx.create_client<core::srv::SetParameters>("/omni/controller/set_parameters", core::services_qos());
  auto speed_client = ctx.create_client<core::srv::SetParameters>("/omni/trajectory/set_parameters", core::services_qos());
  ASSERT_TRUE(client->wait_for_service(15s)) << live->output();
  ASSERT_TRUE(speed_client->wait_for_service(15s)) << live->output();
  core::srv::SetParameters::Request rq, speed_rq;
  rq.parameters({double_array("rbf.eta", {60.0, 60.0, 70.0})});
  speed_rq.parameters({number("speed", 0.5)});
  std::atomic<bool> sent{false}, speed_sent{false};
  std::atomic<int> answered{0}, ok{0};
  auto on_reply = [&](const core::srv::SetParameters::Response& r) {
    ok += r.results().size() == 1 && r.results()[0].successful();
    ++answered;
  };
  auto status = ctx.create_raw_subscription(
      "rt/omni/controller_status", "omni_msgs/msg/ControllerStatus",
      [&](const std::vector<uint8_t>& cdr, const core::MessageInfo&) {
        const auto s = core::from_cdr<omni_msgs::msg::ControllerStatus>(cdr.data(), cdr.size());
        // The trajectory's speed halved live from about step 300, the gain from about 500.
        if (s.seq() >= 300 && !speed_sent.exchange(true)) speed_client->async_send_request(speed_rq, on_reply);
        if (s.seq() >= 500 && !sent.exchange(true)) client->async_send_request(rq, on_reply);
      });
  // The run starts once this second clock subscriber is there.
  auto clock = ctx.create_raw_subscription("rt/clock", "rosgraph_msgs/msg/Clock",
                                           [](const std::vector<uint8_t>&, const core::MessageInfo&) {});
  ASSERT_EQ(live->wait(60s), 0) << live->output();
  ASSERT_TRUE(answered == 2 && ok == 2) << live->output();
  const std::string sidecar = slurp(base + "/live/omni.controller.params.log");
  long step = -1;
  ASSERT_EQ(std::sscanf(sidecar.c_str(), "step=%ld", &step), 1) << sidecar;
  EXPECT_GT(step, 500) << sidecar;
  EXPECT_NE(sidecar.find("/omni/controller rbf.eta=[60, 60, 70] (parameter service)"), std::string::npos) << sidecar;
  const std::string speed_sidecar = slurp(base + "/live/omni.trajectory.params.log");
  long speed_step = -1;
  ASSERT_EQ(std::sscanf(speed_sidecar.c_str(), "step=%ld", &speed_step), 1) << speed_sidecar;
  EXPECT_GT(speed_step, 300) << speed_sidecar;
  EXPECT_NE(speed_sidecar.find("/omni/trajectory speed=0.5 (parameter service)"), std::string::npos) << speed_sidecar;
  clock.reset();
  status.reset();

  auto scripted = lockstep_run(base + "/scripted", "--set-at " + std::to_string(step) + " 'controller.rbf.eta=[60, 60, 70]'" +
                                                       " --set-at " + std::to_string(speed_step) + " trajectory.speed=0.5");
  clock = ctx.create_raw_subscription("rt/clock", "rosgraph_msgs/msg/Clock",
                                      [](const std::vector<uint8_t>&, const core::MessageInfo&) {});
  ASSERT_EQ(scripted->wait(60s), 0) << scripted->output();
  clock.reset();
  auto unchanged = lockstep_run(base + "/unchanged", "");
  clock = ctx.create_raw_subscription("rt/clock", "rosgraph_msgs/msg/Clock",
                                      [](const std::vector<uint8_t>&, const core::MessageInfo&) {});
  ASSERT_EQ(unchanged->wait(60s), 0) << unchanged->output();

  const std::string a = slurp(base + "/live/omni.log"), b = slurp(base + "/scripted/omni.log"),
                    c = slurp(base + "/unchanged/omni.log");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b) << "live sets at steps " << speed_step << " and " << step << " and --set-at at those steps gave different logs";
  EXPECT_FALSE(a == c) << "the changes had no effect";
  const std::string scripted_sidecar = slurp(base + "/scripted/omni.controller.params.log");
  EXPECT_EQ(scripted_sidecar.substr(0, scripted_sidecar.find(" (")), sidecar.substr(0, sidecar.find(" (")));
  const std::string scripted_speed = slurp(base + "/scripted/omni.trajectory.params.log");
  EXPECT_EQ(scripted_speed.substr(0, scripted_speed.find(" (")), speed_sidecar.substr(0, speed_sidecar.find(" (")));
}

// --set-at in the direct runner (omni simulate) and in the DDS graph (omni container) gives
// the same log, as the two runners do without changes; an invalid or read-only one is
// refused before the run with exit 2 and the loader's text.
TEST(NodeServices, SetAtGivesTheSameLogInTheDirectRunnerAndTheGraph) {
  const std::string dir = ::testing::TempDir() + "omni_services_set_at_" + std::to_string(::getpid());
  omni::test::run_command("rm -rf " + dir + " && mkdir -p " + dir);
  // The trajectory's speed too: half speed from step 150, 1.5 times from 400.
  const std::string change = " --set-at 100 'controller.rbf.eta=[60, 60, 70]' --set-at 250 controller.torque_limit=0.2"
                             " --set-at 150 trajectory.speed=0.5 --set-at 400 trajectory.speed=1.5";
  auto r = omni::test::run_command(kOmni + " simulate --scenario " + kPaper + " --log " + dir + "/direct.log" + change);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = omni::test::run_command(omni::test::graph_env() + kOmni + " container --params " + kPaper +
                              " --component trajectory --component plant --component observer --component controller"
                              " --log-dir " + dir + change);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string direct = slurp(dir + "/direct.log");
  ASSERT_GT(direct.size(), 10000u);
  EXPECT_TRUE(direct == slurp(dir + "/omni.log")) << "the runners disagree on the same --set-at";
  // omni launch gives each --set-at to the process that runs the node (four processes here).
  r = omni::test::run_command(omni::test::graph_env() + kOmni + " launch " + kSrc +
                              "/bringup/paper_processes.yaml --quiet --log-dir " + dir + "/launch" + change);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(direct == slurp(dir + "/launch/omni.log")) << "omni launch --set-at gives another log";
  r = omni::test::run_command(kOmni + " launch " + kSrc + "/bringup/paper_processes.yaml --set-at 5 nobody.x=1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no process of this launch runs node nobody"), std::string::npos) << r.output;
  r = omni::test::run_command(kOmni + " simulate --scenario " + kPaper + " --log " + dir + "/plain.log");
  EXPECT_FALSE(direct == slurp(dir + "/plain.log"));
  const std::string side = slurp(dir + "/omni.controller.params.log");
  EXPECT_NE(side.find("step=100 t=10.000000 /omni/controller rbf.eta=[60, 60, 70] (--set-at 100)"), std::string::npos)
      << side;
  EXPECT_NE(side.find("step=250 t=25.000000 /omni/controller torque_limit=0.2 (--set-at 250)"), std::string::npos)
      << side;
  EXPECT_NE(slurp(dir + "/direct.controller.params.log").find("step=100 t=10.000000 controller rbf.eta=[60, 60, 70]"),
            std::string::npos);
  const std::string tside = slurp(dir + "/omni.trajectory.params.log");
  EXPECT_NE(tside.find("step=150 t=15.000000 /omni/trajectory speed=0.5 (--set-at 150)"), std::string::npos) << tside;
  EXPECT_NE(tside.find("step=400 t=40.000000 /omni/trajectory speed=1.5 (--set-at 400)"), std::string::npos) << tside;
  EXPECT_NE(slurp(dir + "/direct.trajectory.params.log").find("step=150 t=15.000000 trajectory speed=0.5"),
            std::string::npos);
  // The reference in the log (q_d: columns 8-10, 0-based 7-9)
  // at half speed: from step 150 to 400 the path advances 12.5 s of its own time in 25 s.
  {
    std::istringstream rows(direct);
    std::string line;
    std::vector<std::vector<double>> ref;
    while (std::getline(rows, line)) {
      std::istringstream cols(line);
      std::vector<double> v((std::istream_iterator<double>(cols)), std::istream_iterator<double>());
      if (v.size() == 34) ref.push_back(v);
    }
    ASSERT_EQ(ref.size(), 600u);
    auto plain_ref = [](double tau, int i) {  // the paper's circle (config/paper_scenario.yaml)
      const double a = 0.20943951023931953, r = 0.5;
      return i == 0 ? r * std::cos(a * tau) : i == 1 ? -r * std::sin(a * tau) : -(a * tau + 1.5707963267948966);
    };
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(ref[100][7 + i], plain_ref(10.0, i), 1e-9);
      EXPECT_NEAR(ref[300][7 + i], plain_ref(15.0 + 0.5 * 15.0, i), 1e-9);
      EXPECT_NEAR(ref[500][7 + i], plain_ref(15.0 + 0.5 * 25.0 + 1.5 * 10.0, i), 1e-9);
    }
  }

  for (const std::string& cmd : {kOmni + " simulate --scenario " + kPaper, omni::test::graph_env() + kOmni +
                                     " container --params " + kPaper + " --component controller"}) {
    r = omni::test::run_command(cmd + " --set-at 10 controller.torque_limit=-1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("key 'controller.torque_limit': value -1 is outside the allowed range (0, 1000000]"),
              std::string::npos)
        << r.output;
    r = omni::test::run_command(cmd + " --set-at 10 controller.inertia_scale=1.2");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("read"), std::string::npos) << r.output;
  }
  for (const std::string& cmd : {kOmni + " simulate --scenario " + kPaper, omni::test::graph_env() + kOmni +
                                     " container --params " + kPaper + " --component trajectory"}) {
    r = omni::test::run_command(cmd + " --set-at 10 trajectory.speed=-1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("key 'trajectory.speed': value -1 is outside the allowed range [0, 10]"), std::string::npos)
        << r.output;
  }
}
