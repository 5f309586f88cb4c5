# The compensation core: no file formats, no command line. One folder per pipeline stage.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER CORE_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(unscatter_core STATIC ${CORE_SOURCES})
unscatter_target(unscatter_core)
target_link_libraries(unscatter_core PUBLIC OpenVDB::openvdb TBB::tbb glm::glm embree)
set_target_properties(unscatter_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
