find_package(GTest REQUIRED)

# One test executable per *_test.cpp file found beside the code it tests or under tests/.
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/core/*_test.cpp
  ${PROJECT_SOURCE_DIR}/formats/*_test.cpp
  ${PROJECT_SOURCE_DIR}/calibration/*_test.cpp
  ${PROJECT_SOURCE_DIR}/driver/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)

add_library(unscatter_test_support STATIC test_support.cpp)
unscatter_target(unscatter_test_support)
target_link_libraries(unscatter_test_support PUBLIC unscatter_driver unscatter_calibration unscatter_formats unscatter_core GTest::gtest)
target_compile_definitions(unscatter_test_support PUBLIC
  UNSCATTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UNSCATTER_BINARY="$<TARGET_FILE:unscatter>")
target_include_directories(unscatter_test_support SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(unscatter_test_support PRIVATE PNG::PNG)

include(GoogleTest)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  unscatter_target(${name})
  target_link_libraries(${name} PRIVATE unscatter_test_support GTest::gtest_main)
  add_dependencies(${name} unscatter)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
