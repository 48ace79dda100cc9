# Layer 2: the middleware over Fast DDS, and the generated wire types.
#
# Targets:
#   omni_msgs_cpp     library (shared unless OMNI_SHARED_LIBS=OFF) of the fastddsgen-generated types;
#                     include "omni_msgs/msg/Reference.h" etc.
#   omni_middleware   omni::core::Context / Publisher / Subscription;
#                     include "omni/core/transport.hpp". Its public headers
#                     include no Fast DDS header (pimpl; checked by the
#                     middleware.public_headers_have_no_fastdds test).
#
# Variables for users (tests, bringup):
#   OMNI_FASTDDS_LOOPBACK_PROFILE      absolute path of config/fastdds_loopback.xml
#   OMNI_FASTDDS_UDP_LOOPBACK_PROFILE  absolute path of config/fastdds_udp_loopback.xml

set(_omni_root "${CMAKE_CURRENT_LIST_DIR}/../..")
get_filename_component(_omni_root "${_omni_root}" ABSOLUTE)

include("${_omni_root}/cmake/OmniIdl.cmake")
find_package(Threads REQUIRED)

omni_generate_idl(
  TARGET omni_msgs_cpp
  IDL_ROOT "${_omni_root}/idl"
  IDLS
    builtin_interfaces/msg/Time.idl
    builtin_interfaces/msg/Duration.idl
    rosgraph_msgs/msg/Clock.idl
    omni_msgs/msg/Reference.idl
    omni_msgs/msg/MeasuredPose.idl
    omni_msgs/msg/StateEstimate.idl
    omni_msgs/msg/WheelCommand.idl
    omni_msgs/msg/ControllerStatus.idl
    omni_msgs/msg/GroundTruth.idl
    omni_msgs/msg/Trigger.idl
    omni_msgs/msg/HardwareStatus.idl
    lifecycle_msgs/msg/Transition.idl)

# Standard ROS 2 types (idl/std_msgs, geometry_msgs, nav_msgs, tf2_msgs, diagnostic_msgs; exactly
# as ROS 2 defines them) for the ros_adapter. fastddsgen 2.3 applies IDL's
# case-insensitive collision rule between a member and a type of the same
# module ("Pose pose;" in geometry_msgs), which rosidl does not; so it gets
# copies, made at configure time, in which exactly those members are written
# as IDL escaped identifiers ("_pose" is the identifier "pose"): same names,
# same wire, and the generated C++ accessors are still pose(). Those copies
# also get include guards (see below).
set(_omni_ros_idls
  std_msgs/msg/Header.idl
  geometry_msgs/msg/Point.idl
  geometry_msgs/msg/Quaternion.idl
  geometry_msgs/msg/Vector3.idl
  geometry_msgs/msg/Pose.idl
  geometry_msgs/msg/PoseWithCovariance.idl
  geometry_msgs/msg/PoseStamped.idl
  geometry_msgs/msg/Twist.idl
  geometry_msgs/msg/TwistWithCovariance.idl
  geometry_msgs/msg/Transform.idl
  geometry_msgs/msg/TransformStamped.idl
  nav_msgs/msg/Odometry.idl
  nav_msgs/msg/Path.idl
  tf2_msgs/msg/TFMessage.idl
  diagnostic_msgs/msg/KeyValue.idl
  diagnostic_msgs/msg/DiagnosticStatus.idl
  diagnostic_msgs/msg/DiagnosticArray.idl)
set(_omni_ros_idl_root "${CMAKE_CURRENT_BINARY_DIR}/ros_idl")
foreach(_rel IN LISTS _omni_ros_idls ITEMS builtin_interfaces/msg/Time.idl)
  file(READ "${_omni_root}/idl/${_rel}" _text)
  string(REGEX REPLACE "(::msg::Pose|::msg::Twist|::msg::Transform) (pose|twist|transform);" "\\1 _\\2;" _text "${_text}")
  # Include guards too: Path includes Header directly and through PoseStamped,
  # and fastddsgen rejects the repeated definition (rosidl does not).
  string(MAKE_C_IDENTIFIER "OMNI_ROS_IDL_${_rel}" _guard)
  string(TOUPPER "${_guard}" _guard)
  file(CONFIGURE OUTPUT "${_omni_ros_idl_root}/${_rel}"
       CONTENT "#ifndef ${_guard}\n#define ${_guard}\n${_text}#endif\n" @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_omni_root}/idl/${_rel}")
endforeach()
omni_generate_idl(
  TARGET omni_ros_msgs_cpp
  IDL_ROOT "${_omni_ros_idl_root}"
  IDLS ${_omni_ros_idls})
target_link_libraries(omni_ros_msgs_cpp PUBLIC omni_msgs_cpp)

# The services of ROS 2 nodes (omni/core/service.hpp): rcl_interfaces (parameters) and
# lifecycle_msgs (lifecycle), messages and services exactly as ROS 2 defines them. Copies made
# at configure time as for the ROS types above: the members that fastddsgen 2.3's
# case-insensitive collision rule refuses ("Transition transition;" in lifecycle_msgs) are
# written as escaped identifiers (same name, same wire). Transition and Time are generated
# once, in omni_msgs_cpp, into the same generated root.
set(_omni_srv_idls
  rcl_interfaces/msg/FloatingPointRange.idl
  rcl_interfaces/msg/IntegerRange.idl
  rcl_interfaces/msg/ParameterType.idl
  rcl_interfaces/msg/ParameterValue.idl
  rcl_interfaces/msg/Parameter.idl
  rcl_interfaces/msg/ParameterDescriptor.idl
  rcl_interfaces/msg/SetParametersResult.idl
  rcl_interfaces/msg/ListParametersResult.idl
  rcl_interfaces/msg/ParameterEvent.idl
  rcl_interfaces/srv/DescribeParameters.idl
  rcl_interfaces/srv/GetParameters.idl
  rcl_interfaces/srv/GetParameterTypes.idl
  rcl_interfaces/srv/ListParameters.idl
  rcl_interfaces/srv/SetParameters.idl
  rcl_interfaces/srv/SetParametersAtomically.idl
  lifecycle_msgs/msg/State.idl
  lifecycle_msgs/msg/TransitionDescription.idl
  lifecycle_msgs/msg/TransitionEvent.idl
  lifecycle_msgs/srv/ChangeState.idl
  lifecycle_msgs/srv/GetState.idl
  lifecycle_msgs/srv/GetAvailableStates.idl
  lifecycle_msgs/srv/GetAvailableTransitions.idl)
set(_omni_srv_idl_root "${CMAKE_CURRENT_BINARY_DIR}/srv_idl")
foreach(_rel IN LISTS _omni_srv_idls ITEMS builtin_interfaces/msg/Time.idl lifecycle_msgs/msg/Transition.idl)
  file(READ "${_omni_root}/idl/${_rel}" _text)
  string(REGEX REPLACE "(::msg::Transition) (transition);" "\\1 _\\2;" _text "${_text}")
  string(MAKE_C_IDENTIFIER "OMNI_SRV_IDL_${_rel}" _guard)
  string(TOUPPER "${_guard}" _guard)
  file(CONFIGURE OUTPUT "${_omni_srv_idl_root}/${_rel}"
       CONTENT "#ifndef ${_guard}\n#define ${_guard}\n${_text}#endif\n" @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_omni_root}/idl/${_rel}")
endforeach()
omni_generate_idl(
  TARGET omni_srv_msgs_cpp
  IDL_ROOT "${_omni_srv_idl_root}"
  IDLS ${_omni_srv_idls})
target_link_libraries(omni_srv_msgs_cpp PUBLIC omni_msgs_cpp)

# The interface texts of idl/ (omni/core/interfaces.hpp): the IDL files and the .msg texts that
# cmake/idl_to_msg.py derives from them at build time, compiled in, for the schemas of
# recordings and of the Foxglove bridge.
file(GLOB _omni_idl_files CONFIGURE_DEPENDS "${_omni_root}/idl/*/msg/*.idl")
set(_omni_texts_cpp "${CMAKE_CURRENT_BINARY_DIR}/omni_interface_texts.cpp")
add_custom_command(OUTPUT "${_omni_texts_cpp}"
  COMMAND "${Python3_EXECUTABLE}" "${_omni_root}/cmake/idl_to_msg.py" "${_omni_root}/idl" "${_omni_texts_cpp}"
          --msg-dir "${CMAKE_CURRENT_BINARY_DIR}/msg"
  DEPENDS "${_omni_root}/cmake/idl_to_msg.py" ${_omni_idl_files}
  COMMENT "Generating the .msg texts of idl/ (cmake/idl_to_msg.py)"
  VERBATIM)

add_library(omni_middleware ${OMNI_LIBRARY_TYPE}
  src/qos.cpp
  src/names.cpp
  src/counters.cpp
  src/participant.cpp
  src/shm_locator.cpp
  src/topics.cpp
  src/on_demand.cpp
  src/executor.cpp
  src/context.cpp
  src/message_types.cpp
  src/raw_transport.cpp
  src/launch_barrier.cpp
  src/ros_graph.cpp
  src/graph_observer.cpp
  src/security.cpp
  src/component.cpp
  src/component_library.cpp
  src/container.cpp
  src/interfaces.cpp
  src/service.cpp
  src/node_services.cpp
  "${_omni_texts_cpp}")
set_target_properties(omni_middleware PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(omni_middleware PUBLIC cxx_std_17)
target_include_directories(omni_middleware
  PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>" "$<INSTALL_INTERFACE:include>"
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
# omni_msgs_cpp is PUBLIC: the public headers expose the message structs.
# fastrtps is linked through it (the generated TypeSupport code needs it).
target_link_libraries(omni_middleware PUBLIC omni_ros_msgs_cpp omni_srv_msgs_cpp omni_scenario)
target_link_libraries(omni_middleware PUBLIC omni_msgs_cpp Threads::Threads PRIVATE fastrtps fastcdr)
# Component libraries (component_library.cpp): dlopen, and the version their stamp must name.
target_link_libraries(omni_middleware PRIVATE ${CMAKE_DL_LIBS})
set_source_files_properties(src/component_library.cpp PROPERTIES COMPILE_DEFINITIONS "OMNI_VERSION=\"${PROJECT_VERSION}\"")
# DDS Security: the enclave's files are checked with OpenSSL before Fast DDS sees them.
find_package(OpenSSL REQUIRED)
target_link_libraries(omni_middleware PRIVATE OpenSSL::Crypto)

set(OMNI_FASTDDS_LOOPBACK_PROFILE "${_omni_root}/config/fastdds_loopback.xml"
    CACHE INTERNAL "Fast DDS profile keeping all traffic on this host (UDP lo + SHM)")
set(OMNI_FASTDDS_UDP_LOOPBACK_PROFILE "${_omni_root}/config/fastdds_udp_loopback.xml"
    CACHE INTERNAL "Fast DDS profile: UDPv4 on loopback only, no SHM, no data sharing")
set(OMNI_FASTDDS_DATASHARING_PROFILE "${_omni_root}/config/fastdds_datasharing.xml"
    CACHE INTERNAL "Fast DDS profile: data sharing (zero copy) + SHM + UDP on loopback")
