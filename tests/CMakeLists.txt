find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB MANYLIGHT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(manylight_tests ${MANYLIGHT_TEST_SOURCES})
target_link_libraries(manylight_tests PRIVATE manylight_lib GTest::gtest GTest::gtest_main)
target_compile_definitions(manylight_tests PRIVATE
  MANYLIGHT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
  MANYLIGHT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MANYLIGHT_BINARY="$<TARGET_FILE:manylight>")
# Each test is its own CTest entry so that the summary counts them and they run in parallel.
gtest_discover_tests(manylight_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
if(MANYLIGHT_PYTHON)
  add_subdirectory(python)
endif()
