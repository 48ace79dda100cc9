# Every outside dependency of the build, the tests, the Python tools and the main job, found
# in one place. A missing one stops configure with the Debian package that provides it
# (bringup/debian-packages.txt lists them all; bringup/setup.sh installs them). An optional
# part is left out only when its option says so, never because something is missing:
#
#   OMNI_WITH_DDS      the middleware, components and graph tools (Fast DDS)
#   OMNI_WITH_PYTHON   the native module omni_native and the Python tools' tests
#   OMNI_WITH_INTEROP  the second DDS vendor's tests (Cyclone DDS)
#   OMNI_WITH_ROSIDL   the ROS 2 rosidl build of idl/omni_msgs (ros2.omni_msgs_rosidl)
#   OMNI_WITH_NODE     the tests that read with Foxglove's npm packages (Node.js, npm)
#
# Each file found is written to <build>/omni-found-files.txt (variable, path), which the test
# setup.package_list checks against the package list with dpkg -S.

set(OMNI_PACKAGE_LIST "${PROJECT_SOURCE_DIR}/bringup/debian-packages.txt"
    CACHE FILEPATH "The Debian package list that configure errors and setup.package_list refer to")

function(_omni_missing what deb)
  message(FATAL_ERROR
    "${what} not found: install the Debian package(s) ${deb} "
    "(listed in bringup/debian-packages.txt; bringup/setup.sh installs them)${ARGN}")
endfunction()

# omni_find_package(<Name> DEB <debian packages> [find_package arguments...])
macro(omni_find_package name)
  cmake_parse_arguments(_ofp "" "DEB;WHY" "" ${ARGN})
  find_package(${name} ${_ofp_UNPARSED_ARGUMENTS})
  if(NOT ${name}_FOUND)
    if(_ofp_WHY)
      _omni_missing("${name} (${_ofp_WHY})" "${_ofp_DEB}")
    else()
      _omni_missing("${name}" "${_ofp_DEB}")
    endif()
  endif()
endmacro()

# omni_find_program(<VAR> <program> DEB <debian package> [WHY text])
function(omni_find_program var program)
  cmake_parse_arguments(_ofg "" "DEB;WHY" "" ${ARGN})
  find_program(${var} ${program})
  if(NOT ${var})
    _omni_missing("program '${program}' (${_ofg_WHY})" "${_ofg_DEB}")
  endif()
endfunction()

# omni_find_file(<VAR> <file> DEB <debian package> WHY <text> PATHS <dirs>)
function(omni_find_file var file)
  cmake_parse_arguments(_off "" "DEB;WHY" "PATHS" ${ARGN})
  find_file(${var} ${file} PATHS ${_off_PATHS} NO_DEFAULT_PATH)
  if(NOT ${var})
    _omni_missing("${file} (${_off_WHY})" "${_off_DEB}")
  endif()
endfunction()

# omni_python_module(<VAR> <module> DEB <debian package> WHY <text>): the module's file, as
# /usr/bin/python3 (Python3_EXECUTABLE) imports it.
function(omni_python_module var module)
  cmake_parse_arguments(_opm "" "DEB;WHY" "" ${ARGN})
  if(DEFINED CACHE{${var}} AND EXISTS "${${var}}")
    return()
  endif()
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c "import ${module} as m, os; print(os.path.realpath(m.__file__))"
    RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    _omni_missing("Python module '${module}' for ${Python3_EXECUTABLE} (${_opm_WHY})" "${_opm_DEB}")
  endif()
  set(${var} "${_out}" CACHE FILEPATH "Python module ${module} (${_opm_DEB})" FORCE)
endfunction()

# --- always ------------------------------------------------------------------------------
omni_find_package(Eigen3 DEB libeigen3-dev 3.3 NO_MODULE)
omni_find_package(yaml-cpp DEB libyaml-cpp-dev)
# The omni command line's parser (bringup/src/cli.cpp).
omni_find_package(CLI11 DEB libcli11-dev CONFIG)
find_package(Threads REQUIRED)
omni_find_package(PkgConfig DEB pkg-config)
# Chunk compression of recordings (omni record --compression zstd|lz4), as rosbag2 does it.
pkg_check_modules(OMNI_ZSTD IMPORTED_TARGET libzstd)
if(NOT OMNI_ZSTD_FOUND)
  _omni_missing("libzstd (pkg-config, omni record --compression zstd)" libzstd-dev)
endif()
pkg_check_modules(OMNI_LZ4 IMPORTED_TARGET liblz4)
if(NOT OMNI_LZ4_FOUND)
  _omni_missing("liblz4 (pkg-config, omni record --compression lz4)" liblz4-dev)
endif()
omni_find_program(OMNI_NINJA_EXECUTABLE ninja DEB ninja-build WHY "the build and the ROS 2 package test")
if(OMNI_BUILD_TESTS)
  omni_find_package(GTest DEB "libgtest-dev libgmock-dev" WHY "the test suite")
  omni_find_program(OMNI_READELF_EXECUTABLE readelf DEB binutils WHY "the component-library test reads what a library links")
endif()
if(OMNI_BUILD_BENCHMARKS)
  omni_find_package(benchmark DEB libbenchmark-dev WHY "test/bench")
endif()

# The plots of the main job, the report and the study (numpy, matplotlib) need Debian's Python.
if(NOT EXISTS "${Python3_EXECUTABLE}")
  _omni_missing("Python interpreter ${Python3_EXECUTABLE}" "python3")
endif()
omni_python_module(OMNI_PY_NUMPY numpy DEB python3-numpy WHY "plots, study tables, tools")
omni_python_module(OMNI_PY_MATPLOTLIB matplotlib DEB python3-matplotlib WHY "plots, omni-monitor")

if(OMNI_WITH_DDS)
  omni_find_program(FASTDDSGEN_EXECUTABLE fastddsgen DEB fastddsgen WHY "generates the wire types from idl/")
  omni_find_package(fastcdr DEB libfastcdr-dev)
  omni_find_package(fastrtps DEB libfastrtps-dev)
  omni_find_program(OMNI_FASTDDS_TOOL fastdds DEB fastdds-tools WHY "discovery servers of the hosts tests")
  omni_find_package(OpenSSL DEB libssl-dev WHY "DDS Security keystores")
  omni_find_program(OMNI_OPENSSL_EXECUTABLE openssl DEB openssl WHY "the security tests cross-check with it")
  pkg_check_modules(OMNI_HTTPLIB IMPORTED_TARGET cpp-httplib)
  if(NOT OMNI_HTTPLIB_FOUND)
    _omni_missing("cpp-httplib (pkg-config)" libcpp-httplib-dev)
  endif()
  omni_find_package(nlohmann_json DEB nlohmann-json3-dev 3)
  # The Foxglove bridge's WebSocket server (components/foxglove): websocketpp over Boost.Asio.
  omni_find_package(websocketpp DEB libwebsocketpp-dev WHY "the Foxglove bridge's WebSocket server" CONFIG)
  omni_find_package(Boost DEB libboost-dev WHY "Boost.Asio, under websocketpp (the Foxglove bridge)" 1.71 CONFIG)
  if(OMNI_BUILD_TESTS)
    omni_find_program(OMNI_IP_EXECUTABLE ip DEB iproute2 WHY "network namespaces of the hosts tests")
  endif()
endif()

if(OMNI_WITH_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(NOT Python3_Development.Module_FOUND)
    _omni_missing("Python development files for ${Python3_EXECUTABLE}" python3-dev
                  "; or configure with -DOMNI_WITH_PYTHON=OFF")
  endif()
  omni_find_package(pybind11 DEB pybind11-dev WHY "the native module omni_native" CONFIG)
  # pip install --no-build-isolation ./tools into a venv made with --system-site-packages.
  omni_python_module(OMNI_PY_VENV ensurepip DEB python3-venv WHY "python3 -m venv for the tools")
  omni_python_module(OMNI_PY_PIP pip DEB python3-pip WHY "pip install ./tools")
  omni_python_module(OMNI_PY_SETUPTOOLS setuptools DEB python3-setuptools WHY "pip install ./tools")
  omni_python_module(OMNI_PY_WHEEL wheel DEB python3-wheel WHY "pip install ./tools")
endif()

if(OMNI_WITH_INTEROP AND OMNI_BUILD_TESTS)
  omni_find_package(CycloneDDS DEB cyclonedds-dev WHY "interop tests with a second DDS vendor" CONFIG)
  omni_find_program(OMNI_CYCLONE_IDLC idlc DEB cyclonedds-tools WHY "Cyclone's IDL compiler")
endif()

if(OMNI_WITH_ROSIDL AND OMNI_BUILD_TESTS)
  omni_find_file(OMNI_AMENT_CMAKE_CONFIG ament_cmakeConfig.cmake DEB ament-cmake WHY "ros2.omni_msgs_rosidl"
                 PATHS /usr/share/ament_cmake/cmake /usr/lib/cmake/ament_cmake)
  omni_find_file(OMNI_ROSIDL_CMAKE_CONFIG rosidl_cmakeConfig.cmake DEB rosidl-cmake WHY "ros2.omni_msgs_rosidl"
                 PATHS /usr/share/rosidl_cmake/cmake /usr/lib/cmake/rosidl_cmake)
  omni_find_file(OMNI_ROSIDL_GENERATOR_CPP_CONFIG rosidl_generator_cppConfig.cmake DEB rosidl-generator-c-cpp
                 WHY "ros2.omni_msgs_rosidl"
                 PATHS /usr/share/rosidl_generator_cpp/cmake /usr/lib/cmake/rosidl_generator_cpp)
  omni_python_module(OMNI_PY_ROSIDL_PARSER rosidl_parser DEB python3-rosidl WHY "ros2.omni_msgs_rosidl")
endif()

if(OMNI_WITH_NODE AND OMNI_BUILD_TESTS)
  omni_find_program(OMNI_NODE_EXECUTABLE node DEB nodejs WHY "tests with Foxglove's npm readers")
  omni_find_program(OMNI_NPM_EXECUTABLE npm DEB npm WHY "installs Foxglove's npm readers into the build")
endif()

# --- the record of what was found, for setup.package_list ----------------------------------
function(_omni_collect_targets dir out)
  get_property(_t DIRECTORY "${dir}" PROPERTY IMPORTED_TARGETS)
  get_property(_subs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(_s IN LISTS _subs)
    _omni_collect_targets("${_s}" _more)
    list(APPEND _t ${_more})
  endforeach()
  set(${out} "${_t}" PARENT_SCOPE)
endfunction()

function(omni_write_found_files)
  set(_lines "")
  set(_skip_prefixes "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}")
  macro(_omni_add kind path)
    set(_p "${path}")
    set(_keep TRUE)
    if(NOT IS_ABSOLUTE "${_p}" OR NOT EXISTS "${_p}")
      set(_keep FALSE)
    endif()
    foreach(_pre IN LISTS _skip_prefixes)
      string(FIND "${_p}" "${_pre}/" _at)
      if(_at EQUAL 0 OR _p STREQUAL _pre)
        set(_keep FALSE)
      endif()
    endforeach()
    if(_keep)
      list(APPEND _lines "${kind}\t${_p}")
    endif()
  endmacro()
  # Cache entries: find_program / find_file / find_library / find_path and <Pkg>_DIR results.
  get_property(_vars DIRECTORY "${PROJECT_SOURCE_DIR}" PROPERTY CACHE_VARIABLES)
  foreach(_v IN LISTS _vars)
    get_property(_type CACHE "${_v}" PROPERTY TYPE)
    if(_v MATCHES "^CMAKE_" AND NOT _v MATCHES "^CMAKE_(CXX|C)_COMPILER$|^CMAKE_MAKE_PROGRAM$")
      continue()
    endif()
    if(_v STREQUAL "OMNI_PACKAGE_LIST" OR _v MATCHES "^FETCHCONTENT")
      continue()
    endif()
    if(_type STREQUAL "FILEPATH" OR _type STREQUAL "PATH" OR _v MATCHES "_DIR$")
      foreach(_p IN LISTS ${_v})
        _omni_add("${_v}" "${_p}")
      endforeach()
    endif()
  endforeach()
  # Imported targets: their library files and include directories.
  _omni_collect_targets("${PROJECT_SOURCE_DIR}" _targets)
  list(REMOVE_DUPLICATES _targets)
  foreach(_t IN LISTS _targets)
    if(NOT TARGET ${_t})
      continue()  # imported in a subdirectory only (not global): found again there by a find above
    endif()
    get_target_property(_kind ${_t} TYPE)
    if(_kind STREQUAL "INTERFACE_LIBRARY")
      set(_props INTERFACE_INCLUDE_DIRECTORIES)
    else()
      set(_props IMPORTED_LOCATION IMPORTED_LOCATION_RELEASE IMPORTED_LOCATION_RELWITHDEBINFO
                 IMPORTED_LOCATION_NONE IMPORTED_LOCATION_NOCONFIG INTERFACE_INCLUDE_DIRECTORIES)
    endif()
    foreach(_prop IN LISTS _props)
      get_target_property(_vals ${_t} ${_prop})
      if(_vals)
        foreach(_p IN LISTS _vals)
          if(NOT _p MATCHES "\\$<")
            _omni_add("${_t}" "${_p}")
          endif()
        endforeach()
      endif()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES _lines)
  list(JOIN _lines "\n" _text)
  file(WRITE "${PROJECT_BINARY_DIR}/omni-found-files.txt"
       "# What configure found (variable or imported target, path); checked by setup.package_list.\n${_text}\n")
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL omni_write_found_files)
