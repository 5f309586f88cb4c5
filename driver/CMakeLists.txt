# The print driver (a shared library behind the C ABI of include/unscatter/driver_abi.h), the
# `unscatter` host that loads drivers, and the shipped printer profiles.
add_library(unscatter_abi INTERFACE)
target_include_directories(unscatter_abi INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)

# The print job (model in, job folder out), shared by the driver library and tests.
add_library(unscatter_driver STATIC print_job.cpp job_settings.cpp chart_model.cpp checkpoint.cpp
                                    chart_measure.cpp job_report.cpp tray_job.cpp)
unscatter_target(unscatter_driver)
target_link_libraries(unscatter_driver PUBLIC unscatter_formats unscatter_core unscatter_abi)
set_target_properties(unscatter_driver PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The J750 driver. Only the entry point is exported; drivers live in lib/unscatter/drivers so
# the host finds them beside itself, in the build tree and once installed.
add_library(unscatter_j750_driver SHARED j750_driver.cpp)
unscatter_target(unscatter_j750_driver)
target_link_libraries(unscatter_j750_driver PRIVATE unscatter_driver unscatter_abi)
target_compile_definitions(unscatter_j750_driver PRIVATE UNSCATTER_VERSION="${PROJECT_VERSION}")
set_target_properties(unscatter_j750_driver PROPERTIES
  OUTPUT_NAME unscatter-j750
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/unscatter/drivers)
target_link_options(unscatter_j750_driver PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)

# The parts of the `unscatter` host that unit tests link; the rest is tested through the binary.
add_library(unscatter_host STATIC slab_report.cpp)
unscatter_target(unscatter_host)
target_link_libraries(unscatter_host PUBLIC unscatter_core)

add_executable(unscatter main.cpp command_common.cpp print_command.cpp predict_command.cpp
                         profiles_command.cpp calibrate_command.cpp slab_command.cpp
                         demo_model_command.cpp chart_command.cpp evaluate_command.cpp
                         cli_progress.cpp driver_loader.cpp demo_model.cpp prediction_report.cpp
                         tray_file.cpp calibration_chart_command.cpp scale_out.cpp
                         volume_study_command.cpp pair_gamut_command.cpp)
unscatter_target(unscatter)
target_link_libraries(unscatter PRIVATE unscatter_host unscatter_abi unscatter_driver
                                        unscatter_calibration unscatter_formats unscatter_core
                                        CLI11::CLI11 ${CMAKE_DL_LIBS})
target_compile_definitions(unscatter PRIVATE UNSCATTER_VERSION="${PROJECT_VERSION}"
  UNSCATTER_SYSTEM_DRIVER_DIR="/usr/lib/unscatter/drivers")
set_target_properties(unscatter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_dependencies(unscatter unscatter_j750_driver)

# Scale-out (DESIGN section 1): the MPI plug-in, built where OpenMPI is installed. The host
# dlopens it only when mpirun started it, so `unscatter` itself never links MPI.
find_package(MPI COMPONENTS C QUIET)
option(UNSCATTER_MPI "Build the MPI plug-in (mpirun -n K unscatter predict|print)" ${MPI_C_FOUND})
if(UNSCATTER_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  add_library(unscatter_mpi MODULE mpi_plugin.cpp)
  unscatter_target(unscatter_mpi)
  target_link_libraries(unscatter_mpi PRIVATE MPI::MPI_C unscatter_abi)
  target_compile_definitions(unscatter_mpi PRIVATE OMPI_SKIP_MPICXX)
  set_target_properties(unscatter_mpi PROPERTIES
    OUTPUT_NAME unscatter-mpi
    PREFIX lib
    CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/unscatter)
  add_dependencies(unscatter unscatter_mpi)
endif()
