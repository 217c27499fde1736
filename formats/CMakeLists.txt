# SPDX-License-Identifier: MIT
# probebake formats: the probe file's reader, writer and runtime interpolation that engines
# embed (SPEC.md). C++17 standard library only, MIT licence (LICENSE here). Builds inside the
# probebake tree (add_subdirectory) or on its own: cmake -S formats -B build && cmake --build
# build && cmake --install build --prefix PREFIX. Its version is the library's, not the app's.
cmake_minimum_required(VERSION 3.20)
project(probebake_formats VERSION 1.4.4 LANGUAGES CXX)
if(NOT DEFINED PROBEBAKE_WARNINGS)  # standalone: the same warnings the tree uses
  set(PROBEBAKE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endif()

add_library(probebake_formats
  src/crc32c.cpp
  src/sh.cpp
  src/sh_high.cpp
  src/punctual.cpp
  src/probe_file.cpp
  src/interpolation.cpp
  src/irradiance_difference.cpp
  src/engine_sh.cpp
)
add_library(probebake::formats ALIAS probebake_formats)
target_include_directories(probebake_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(probebake_formats PUBLIC cxx_std_17)
target_compile_options(probebake_formats PRIVATE ${PROBEBAKE_WARNINGS})
set_target_properties(probebake_formats PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(probebake_formats PROPERTIES EXPORT_NAME formats)

# cmake --install: the formats library, its headers and a package config, so an engine build
# can find_package(probebake) and link probebake::formats (nothing else).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS probebake_formats EXPORT probebakeTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/probebake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES SPEC.md LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/probebake)
install(EXPORT probebakeTargets NAMESPACE probebake::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probebake)
configure_package_config_file(probebakeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/probebakeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probebake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/probebakeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/probebakeConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/probebakeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/probebake)

# pkg-config, for builds that do not use CMake: pkg-config --cflags --libs probebake-formats
# The prefix relative to the .pc file's folder, so `cmake --install --prefix P` relocates it.
file(RELATIVE_PATH PC_PREFIX_FROM_PCDIR "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(probebake-formats.pc.in ${CMAKE_CURRENT_BINARY_DIR}/probebake-formats.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/probebake-formats.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
