# omni_npm_install(PREFIX_VAR TESTS): the tests of the calling directory read with the
# ecosystem's own npm packages. The packages of its package.json are installed at configure
# time into <binary dir>/npm (gitignored), again whenever package.json changes, and PREFIX_VAR
# is set to that prefix. If npm fails, configure warns and the TESTS (e.g. "foxglove.*") still
# run and fail, saying why: they are never skipped.
function(omni_npm_install prefix_var tests)
  set(_npm_prefix "${CMAKE_CURRENT_BINARY_DIR}/npm")
  set(_pkg "${CMAKE_CURRENT_SOURCE_DIR}/package.json")
  set(_stamp "${_npm_prefix}/.installed")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_pkg}")
  if(OMNI_NPM_EXECUTABLE AND (NOT EXISTS "${_stamp}" OR "${_pkg}" IS_NEWER_THAN "${_stamp}"))
    file(MAKE_DIRECTORY "${_npm_prefix}")
    configure_file("${_pkg}" "${_npm_prefix}/package.json" COPYONLY)
    execute_process(COMMAND "${OMNI_NPM_EXECUTABLE}" install --prefix "${_npm_prefix}" --no-audit --no-fund
                    RESULT_VARIABLE _npm_rc OUTPUT_QUIET ERROR_VARIABLE _npm_err)
    if(_npm_rc EQUAL 0)
      file(WRITE "${_stamp}" "ok\n")
    else()
      file(RELATIVE_PATH _dir "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
      message(WARNING "${_dir}: npm install failed (${_npm_rc}): ${_npm_err}\n"
                      "The ${tests} tests will fail until it succeeds.")
    endif()
  endif()
  set(${prefix_var} "${_npm_prefix}" PARENT_SCOPE)
endfunction()
