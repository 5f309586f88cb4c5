# Fuzz targets (clang's libFuzzer with AddressSanitizer and UndefinedBehaviorSanitizer), one per
# parser. Configured instead of the product when UNSCATTER_FUZZ is on, in a build folder of its
# own with clang:
#   cmake -S . -B build-fuzz -DUNSCATTER_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
# tests/fuzz/run.sh does that, builds and runs every target.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "UNSCATTER_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(UNSCATTER_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)

# The readers and what they use, and nothing of the engine: a build of minutes, not of the
# whole project.
add_library(unscatter_fuzz_io STATIC
  ${PROJECT_SOURCE_DIR}/core/color/color.cpp
  ${PROJECT_SOURCE_DIR}/core/scene/scene.cpp
  ${PROJECT_SOURCE_DIR}/core/scene/texture.cpp
  ${PROJECT_SOURCE_DIR}/core/profile/printer_profile.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/jpeg_markers.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_gltf.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_obj.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_ply.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_3mf.cpp
  ${PROJECT_SOURCE_DIR}/formats/mesh_vrml.cpp
  ${PROJECT_SOURCE_DIR}/formats/png_image.cpp
  ${PROJECT_SOURCE_DIR}/formats/run_deflate.cpp
  ${PROJECT_SOURCE_DIR}/formats/chart_json.cpp
  ${PROJECT_SOURCE_DIR}/formats/profile_json.cpp
  ${PROJECT_SOURCE_DIR}/formats/profile_bundle.cpp
  ${PROJECT_SOURCE_DIR}/formats/cmykw_table_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/gamut_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/pair_gamut_io.cpp
  ${PROJECT_SOURCE_DIR}/core/gamut/pair_gamut.cpp
  ${PROJECT_SOURCE_DIR}/formats/halftone_coverage_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/measured_patches_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/reflectance_curve_io.cpp
  ${PROJECT_SOURCE_DIR}/formats/atomic_output.cpp
  fuzz_input.cpp)
unscatter_target(unscatter_fuzz_io)
target_compile_options(unscatter_fuzz_io PUBLIC ${UNSCATTER_SANITIZERS} -fsanitize=fuzzer-no-link)
target_include_directories(unscatter_fuzz_io SYSTEM PRIVATE /usr/include/stb)
target_compile_definitions(unscatter_fuzz_io PRIVATE
  UNSCATTER_SOURCE_PROFILE_DIR="${PROJECT_SOURCE_DIR}/driver/profiles")
target_link_libraries(unscatter_fuzz_io
  PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE OpenImageIO::OpenImageIO PNG::PNG tinyobjloader::tinyobjloader PkgConfig::STB
          PkgConfig::ZIP PkgConfig::LIB3MF)
target_link_options(unscatter_fuzz_io PUBLIC ${UNSCATTER_SANITIZERS})

set(UNSCATTER_FUZZ_TARGETS obj gltf ply 3mf vrml texture profile_json chart_json
    measured_patches)
foreach(name ${UNSCATTER_FUZZ_TARGETS})
  if(name STREQUAL "ply" OR name STREQUAL "3mf" OR name STREQUAL "vrml")
    add_executable(fuzz_${name} fuzz_mesh_file.cpp)
    string(REPLACE "vrml" "wrl" extension ${name})
    target_compile_definitions(fuzz_${name} PRIVATE UNSCATTER_FUZZ_EXTENSION=".${extension}")
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp)
  endif()
  unscatter_target(fuzz_${name})
  target_link_libraries(fuzz_${name} PRIVATE unscatter_fuzz_io)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
list(TRANSFORM UNSCATTER_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE UNSCATTER_FUZZ_EXECUTABLES)
add_custom_target(fuzz_targets DEPENDS ${UNSCATTER_FUZZ_EXECUTABLES})
