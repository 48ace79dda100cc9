# The Python tools (tools/omni_tools) through the native backend, against live graphs, as a
# user runs them: from the source tree (bin/) and installed with pip into a venv.
#
#   tools.python     omni-echo, omni-log (== the controller's log), omni-monitor (a PNG)
#   tools.<case>     test_tools.py's cases: stream, ros_types, values, list, info_hz, waiting,
#                    installed (see its docstring)
# The list and waiting cases read the domain with Cyclone DDS, a second vendor, too.
set(_py ${Python3_EXECUTABLE})

add_test(NAME tools.python
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_tools_test.sh
          ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/omni ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_tools
          ${_py})
set_tests_properties(tools.python PROPERTIES TIMEOUT 180
  ENVIRONMENT "ROS_DOMAIN_ID=77;OMNI_NATIVE_PATH=${CMAKE_BINARY_DIR}/python;OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE}")

# omni-param, omni-lifecycle (issue #27) against a running controller.
add_test(NAME tools.param_lifecycle
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/param_tools_test.sh
          ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/omni ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/param_lifecycle ${_py})
set_tests_properties(tools.param_lifecycle PROPERTIES TIMEOUT 120 LABELS tools PASS_REGULAR_EXPRESSION "PARAM TOOLS OK"
  ENVIRONMENT "ROS_DOMAIN_ID=23;OMNI_NATIVE_PATH=${CMAKE_BINARY_DIR}/python;OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE}")

set(_extra "")
if(OMNI_WITH_INTEROP)
  add_executable(cyclone_list_topics cyclone_list_topics.c)
  target_link_libraries(cyclone_list_topics PRIVATE CycloneDDS::ddsc)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
  add_custom_command(OUTPUT ${_gen}/Foreign.c ${_gen}/Foreign.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
    COMMAND ${OMNI_CYCLONE_IDLC} -l c -o ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/Foreign.idl
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Foreign.idl COMMENT "idlc Foreign.idl")
  add_executable(cyclone_foreign_pub cyclone_foreign_pub.c ${_gen}/Foreign.c)
  target_include_directories(cyclone_foreign_pub PRIVATE ${_gen})
  target_link_libraries(cyclone_foreign_pub PRIVATE CycloneDDS::ddsc)
  set_source_files_properties(${_gen}/Foreign.c PROPERTIES COMPILE_OPTIONS -w)
  set(_extra --cyclone-list $<TARGET_FILE:cyclone_list_topics> --cyclone-foreign $<TARGET_FILE:cyclone_foreign_pub>
             --cyclone-uri file://${PROJECT_SOURCE_DIR}/test/interop/cyclonedds_loopback.xml)
  set(_cases stream ros_types values list info_hz waiting installed)
else()
  set(_cases stream ros_types values info_hz installed)
endif()
set(_domain 60)
foreach(_case IN LISTS _cases)
  add_test(NAME tools.${_case}
    COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_tools.py ${_case} --omni $<TARGET_FILE:omni>
            --source ${PROJECT_SOURCE_DIR} --build ${CMAKE_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/${_case}
            ${_extra})
  set_tests_properties(tools.${_case} PROPERTIES TIMEOUT 300 LABELS tools
    ENVIRONMENT "ROS_DOMAIN_ID=${_domain};OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE}")
  math(EXPR _domain "${_domain} + 1")
endforeach()
