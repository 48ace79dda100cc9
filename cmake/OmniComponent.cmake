# omni_add_component(TARGET SOURCES a.cpp ... [COMPONENTS name ...] [NO_INSTALL])
#
# A component library (docs/components.md): a shared library of components that
# `omni container --load`, a launch file's `library:` key and OMNI_COMPONENT_PATH load by
# name. It links the runtime (and through it the middleware, the scenario layer and the
# algorithms) of the omni that loads it, never a copy; it carries the stamp of the omni version
# it was built against (omni_component_abi), and omni refuses a library of another version.
#
# COMPONENTS: the names its OMNI_REGISTER_COMPONENT / OMNI_REGISTER_CONTROL_LAW lines register
# (default: TARGET), written to the index OMNI_COMPONENT_PATH reads
# (PREFIX/share/omni/components/TARGET) when the library is installed.
#
# NO_INSTALL: build it only (this tree's test libraries).
#
# Set before including this file: OMNI_VERSION, OMNI_COMPONENT_RUNTIME (the runtime target).
function(omni_add_component target)
  cmake_parse_arguments(ARG "NO_INSTALL" "" "SOURCES;COMPONENTS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "omni_add_component(${target}): SOURCES is required")
  endif()
  if(NOT ARG_COMPONENTS)
    set(ARG_COMPONENTS ${target})
  endif()
  set(_stamp "${CMAKE_CURRENT_BINARY_DIR}/${target}_omni_component_abi.cpp")
  file(CONFIGURE OUTPUT "${_stamp}" CONTENT
       "// Written by omni_add_component: the omni version this library was built against.\nextern \"C\" __attribute__((visibility(\"default\"))) const char omni_component_abi[] = \"omni @OMNI_VERSION@\";\n"
       @ONLY)
  add_library(${target} SHARED ${ARG_SOURCES} "${_stamp}")
  target_link_libraries(${target} PRIVATE ${OMNI_COMPONENT_RUNTIME})
  target_compile_features(${target} PRIVATE cxx_std_17)
  set_target_properties(${target} PROPERTIES PREFIX "lib")
  # The index OMNI_COMPONENT_PATH reads: "COMPONENT lib/libTARGET.so" per component.
  set(_index "")
  foreach(_c IN LISTS ARG_COMPONENTS)
    string(APPEND _index "${_c} lib/$<TARGET_FILE_NAME:${target}>\n")
  endforeach()
  file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/omni_components/${target}" CONTENT "${_index}")
  if(NOT ARG_NO_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION lib)
    install(FILES "${CMAKE_CURRENT_BINARY_DIR}/omni_components/${target}" DESTINATION share/omni/components)
  endif()
endfunction()
