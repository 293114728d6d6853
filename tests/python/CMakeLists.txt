# The Python tests (pytest from Debian, /usr/bin/python3), one CTest entry per file so that
# they run in parallel: the module against the command line, the report in Chromium, and the
# bench side (runs files, plots).
set(MANYLIGHT_PYTEST_ENV
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "MANYLIGHT_EXE=$<TARGET_FILE:manylight>"
  "PYTHONDONTWRITEBYTECODE=1")
if(MANYLIGHT_SANITIZE)
  # CPython is not instrumented: the ASan runtime must be loaded before it (LD_PRELOAD) to
  # take an instrumented extension, and libstdc++ with it (CPython does not link it, and
  # ASan's __cxa_throw interceptor, resolved at start-up, otherwise aborts on the first C++
  # exception); CPython's own memory, kept until exit, is not a leak of ours (the C++ tests
  # check leaks). The browser test starts Chromium without these.
  foreach(lib libasan.so libstdc++.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${lib}
      OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND MANYLIGHT_PRELOAD ${path})
  endforeach()
  list(JOIN MANYLIGHT_PRELOAD ":" MANYLIGHT_PRELOAD)
  list(APPEND MANYLIGHT_PYTEST_ENV "LD_PRELOAD=${MANYLIGHT_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0")
endif()
foreach(name module report_browser plots)
  add_test(NAME python_${name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${name} PROPERTIES ENVIRONMENT "${MANYLIGHT_PYTEST_ENV}" TIMEOUT 300)
endforeach()
