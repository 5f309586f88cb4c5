# Installation layout and the .deb (CPack): binary, driver library under lib/unscatter/drivers,
# the ABI header, pkg-config and CMake config files, profiles, and a man page from --help.
install(TARGETS unscatter RUNTIME DESTINATION bin)
install(TARGETS unscatter_j750_driver LIBRARY DESTINATION lib/unscatter/drivers)
if(TARGET unscatter_mpi)
  install(TARGETS unscatter_mpi LIBRARY DESTINATION lib/unscatter)  # loaded under mpirun only
endif()
install(FILES ${PROJECT_SOURCE_DIR}/driver/include/unscatter/driver_abi.h DESTINATION include/unscatter)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/driver/profiles/ DESTINATION share/unscatter/profiles)

# Hosts build against the header only: an interface target for CMake, a .pc file for the rest.
install(TARGETS unscatter_abi EXPORT unscatterTargets)
install(EXPORT unscatterTargets NAMESPACE unscatter:: DESTINATION lib/cmake/unscatter)
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/unscatterConfig.cmake
  "# unscatter::abi: the print-driver ABI header (driver_abi.h).\n"
  "include(\${CMAKE_CURRENT_LIST_DIR}/unscatterTargets.cmake)\n"
  "get_filename_component(UNSCATTER_PREFIX \"\${CMAKE_CURRENT_LIST_DIR}/../../..\" ABSOLUTE)\n"
  "set(UNSCATTER_DRIVER_DIR \"\${UNSCATTER_PREFIX}/lib/unscatter/drivers\")\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/unscatterConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/unscatterConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/unscatterConfigVersion.cmake
        DESTINATION lib/cmake/unscatter)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/unscatter-driver.pc.in
               ${CMAKE_CURRENT_BINARY_DIR}/unscatter-driver.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/unscatter-driver.pc DESTINATION lib/pkgconfig)

find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/unscatter.1
    COMMAND ${HELP2MAN} --no-info --name "scattering-compensating print driver for PolyJet printers"
            --output ${CMAKE_CURRENT_BINARY_DIR}/unscatter.1 $<TARGET_FILE:unscatter>
    DEPENDS unscatter VERBATIM)
  add_custom_target(man_page ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/unscatter.1)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/unscatter.1 DESTINATION share/man/man1)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME unscatter)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "unscatter authors <unscatter@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Scattering-compensating print driver for full-colour PolyJet printers")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)
