# CTest script: the middleware's public headers must not expose Fast DDS
# (DESIGN.md: nothing above layer 2 includes a Fast DDS header).
#
#   cmake -DINCLUDE_DIR=<components/core/include> -DGENERATED_DIR=<generated root>
#         -DTU_HEADER=omni/core/transport.hpp -DCXX=<compiler> -P check_public_headers.cmake
#
# Two checks:
#  1. no public header under INCLUDE_DIR (ours and the other core headers)
#     has a direct `#include <fastdds/...>` / `<fastrtps/...>`;
#  2. the full transitive include set of a TU including TU_HEADER (the
#     middleware API; the other core headers need non-DDS deps such as yaml)
#     (from the compiler's -M output) contains no fastdds/ header and no
#     fastrtps/ header other than fastrtps/utils/fixed_size_string.hpp, which
#     fastddsgen's message headers include (accepted: a plain string type).
foreach(v INCLUDE_DIR GENERATED_DIR TU_HEADER CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_public_headers: -D${v}=... is required")
  endif()
endforeach()

file(GLOB_RECURSE headers "${INCLUDE_DIR}/*.hpp" "${INCLUDE_DIR}/*.h")
if(NOT headers)
  message(FATAL_ERROR "no headers under ${INCLUDE_DIR}")
endif()

set(failures "")
foreach(h IN LISTS headers)
  file(STRINGS "${h}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](fastdds|fastrtps)/")
  foreach(line IN LISTS includes)
    list(APPEND failures "${h}: ${line}")
  endforeach()
endforeach()

set(tmp "${CMAKE_CURRENT_BINARY_DIR}/check_public_headers_tu.cpp")
file(WRITE "${tmp}" "#include \"${TU_HEADER}\"\n")
execute_process(
  COMMAND "${CXX}" -std=c++17 -M -I "${INCLUDE_DIR}" -I "${GENERATED_DIR}" "${tmp}"
  OUTPUT_VARIABLE deps ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling the public headers failed:\n${err}")
endif()
string(REGEX MATCHALL "[^ \t\r\n\\\\]+" dep_files "${deps}")
set(seen_generated FALSE)
foreach(f IN LISTS dep_files)
  if(f MATCHES "omni_msgs/msg/Reference\\.h$")
    set(seen_generated TRUE)
  endif()
  if(f MATCHES "/fastdds/" OR (f MATCHES "/fastrtps/" AND NOT f MATCHES "/fastrtps/utils/fixed_size_string\\.hpp$"))
    list(APPEND failures "transitively included: ${f}")
  endif()
endforeach()
if(NOT seen_generated)
  # Guards the check itself: if -M output were not parsed, nothing would fail.
  message(FATAL_ERROR "dependency list does not contain omni_msgs/msg/Reference.h; parse error?\n${deps}")
endif()

if(failures)
  list(JOIN failures "\n  " msg)
  message(FATAL_ERROR "Fast DDS leaks into public headers:\n  ${msg}")
endif()
list(LENGTH headers n)
message(STATUS "${n} public headers checked, no Fast DDS exposure")
