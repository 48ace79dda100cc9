// The wire types the middleware can carry, in one list.
//
// Publisher<T> / Subscription<T> are defined in the middleware library, not
// in headers (their definitions need Fast DDS), and explicitly instantiated
// there for every type in OMNI_CORE_MESSAGE_TYPES. Adding a type is one line
// in this list (plus its .idl in idl/CMakeLists / OmniIdl).
//
// The generated headers included here only pull in fastcdr and
// fastrtps/utils/fixed_size_string.hpp, never the DDS entity API.
#pragma once

#include <type_traits>

#include "builtin_interfaces/msg/Time.h"
#include "omni_msgs/msg/ControllerStatus.h"
#include "omni_msgs/msg/GroundTruth.h"
#include "omni_msgs/msg/HardwareStatus.h"
#include "omni_msgs/msg/MeasuredPose.h"
#include "omni_msgs/msg/Reference.h"
#include "omni_msgs/msg/StateEstimate.h"
#include "omni_msgs/msg/Trigger.h"
#include "omni_msgs/msg/WheelCommand.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "lifecycle_msgs/msg/Transition.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/Path.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "lifecycle_msgs/msg/TransitionEvent.h"
#include "rcl_interfaces/msg/ParameterEvent.h"

// X(package, Type): the C++ type is package::msg::Type and its fastddsgen
// TopicDataType is package::msg::TypePubSubType.
#define OMNI_CORE_MESSAGE_TYPES(X)   \
  X(omni_msgs, Reference)            \
  X(omni_msgs, MeasuredPose)         \
  X(omni_msgs, StateEstimate)        \
  X(omni_msgs, WheelCommand)         \
  X(omni_msgs, ControllerStatus)     \
  X(omni_msgs, GroundTruth)          \
  X(omni_msgs, Trigger)              \
  X(omni_msgs, HardwareStatus)       \
  X(lifecycle_msgs, Transition)      \
  X(rosgraph_msgs, Clock)            \
  X(nav_msgs, Odometry)              \
  X(nav_msgs, Path)                  \
  X(tf2_msgs, TFMessage)             \
  X(diagnostic_msgs, DiagnosticArray) \
  X(geometry_msgs, Twist)            \
  X(builtin_interfaces, Time)         \
  X(rcl_interfaces, ParameterEvent)  \
  X(lifecycle_msgs, TransitionEvent)

namespace omni::core {

// True for the types the middleware library was instantiated for; used in a
// static_assert so an unsupported type fails at compile time with a readable
// message instead of an undefined-symbol error at link time.
template <class T>
struct is_message_type : std::false_type {};

#define OMNI_CORE_DECLARE_MESSAGE_TRAIT(pkg, Type) \
  template <>                                      \
  struct is_message_type<pkg::msg::Type> : std::true_type {};
OMNI_CORE_MESSAGE_TYPES(OMNI_CORE_DECLARE_MESSAGE_TRAIT)
#undef OMNI_CORE_DECLARE_MESSAGE_TRAIT

template <class T>
inline constexpr bool is_message_type_v = is_message_type<T>::value;

}  // namespace omni::core
