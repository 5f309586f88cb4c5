# File formats: meshes, images, the printer's slice stack, profile JSON.
file(GLOB FORMATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER FORMATS_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(unscatter_formats STATIC ${FORMATS_SOURCES})
unscatter_target(unscatter_formats)
target_include_directories(unscatter_formats SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(unscatter_formats
  PUBLIC unscatter_core nlohmann_json::nlohmann_json
  PRIVATE OpenImageIO::OpenImageIO PNG::PNG tinyobjloader::tinyobjloader PkgConfig::STB PkgConfig::ZIP PkgConfig::LIB3MF)
set_target_properties(unscatter_formats PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(unscatter_formats PRIVATE
  UNSCATTER_SOURCE_PROFILE_DIR="${PROJECT_SOURCE_DIR}/driver/profiles")
