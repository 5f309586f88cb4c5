# `unscatter calibrate`: material albedos and the RGB -> CMYKW table of a profile.
file(GLOB CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER CALIBRATION_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(unscatter_calibration STATIC ${CALIBRATION_SOURCES})
unscatter_target(unscatter_calibration)
target_link_libraries(unscatter_calibration PUBLIC unscatter_formats unscatter_core)
