# ROS 2 interop of the wire types (no ROS 2 distribution needed):
#   ros2.omni_msgs_rosidl   idl/omni_msgs builds as an ament package with the
#                           real rosidl (Debian), C++ program compiles against it
#   ros2.npm_install        installs @foxglove/ros2idl-parser under the build dir
#   ros2.idl_parse          that parser reads every idl/ file
# rosidl, node and npm are found (or configure stops) in cmake/OmniDependencies.cmake; a
# test is left out only with -DOMNI_WITH_ROSIDL=OFF / -DOMNI_WITH_NODE=OFF.
if(OMNI_WITH_ROSIDL)
  add_test(NAME ros2.omni_msgs_rosidl
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_omni_msgs.sh
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/omni_msgs_ws ${Python3_EXECUTABLE})
  set_tests_properties(ros2.omni_msgs_rosidl PROPERTIES TIMEOUT 300)
  # idl/rcl_interfaces and idl/lifecycle_msgs (the services of every node) likewise.
  add_test(NAME ros2.service_msgs_rosidl
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_service_msgs.sh
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/service_msgs_ws ${Python3_EXECUTABLE})
  set_tests_properties(ros2.service_msgs_rosidl PROPERTIES TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "fields, types and constants as ROS 2 defines them")
endif()

set(OMNI_NPM_DIR ${CMAKE_CURRENT_BINARY_DIR}/npm)  # under build/: gitignored
if(OMNI_WITH_NODE)
  add_test(NAME ros2.npm_install
    COMMAND ${OMNI_NPM_EXECUTABLE} install --prefix ${OMNI_NPM_DIR} --no-audit --no-fund
            --no-save @foxglove/ros2idl-parser@0.3.5)
  set_tests_properties(ros2.npm_install PROPERTIES FIXTURES_SETUP omni_npm TIMEOUT 180)
  add_test(NAME ros2.idl_parse
    COMMAND ${OMNI_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/parse_idl.js
            ${PROJECT_SOURCE_DIR}/idl ${OMNI_NPM_DIR}/node_modules)
  set_tests_properties(ros2.idl_parse PROPERTIES FIXTURES_REQUIRED omni_npm
                       PASS_REGULAR_EXPRESSION "IDL files, 0 failed")
endif()
