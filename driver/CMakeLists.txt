# The print job as hosts run it, the `unscatter` command line, and the shipped printer profiles.
add_library(unscatter_driver STATIC print_job.cpp demo_model.cpp)
unscatter_target(unscatter_driver)
target_link_libraries(unscatter_driver PUBLIC unscatter_formats unscatter_core)

add_executable(unscatter main.cpp cli_progress.cpp)
unscatter_target(unscatter)
target_link_libraries(unscatter PRIVATE unscatter_driver unscatter_calibration unscatter_formats
                                        unscatter_core CLI11::CLI11)
target_compile_definitions(unscatter PRIVATE UNSCATTER_VERSION="${PROJECT_VERSION}")
