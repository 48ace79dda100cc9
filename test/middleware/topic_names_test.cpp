// ROS name -> DDS topic name mapping (rmw_fastrtps convention) and the QoS presets.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "omni/core/transport.hpp"

using omni::core::dds_topic_name;
using omni::core::QosProfile;

TEST(TopicNames, RelativeTopicInNamespace) {
  EXPECT_EQ(dds_topic_name("/omni", "reference"), "rt/omni/reference");
  EXPECT_EQ(dds_topic_name("/omni", "controller_status"), "rt/omni/controller_status");
  EXPECT_EQ(dds_topic_name("/robot_1/omni", "wheel_command"), "rt/robot_1/omni/wheel_command");
  EXPECT_EQ(dds_topic_name("/omni", "diag/status"), "rt/omni/diag/status");
}

TEST(TopicNames, AbsoluteTopicIgnoresNamespace) {
  EXPECT_EQ(dds_topic_name("/omni", "/clock"), "rt/clock");
  EXPECT_EQ(dds_topic_name("/omni", "/tf"), "rt/tf");
  EXPECT_EQ(dds_topic_name("", "/a/b"), "rt/a/b");
}

TEST(TopicNames, EmptyOrRootNamespace) {
  EXPECT_EQ(dds_topic_name("", "x"), "rt/x");
  EXPECT_EQ(dds_topic_name("/", "x"), "rt/x");
  EXPECT_EQ(dds_topic_name("", "_hidden"), "rt/_hidden");
}

TEST(TopicNames, InvalidNamesThrow) {
  const std::pair<std::string, std::string> bad[] = {
      {"/omni", ""},            // empty topic
      {"/omni", "/"},           // root is not a topic
      {"omni", "reference"},    // relative namespace
      {"/omni/", "reference"},  // trailing slash in namespace
      {"/omni//x", "ref"},      // empty namespace token
      {"/1robot", "ref"},       // namespace token starts with a digit
      {"/omni", "ref/"},        // trailing slash
      {"/omni", "a//b"},        // repeated slash
      {"/omni", "2ref"},        // token starts with a digit
      {"/omni", "a/3b"},        // inner token starts with a digit
      {"/omni", "wheel-command"},
      {"/omni", "wheel command"},
      {"/omni", "~/private"},   // needs a node name
      {"/omni", "{node}/x"},    // substitutions are not supported
      {"/omni", "/clock/"},
      {"/om.ni", "x"},
  };
  for (const auto& [ns, topic] : bad) {
    EXPECT_THROW(dds_topic_name(ns, topic), std::invalid_argument) << "ns='" << ns << "' topic='" << topic << "'";
  }
}

TEST(TopicNames, LengthLimit) {
  const std::string ok(246, 'a');  // "/" + 246 = 247 characters
  EXPECT_EQ(dds_topic_name("", ok), "rt/" + ok);
  EXPECT_THROW(dds_topic_name("", ok + "a"), std::invalid_argument);
}

TEST(QosPresets, ControlPathIsReliableVolatileDeep) {
  const QosProfile q = omni::core::control_path_qos();
  EXPECT_EQ(q.reliability, QosProfile::Reliability::Reliable);
  EXPECT_EQ(q.durability, QosProfile::Durability::Volatile);
  EXPECT_EQ(q.depth, 1000);
}

TEST(QosPresets, SensorIsBestEffortShallow) {
  const QosProfile q = omni::core::sensor_qos();
  EXPECT_EQ(q.reliability, QosProfile::Reliability::BestEffort);
  EXPECT_EQ(q.durability, QosProfile::Durability::Volatile);
  EXPECT_EQ(q.depth, 10);
}

// ---------------------------------------------------------------------------
// Wire contract details that need a look behind the API. Tests may include
// Fast DDS; components above the middleware may not.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "mw_test_util.hpp"
#include "omni_msgs/msg/ControllerStatusPubSubTypes.h"
#include "omni_msgs/msg/GroundTruthPubSubTypes.h"
#include "omni_msgs/msg/MeasuredPosePubSubTypes.h"
#include "omni_msgs/msg/ReferencePubSubTypes.h"
#include "omni_msgs/msg/StateEstimatePubSubTypes.h"
#include "omni_msgs/msg/WheelCommandPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

TEST(WireContract, DdsTypeNamesFollowRmwFastrtps) {
  EXPECT_STREQ(omni_msgs::msg::ReferencePubSubType().getName(), "omni_msgs::msg::dds_::Reference_");
  EXPECT_STREQ(omni_msgs::msg::MeasuredPosePubSubType().getName(), "omni_msgs::msg::dds_::MeasuredPose_");
  EXPECT_STREQ(omni_msgs::msg::StateEstimatePubSubType().getName(), "omni_msgs::msg::dds_::StateEstimate_");
  EXPECT_STREQ(omni_msgs::msg::WheelCommandPubSubType().getName(), "omni_msgs::msg::dds_::WheelCommand_");
  EXPECT_STREQ(omni_msgs::msg::ControllerStatusPubSubType().getName(), "omni_msgs::msg::dds_::ControllerStatus_");
  EXPECT_STREQ(omni_msgs::msg::GroundTruthPubSubType().getName(), "omni_msgs::msg::dds_::GroundTruth_");
  EXPECT_STREQ(rosgraph_msgs::msg::ClockPubSubType().getName(), "rosgraph_msgs::msg::dds_::Clock_");
  EXPECT_STREQ(builtin_interfaces::msg::TimePubSubType().getName(), "builtin_interfaces::msg::dds_::Time_");
}

// The loopback profile must really be in force (Fast DDS ignores a loaded
// file's default profile unless told to), and the participant carries the
// ROS 2 enclave user data and our name.
TEST(WireContract, ContextAppliesLoopbackProfileAndUserData) {
  auto options = omni::test::test_options("profile_check");
  omni::core::Context ctx(options);
  namespace dds = eprosima::fastdds::dds;
  dds::DomainParticipant* p = dds::DomainParticipantFactory::get_instance()->lookup_participant(
      static_cast<dds::DomainId_t>(ctx.domain_id()));
  ASSERT_NE(p, nullptr);
  const dds::DomainParticipantQos qos = p->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  // fastdds_loopback.xml: SHM + UDPv4 on 127.0.0.1 (the UDP-only profile: 1).
  EXPECT_FALSE(qos.transport().user_transports.empty());
  ASSERT_FALSE(qos.wire_protocol().builtin.initialPeersList.empty());
  EXPECT_EQ(qos.name().to_string(), "profile_check");
  const auto& ud = qos.user_data().data_vec();
  EXPECT_EQ(std::string(ud.begin(), ud.end()), "enclave=/;");
}

TEST(WireContract, BadProfileFileOrNameThrows) {
  auto options = omni::test::test_options("bad_profile");
  options.profile_file = "/nonexistent/omni_profile.xml";
  EXPECT_THROW(omni::core::Context{options}, std::runtime_error);
  options = omni::test::test_options("bad_profile_name");
  options.profile_name = "no_such_profile";
  EXPECT_THROW(omni::core::Context{options}, std::runtime_error);
}

TEST(WireContract, DomainFromRosDomainIdEnvironment) {
  auto options = omni::test::test_options("env_domain");
  options.domain_id = -1;
  const std::string domain = std::to_string(omni::test::test_domain_id());
  ::setenv("ROS_DOMAIN_ID", domain.c_str(), 1);
  omni::core::Context ctx(options);
  EXPECT_EQ(ctx.domain_id(), omni::test::test_domain_id());
  ::setenv("ROS_DOMAIN_ID", "not-a-number", 1);
  EXPECT_THROW(omni::core::Context{options}, std::invalid_argument);
  ::unsetenv("ROS_DOMAIN_ID");
}
