# OmniIdl.cmake -- build-time C++ generation of the wire types with fastddsgen.
#
#   omni_generate_idl(TARGET <lib> IDL_ROOT <dir> IDLS <pkg/msg/Type.idl>...)
#
# Generates <binary>/generated/<pkg>/msg/<Type>.{h,cxx} and
# <Type>PubSubTypes.{h,cxx} for every IDL (paths relative to IDL_ROOT) and
# builds them into one static, position-independent library <lib> whose
# public include directory is the generated root, so that
# `#include "omni_msgs/msg/Reference.h"` works for users and the generated
# `#include "builtin_interfaces/msg/Time.h"` lines resolve.
#
# Why each IDL runs in its own scratch directory: fastddsgen also emits code
# for every IDL that the input #includes, *next to the input's output*
# (Reference.idl -> Reference.* and Time.*). Keeping those copies would give
# one definition of builtin_interfaces::msg::Time per including message and
# duplicate symbols at link time. So each IDL is generated alone into
# <binary>/generated/_scratch/<pkg>/<Type>/ and only its own four files are
# copied into the package folder; the included types come from their own
# (single) generation step.
#
# -typeros2 makes the DDS type names follow rmw_fastrtps
# (omni_msgs::msg::dds_::Reference_), the wire contract in DESIGN.md.

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

# Direct and transitive #include "x.idl" dependencies of one IDL file, as
# absolute paths. Used for DEPENDS so that editing an included IDL
# regenerates the including one (its generated code calls into the included
# type's serialisation and size functions).
function(_omni_idl_deps idl_root idl_abs out_var)
  set(_seen "")
  set(_todo "${idl_abs}")
  while(_todo)
    list(POP_FRONT _todo _cur)
    if(_cur IN_LIST _seen)
      continue()
    endif()
    list(APPEND _seen "${_cur}")
    file(STRINGS "${_cur}" _lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<][^\">]+[\">]")
    foreach(_l IN LISTS _lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">].*$" "\\1" _inc "${_l}")
      if(EXISTS "${idl_root}/${_inc}")
        list(APPEND _todo "${idl_root}/${_inc}")
      endif()
    endforeach()
  endwhile()
  set(${out_var} "${_seen}" PARENT_SCOPE)
endfunction()

function(omni_generate_idl)
  cmake_parse_arguments(ARG "" "TARGET;IDL_ROOT" "IDLS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_IDL_ROOT OR NOT ARG_IDLS)
    message(FATAL_ERROR "omni_generate_idl: TARGET, IDL_ROOT and IDLS are required")
  endif()
  get_filename_component(_root "${ARG_IDL_ROOT}" ABSOLUTE)
  set(_gen_root "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(_sources "")
  set(_headers "")

  foreach(_rel IN LISTS ARG_IDLS)
    # Expect the ROS 2 layout <pkg>/msg/<Type>.idl, or <pkg>/srv/<Srv>.idl for a service (its
    # <Srv>_Request and <Srv>_Response structs, both in <Srv>.h).
    if(NOT _rel MATCHES "^([A-Za-z0-9_]+)/(msg|srv)/([A-Za-z0-9_]+)\\.idl$")
      message(FATAL_ERROR "omni_generate_idl: '${_rel}' is not <pkg>/msg/<Type>.idl or <pkg>/srv/<Srv>.idl")
    endif()
    set(_pkg "${CMAKE_MATCH_1}")
    set(_kind "${CMAKE_MATCH_2}")
    set(_type "${CMAKE_MATCH_3}")
    set(_idl "${_root}/${_rel}")
    if(NOT EXISTS "${_idl}")
      message(FATAL_ERROR "omni_generate_idl: ${_idl} does not exist")
    endif()
    # An #include added to an IDL must re-run this dependency scan.
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_idl}")
    _omni_idl_deps("${_root}" "${_idl}" _deps)

    set(_scratch "${_gen_root}/_scratch/${_pkg}/${_type}")
    set(_out "${_gen_root}/${_pkg}/${_kind}")
    set(_outputs
      "${_out}/${_type}.h" "${_out}/${_type}.cxx"
      "${_out}/${_type}PubSubTypes.h" "${_out}/${_type}PubSubTypes.cxx")
    set(_copies "")
    foreach(_f ${_type}.h ${_type}.cxx ${_type}PubSubTypes.h ${_type}PubSubTypes.cxx)
      list(APPEND _copies COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_scratch}/${_f}" "${_out}/${_f}")
    endforeach()
    add_custom_command(
      OUTPUT ${_outputs}
      COMMAND ${CMAKE_COMMAND} -E rm -rf "${_scratch}"
      COMMAND ${CMAKE_COMMAND} -E make_directory "${_scratch}/tmp" "${_out}"
      # -t: a private temp dir, so parallel fastddsgen runs never share files.
      COMMAND ${FASTDDSGEN_EXECUTABLE} -typeros2 -replace
              -I "${_root}" -d "${_scratch}" -t "${_scratch}/tmp" "${_idl}"
      ${_copies}
      # copy_if_different leaves unchanged outputs with their old timestamps
      # (so dependants do not recompile), but then they would stay older than
      # the IDL and this rule would re-run on every build; touch them.
      COMMAND ${CMAKE_COMMAND} -E touch_nocreate ${_outputs}
      DEPENDS ${_deps}
      COMMENT "fastddsgen -typeros2 ${_rel}"
      VERBATIM)
    list(APPEND _sources "${_out}/${_type}.cxx" "${_out}/${_type}PubSubTypes.cxx")
    list(APPEND _headers "${_out}/${_type}.h" "${_out}/${_type}PubSubTypes.h")
  endforeach()

  add_library(${ARG_TARGET} ${OMNI_LIBRARY_TYPE} ${_sources} ${_headers})
  set_target_properties(${ARG_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${ARG_TARGET} PUBLIC "$<BUILD_INTERFACE:${_gen_root}>" "$<INSTALL_INTERFACE:include>")
  # For tools that need the generated root alone (e.g. the header check).
  set_target_properties(${ARG_TARGET} PROPERTIES OMNI_GENERATED_DIR "${_gen_root}")
  target_link_libraries(${ARG_TARGET} PUBLIC fastrtps fastcdr)
  # Generated code is not ours to fix; keep our -Wall -Wextra -Wpedantic
  # output about our own sources.
  target_compile_options(${ARG_TARGET} PRIVATE -w)
endfunction()
