// Per-type sample construction and bit-exact field-by-field comparison, for
// the "every message type crosses DDS unchanged" tests.
#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "mw_test_util.hpp"

namespace omni::test {

inline void expect_time_eq(const builtin_interfaces::msg::Time& a, const builtin_interfaces::msg::Time& b,
                           const char* field) {
  EXPECT_EQ(a.sec(), b.sec()) << field << ".sec";
  EXPECT_EQ(a.nanosec(), b.nanosec()) << field << ".nanosec";
}

inline void expect_array_eq(const std::array<double, 3>& a, const std::array<double, 3>& b, const char* field) {
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(bits(a[i]), bits(b[i])) << field << "[" << i << "]: " << a[i] << " vs " << b[i];
}

template <class T>
struct Sample;

template <>
struct Sample<omni_msgs::msg::Reference> {
  using T = omni_msgs::msg::Reference;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    m.t(tricky_double(seq, 9, 0));
    fill3(m.q(), seq, 1);
    fill3(m.q_dot(), seq, 2);
    fill3(m.q_ddot(), seq, 3);
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    EXPECT_EQ(bits(a.t()), bits(b.t())) << "t";
    expect_array_eq(a.q(), b.q(), "q");
    expect_array_eq(a.q_dot(), b.q_dot(), "q_dot");
    expect_array_eq(a.q_ddot(), b.q_ddot(), "q_ddot");
  }
};

template <>
struct Sample<omni_msgs::msg::MeasuredPose> {
  using T = omni_msgs::msg::MeasuredPose;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    fill3(m.q(), seq, 1);
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    expect_array_eq(a.q(), b.q(), "q");
  }
};

template <>
struct Sample<omni_msgs::msg::StateEstimate> {
  using T = omni_msgs::msg::StateEstimate;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    fill3(m.q(), seq, 1);
    fill3(m.q_dot(), seq, 2);
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    expect_array_eq(a.q(), b.q(), "q");
    expect_array_eq(a.q_dot(), b.q_dot(), "q_dot");
  }
};

template <>
struct Sample<omni_msgs::msg::WheelCommand> {
  using T = omni_msgs::msg::WheelCommand;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    fill3(m.torque(), seq, 1);
    fill3(m.wheel_speed_rpm(), seq, 2);
    m.mode(static_cast<uint8_t>(seq % 2 == 0 ? 1 : 0));
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    expect_array_eq(a.torque(), b.torque(), "torque");
    expect_array_eq(a.wheel_speed_rpm(), b.wheel_speed_rpm(), "wheel_speed_rpm");
    EXPECT_EQ(a.mode(), b.mode());
  }
};

template <>
struct Sample<omni_msgs::msg::ControllerStatus> {
  using T = omni_msgs::msg::ControllerStatus;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    m.t(tricky_double(seq, 7, 1));
    fill3(m.q_err(), seq, 1);
    fill3(m.q_err_dot(), seq, 2);
    fill3(m.s(), seq, 3);
    fill3(m.d_hat(), seq, 4);
    fill3(m.weight_norm(), seq, 5);
    m.mode(1);
    m.fault(static_cast<uint8_t>(200 + seq % 50));
    m.deadline_misses(static_cast<uint32_t>(0xFFFFFFF0u + seq % 15));
    m.dropped_samples(static_cast<uint32_t>(seq * 3 + 1));
    m.hardware_fault(static_cast<uint8_t>(1 + seq % 5));
    m.hardware_errors(static_cast<uint32_t>(0xFFFFFF00u + seq % 200));
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    EXPECT_EQ(bits(a.t()), bits(b.t())) << "t";
    expect_array_eq(a.q_err(), b.q_err(), "q_err");
    expect_array_eq(a.q_err_dot(), b.q_err_dot(), "q_err_dot");
    expect_array_eq(a.s(), b.s(), "s");
    expect_array_eq(a.d_hat(), b.d_hat(), "d_hat");
    expect_array_eq(a.weight_norm(), b.weight_norm(), "weight_norm");
    EXPECT_EQ(a.mode(), b.mode());
    EXPECT_EQ(a.fault(), b.fault());
    EXPECT_EQ(a.deadline_misses(), b.deadline_misses());
    EXPECT_EQ(a.dropped_samples(), b.dropped_samples());
    EXPECT_EQ(a.hardware_fault(), b.hardware_fault());
    EXPECT_EQ(a.hardware_errors(), b.hardware_errors());
  }
};

template <>
struct Sample<omni_msgs::msg::GroundTruth> {
  using T = omni_msgs::msg::GroundTruth;
  static T make(uint64_t seq) {
    T m;
    fill_header(m.stamp(), m.seq(), seq);
    fill3(m.q(), seq, 1);
    fill3(m.q_dot(), seq, 2);
    fill3(m.disturbance(), seq, 3);
    return m;
  }
  static uint64_t seq(const T& m) { return m.seq(); }
  static void expect_eq(const T& a, const T& b) {
    expect_time_eq(a.stamp(), b.stamp(), "stamp");
    EXPECT_EQ(a.seq(), b.seq());
    expect_array_eq(a.q(), b.q(), "q");
    expect_array_eq(a.q_dot(), b.q_dot(), "q_dot");
    expect_array_eq(a.disturbance(), b.disturbance(), "disturbance");
  }
};

// The two ROS 2 types have no seq field; the sample index rides in the time.
template <>
struct Sample<rosgraph_msgs::msg::Clock> {
  using T = rosgraph_msgs::msg::Clock;
  static T make(uint64_t seq) {
    T m;
    m.clock().sec(static_cast<int32_t>(seq));
    m.clock().nanosec(static_cast<uint32_t>(123456789u + seq));
    return m;
  }
  static uint64_t seq(const T& m) { return static_cast<uint64_t>(m.clock().sec()); }
  static void expect_eq(const T& a, const T& b) { expect_time_eq(a.clock(), b.clock(), "clock"); }
};

template <>
struct Sample<builtin_interfaces::msg::Time> {
  using T = builtin_interfaces::msg::Time;
  static T make(uint64_t seq) {
    T m;
    m.sec(static_cast<int32_t>(seq));
    m.nanosec(static_cast<uint32_t>(4000000000u - seq));  // above INT32_MAX: unsigned on the wire
    return m;
  }
  static uint64_t seq(const T& m) { return static_cast<uint64_t>(m.sec()); }
  static void expect_eq(const T& a, const T& b) { expect_time_eq(a, b, "time"); }
};

// What a Reference subscription received, in order, with each sample's MessageInfo.
struct Received {
  std::vector<omni_msgs::msg::Reference> msgs;
  std::vector<omni::core::MessageInfo> infos;
  auto callback() {
    return [this](const omni_msgs::msg::Reference& m, const omni::core::MessageInfo& i) {
      msgs.push_back(m);
      infos.push_back(i);
    };
  }
  std::vector<uint64_t> seqs() const {
    std::vector<uint64_t> s;
    for (const auto& m : msgs) s.push_back(m.seq());
    return s;
  }
};

// begin, begin + 1, ..., end - 1.
inline std::vector<uint64_t> iota(uint64_t begin, uint64_t end) {
  std::vector<uint64_t> v;
  for (uint64_t i = begin; i < end; ++i) v.push_back(i);
  return v;
}

// With `name`=`value` in the environment a Context refuses to start, saying `message`.
inline void expect_context_refuses_env(const char* name, const char* value, const std::string& message) {
  ::setenv(name, value, 1);
  try {
    omni::core::Context ctx(test_options("env_refused"));
    ADD_FAILURE() << name << "=" << value << " was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

}  // namespace omni::test
