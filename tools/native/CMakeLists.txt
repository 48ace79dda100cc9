# omni_native: pybind11 module over the middleware, the Python tools' backend
# when rclpy is not importable. Built for /usr/bin/python3 (Python3_EXECUTABLE
# of the top level), written to <build>/python/ (tools put it on sys.path via
# OMNI_NATIVE_PATH or PYTHONPATH).
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND OR NOT Python3_Development.Module_FOUND)
  message(WARNING "pybind11 or Python development files missing (apt-get install pybind11-dev python3-dev): "
                  "omni_native not built; the tools.python test will fail")
  return()
endif()
pybind11_add_module(omni_native omni_native.cpp)
target_link_libraries(omni_native PRIVATE omni_middleware)
set_target_properties(omni_native PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
