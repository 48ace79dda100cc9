# Layer 5: the components (inputs -> algorithm -> outputs), over the runtime (layer 4) and the
# middleware (layer 3, whose library holds the component base, lifecycle, registry and
# container). An OBJECT library, so that every component's one-line registration is linked in.
# The runtime's pieces that use the middleware (run log, checkpoints, the time owner, the
# controller host).
add_library(omni_runtime_graph ${OMNI_LIBRARY_TYPE}
  runtime/src/run_log.cpp
  runtime/src/checkpointing.cpp
  runtime/src/time_owner.cpp
  runtime/src/controller_host.cpp)
target_link_libraries(omni_runtime_graph PUBLIC omni_runtime omni_middleware)

add_library(omni_components OBJECT
  trajectory/src/trajectory_component.cpp
  observer/src/observer_component.cpp
  controller/src/controller_component.cpp
  plant/src/plant_component.cpp
  teleop/src/teleop_component.cpp
)
target_link_libraries(omni_components PUBLIC omni_runtime_graph Threads::Threads)
# Hardware bridges (components/bridges): the library and the bridge component.
add_subdirectory(bridges)
target_sources(omni_components PRIVATE bridges/src/hardware_component.cpp)
target_link_libraries(omni_components PUBLIC omni_bridges)
# The bridge and the emulator load libomni_robotino_http.so at run time: build it with them.
add_dependencies(omni_components omni_robotino_http)
# ROS 2 interop (components/ros): standard ROS 2 messages (odom, /tf, path).
target_sources(omni_components PRIVATE ros/src/ros_adapter_component.cpp)

# Foxglove's WebSocket protocol (components/foxglove): the server (websocketpp over Boost.Asio,
# no DDS) and the foxglove_bridge component that feeds it from the graph.
add_library(omni_foxglove STATIC foxglove/src/server.cpp)
set_target_properties(omni_foxglove PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(omni_foxglove PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/foxglove/include")
target_link_libraries(omni_foxglove PRIVATE websocketpp::websocketpp Boost::headers nlohmann_json::nlohmann_json
                      PUBLIC Threads::Threads)
target_sources(omni_components PRIVATE foxglove/src/foxglove_bridge_component.cpp)
target_link_libraries(omni_components PUBLIC omni_foxglove)
