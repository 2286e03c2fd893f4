# Installs vfc's C library (built by cargo), its headers and a CMake package,
# so that `find_package(vfc)` and `target_link_libraries(app vfc::vfc)` work
# from the install prefix:
#
#   cargo build --release -p vfc-c
#   cmake -S bindings/c -B build/vfc -DVFC_LIBRARY=$PWD/target/release/libvfc_c.so
#   cmake --install build/vfc --prefix /opt/vfc
cmake_minimum_required(VERSION 3.16)
project(vfc VERSION 0.1.0 LANGUAGES C)

set(VFC_LIBRARY "" CACHE FILEPATH "libvfc_c.so (or libvfc_c.a) built by cargo")
if(NOT EXISTS "${VFC_LIBRARY}")
  message(FATAL_ERROR "set VFC_LIBRARY to the library cargo built (target/release/libvfc_c.so), not `${VFC_LIBRARY}`")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
get_filename_component(vfc_library_name "${VFC_LIBRARY}" NAME)

install(FILES "${VFC_LIBRARY}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/vfc.h include/vfc.hpp DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
configure_package_config_file(cmake/vfcConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/vfcConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/vfc")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/vfcConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/vfcConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/vfcConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/vfc")
