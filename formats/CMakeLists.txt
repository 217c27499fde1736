add_library(probebake_formats
  src/crc32c.cpp
  src/sh.cpp
  src/sh_high.cpp
  src/probe_file.cpp
  src/interpolation.cpp
  src/irradiance_difference.cpp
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
install(FILES SPEC.md DESTINATION ${CMAKE_INSTALL_DATADIR}/probebake)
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
