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
