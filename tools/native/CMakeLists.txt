# omni_native: pybind11 module over the middleware, the Python tools' backend when rclpy is
# not importable. Built for /usr/bin/python3 (Python3_EXECUTABLE of the top level), written to
# <build>/python/, where the tools find it (omni_tools/backend.py); `pip install ./tools`
# copies it into the installed package. pybind11 and the Python headers are found, or
# configure stops, in cmake/OmniDependencies.cmake (OMNI_WITH_PYTHON). The IDL texts of idl/
# (for decoding any topic in Python) come from the middleware (omni/core/interfaces.hpp, generated
# from idl/ at build time by cmake/idl_to_msg.py).
pybind11_add_module(omni_native omni_native.cpp)
target_link_libraries(omni_native PRIVATE omni_middleware)
set_target_properties(omni_native PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
