add_library(probebake_formats
  src/crc32c.cpp
  src/sh.cpp
  src/probe_file.cpp
  src/interpolation.cpp
)
add_library(probebake::formats ALIAS probebake_formats)
target_include_directories(probebake_formats PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(probebake_formats PUBLIC cxx_std_17)
target_compile_options(probebake_formats PRIVATE ${PROBEBAKE_WARNINGS})
set_target_properties(probebake_formats PROPERTIES POSITION_INDEPENDENT_CODE ON)
