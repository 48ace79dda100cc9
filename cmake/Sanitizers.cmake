# OMNI_SANITIZE: build everything (libraries, executables, tests) with a sanitizer.
#   ""       no sanitizer (default)
#   address  AddressSanitizer + UndefinedBehaviorSanitizer; UB is fatal
#            (-fno-sanitize-recover=undefined) so a ctest run fails on the first report
#   thread   ThreadSanitizer
# Debian's Fast DDS, fastcdr, yaml-cpp, GoogleTest and libstdc++ are not instrumented;
# config/sanitizers/*.supp and the *_OPTIONS the CI exports (.ci/run) cover what that implies.
# thread: run with TSAN_OPTIONS=suppressions=<src>/config/sanitizers/tsan.supp (every entry
# is inside libfastrtps, with its reason; docs/testing.md has the commands).
# Under TSan the controller's exp_lanes has no target_clones (__SANITIZE_THREAD__): TSan
# instruments the ifunc resolver, which the loader runs before TSan is initialised.
set(OMNI_SANITIZE "" CACHE STRING "Sanitizer build: \"\", address (ASan+UBSan) or thread (TSan)")
set_property(CACHE OMNI_SANITIZE PROPERTY STRINGS "" address thread)

if(OMNI_SANITIZE STREQUAL "")
  return()
elseif(OMNI_SANITIZE STREQUAL "address")
  set(_omni_san_flags -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
elseif(OMNI_SANITIZE STREQUAL "thread")
  set(_omni_san_flags -fsanitize=thread -fno-omit-frame-pointer)
else()
  message(FATAL_ERROR "OMNI_SANITIZE must be empty, \"address\" or \"thread\", not \"${OMNI_SANITIZE}\"")
endif()

message(STATUS "omni: sanitizer build OMNI_SANITIZE=${OMNI_SANITIZE}")
# -O1 -g keeps stack traces readable and the build reasonably fast; keeps -DNDEBUG of
# the chosen build type so asserts behave as in the normal build.
add_compile_options(${_omni_san_flags} -g -O1)
add_link_options(${_omni_san_flags})
set(OMNI_SANITIZER_SUPPRESSIONS_DIR ${CMAKE_CURRENT_LIST_DIR}/../config/sanitizers)
unset(_omni_san_flags)
