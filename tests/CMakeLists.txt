find_package(GTest REQUIRED)

# One test executable per *_test.cpp file found beside the code it tests or under tests/.
file(GLOB_RECURSE TEST_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/core/*_test.cpp
  ${PROJECT_SOURCE_DIR}/formats/*_test.cpp
  ${PROJECT_SOURCE_DIR}/calibration/*_test.cpp
  ${PROJECT_SOURCE_DIR}/driver/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)

add_library(unscatter_test_support STATIC test_support.cpp browser_check.cpp)
unscatter_target(unscatter_test_support)
target_link_libraries(unscatter_test_support PUBLIC unscatter_host unscatter_driver unscatter_calibration unscatter_formats unscatter_core GTest::gtest)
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
  # The compensate tests print whole charts; one of them runs the 20 mm slab chart twice (about
  # 4 minutes alone, twice that beside another test).
  if(name STREQUAL "compensate_test")
    set(test_timeout 1500)
  else()
    set(test_timeout 600)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${test_timeout})
endforeach()

# The driver ABI from C: a minimal C99 host, a driver of the wrong ABI version, and a C++
# compile check of the header, all with warnings as errors.
add_executable(c_host c_host/c_host.c)
set_target_properties(c_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_host PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(c_host PRIVATE unscatter_abi ${CMAKE_DL_LIBS})

add_library(bad_abi_driver SHARED c_host/bad_abi_driver.c)
set_target_properties(bad_abi_driver PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-drivers/bad)
target_compile_options(bad_abi_driver PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(bad_abi_driver PRIVATE unscatter_abi)

add_executable(abi_header_check c_host/abi_header_check.cpp)
target_compile_options(abi_header_check PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(abi_header_check PRIVATE unscatter_abi)
add_test(NAME AbiHeader.CompilesAsCxx COMMAND abi_header_check)

target_compile_definitions(unscatter_test_support PUBLIC
  UNSCATTER_C_HOST="$<TARGET_FILE:c_host>"
  UNSCATTER_J750_DRIVER="$<TARGET_FILE:unscatter_j750_driver>"
  UNSCATTER_BAD_DRIVER_DIR="${CMAKE_BINARY_DIR}/test-drivers/bad")
target_link_libraries(unscatter_test_support PUBLIC PkgConfig::ZIP)
foreach(src ${TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_dependencies(${name} c_host bad_abi_driver unscatter_j750_driver)
endforeach()

# The .deb: contents, install into a temporary root, run the installed binary and C host.
add_test(NAME Package.InstallsAndRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Package.InstallsAndRuns PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)

# The 3MF reader's test writes its packages with lib3mf.
target_link_libraries(mesh_3mf_test PRIVATE PkgConfig::LIB3MF)

# Scale-out: the MPI tests run `mpirun -n 2 unscatter ...` where the plug-in was built.
if(TARGET unscatter_mpi)
  target_compile_definitions(unscatter_test_support PUBLIC
    UNSCATTER_MPI_PLUGIN="$<TARGET_FILE:unscatter_mpi>")
endif()
