# cmake --install BUILD --prefix P: what a component built outside this tree needs.
#
#   P/bin/omni                                the CLI (container, launch, ...)
#   P/lib/libomni_*.so                        algorithms, scenario, middleware + message types, runtime
#   P/lib/libomni_robotino_http.so            the REST bridge's HTTP module (loaded by omni)
#   P/include/omni/..., P/include/<pkg>/msg/  the public headers (docs/components.md lists them)
#   P/lib/cmake/omni/                         find_package(omni): targets omni::runtime_graph,
#                                             omni::middleware, ..., omni::omni; omni_add_component()
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Installed executables and libraries find the libraries beside them.
set_target_properties(omni PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

set(_omni_exported omni_algo omni_scenario omni_runtime omni_msgs_cpp omni_ros_msgs_cpp omni_srv_msgs_cpp omni_middleware
    omni_runtime_graph)
set_target_properties(omni_algo PROPERTIES EXPORT_NAME algo)
set_target_properties(omni_scenario PROPERTIES EXPORT_NAME scenario)
set_target_properties(omni_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(omni_msgs_cpp PROPERTIES EXPORT_NAME msgs)
set_target_properties(omni_ros_msgs_cpp PROPERTIES EXPORT_NAME ros_msgs)
set_target_properties(omni_srv_msgs_cpp PROPERTIES EXPORT_NAME srv_msgs)
set_target_properties(omni_middleware PROPERTIES EXPORT_NAME middleware)
set_target_properties(omni_runtime_graph PROPERTIES EXPORT_NAME runtime_graph)
foreach(_t IN LISTS _omni_exported)
  set_target_properties(${_t} PROPERTIES INSTALL_RPATH "$ORIGIN")
endforeach()

install(TARGETS ${_omni_exported} omni EXPORT omniTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS omni_robotino_http LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The public headers of every layer a component may use (layers 1-4).
foreach(_dir sim/include components/trajectory/include components/observer/include
             components/controller/include components/scenario/include components/core/include
             components/runtime/include components/bridges/include)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()
# The generated message types (fastddsgen), without its scratch folders.
foreach(_t omni_msgs_cpp omni_ros_msgs_cpp omni_srv_msgs_cpp)
  get_target_property(_gen ${_t} OMNI_GENERATED_DIR)
  install(DIRECTORY ${_gen}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.h" PATTERN "_scratch" EXCLUDE)
endforeach()

set(_omni_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/omni)
install(EXPORT omniTargets NAMESPACE omni:: DESTINATION ${_omni_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/omniConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/cmake/omniConfig.cmake INSTALL_DESTINATION ${_omni_cmake_dir})
# The stamp a component library carries must equal the loading omni's version exactly
# (component_library.hpp), so the package accepts only its own version.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/omniConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY ExactVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/omniConfig.cmake ${CMAKE_BINARY_DIR}/cmake/omniConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/OmniComponent.cmake
        DESTINATION ${_omni_cmake_dir})
