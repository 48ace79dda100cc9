# Layer 2: the middleware over Fast DDS, and the generated wire types.
#
# Targets:
#   omni_msgs_cpp     static (PIC) library of the fastddsgen-generated types;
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
    omni_msgs/msg/Trigger.idl)

add_library(omni_middleware STATIC
  src/transport.cpp
  src/message_types.cpp
  src/raw_transport.cpp
  src/ros_graph.cpp)
set_target_properties(omni_middleware PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(omni_middleware PUBLIC cxx_std_17)
target_include_directories(omni_middleware
  PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include"
  PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
# omni_msgs_cpp is PUBLIC: the public headers expose the message structs.
# fastrtps is linked through it (the generated TypeSupport code needs it).
target_link_libraries(omni_middleware PUBLIC omni_msgs_cpp Threads::Threads PRIVATE fastrtps fastcdr)

set(OMNI_FASTDDS_LOOPBACK_PROFILE "${_omni_root}/config/fastdds_loopback.xml"
    CACHE INTERNAL "Fast DDS profile keeping all traffic on this host (UDP lo + SHM)")
set(OMNI_FASTDDS_UDP_LOOPBACK_PROFILE "${_omni_root}/config/fastdds_udp_loopback.xml"
    CACHE INTERNAL "Fast DDS profile: UDPv4 on loopback only, no SHM, no data sharing")
set(OMNI_FASTDDS_DATASHARING_PROFILE "${_omni_root}/config/fastdds_datasharing.xml"
    CACHE INTERNAL "Fast DDS profile: data sharing (zero copy) + SHM + UDP on loopback")
