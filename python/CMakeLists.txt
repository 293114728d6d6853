# The `manylight` Python module: build/python/manylight.cpython-*.so, for /usr/bin/python3.
#   PYTHONPATH=build/python /usr/bin/python3 -c "import manylight"
# The static library goes into a shared object, so it is compiled position-independent; without
# semantic interposition the compiler still inlines and calls directly as in an executable.
set_target_properties(manylight_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(manylight_lib PRIVATE -fno-semantic-interposition)
pybind11_add_module(manylight_python NO_EXTRAS module.cpp render_call.cpp numpy_image.cpp report_call.cpp)
set_target_properties(manylight_python PROPERTIES OUTPUT_NAME manylight
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(manylight_python PRIVATE manylight_lib)
