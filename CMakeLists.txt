cmake_minimum_required(VERSION 3.25)
project(unscatter VERSION 0.1.0 LANGUAGES C CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(ZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF)  # 3MF models (lib3mf 1.8)

set(UNSCATTER_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# Headers of third-party libraries are included as system headers so that their warnings
# do not drown ours.
function(unscatter_target name)
  target_compile_options(${name} PRIVATE ${UNSCATTER_WARNINGS})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
endfunction()

# A fuzzing build (tests/fuzz/run.sh): only the parsers, instrumented, with clang.
option(UNSCATTER_FUZZ "Build the libFuzzer targets of tests/fuzz instead of the product" OFF)
if(UNSCATTER_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(core)
add_subdirectory(formats)
add_subdirectory(calibration)
add_subdirectory(driver)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

add_subdirectory(packaging)
