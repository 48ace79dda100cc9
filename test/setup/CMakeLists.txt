# The set-up of a fresh machine: every file configure found belongs to a package of
# bringup/debian-packages.txt or to its dependencies, and bringup/missing_packages.sh takes a
# package that Provides a listed name (NodeSource's nodejs for npm) as installed.
#
#   setup.package_list                      the list covers <build>/omni-found-files.txt
#   setup.package_list_notices_a_missing_one  the same check without pybind11-dev fails,
#                                           naming pybind11's files and their package
#   setup.missing_packages                  missing_packages.sh on this machine's list and on
#                                           a list with a name no package provides
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_package_list.py)
set(_found ${PROJECT_BINARY_DIR}/omni-found-files.txt)
add_test(NAME setup.package_list COMMAND ${Python3_EXECUTABLE} ${_check} ${_found} ${OMNI_PACKAGE_LIST})
add_test(NAME setup.package_list_notices_a_missing_one
  COMMAND ${Python3_EXECUTABLE} ${_check} ${_found} ${OMNI_PACKAGE_LIST} --without pybind11-dev)
set_tests_properties(setup.package_list_notices_a_missing_one PROPERTIES
  PASS_REGULAR_EXPRESSION "FAIL: [^\n]*pybind11[^\n]* belongs to pybind11-dev")
add_test(NAME setup.missing_packages
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_missing_packages.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(setup.package_list setup.package_list_notices_a_missing_one setup.missing_packages
  PROPERTIES TIMEOUT 120)
