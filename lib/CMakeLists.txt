find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
# Debian 12's OpenImageIOConfig.cmake names /usr/include/opencv4 as an include path, which
# does not exist unless OpenCV's headers are installed: link the libraries directly instead.
find_library(OIIO_LIBRARY NAMES OpenImageIO REQUIRED)
find_library(OIIO_UTIL_LIBRARY NAMES OpenImageIO_Util REQUIRED)
find_path(OIIO_INCLUDE_DIR OpenImageIO/imageio.h REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)

add_library(probebake_lib STATIC
  atomic_file.cpp
  bake.cpp
  debug_images.cpp
  dering.cpp
  environment.cpp
  evaluation.cpp
  gltf_import.cpp
  image_io.cpp
  lights.cpp
  outputs.cpp
  parallel.cpp
  pipeline.cpp
  pipeline_settings.cpp
  placement.cpp
  priority.cpp
  positions_file.cpp
  probe_set.cpp
  progress.cpp
  provenance.cpp
  report.cpp
  ray_tracer.cpp
  sampling.cpp
  scene.cpp
  scene_view.cpp
  tetrahedralize.cpp
  texture.cpp
  validity.cpp
  visibility.cpp
)
add_library(probebake::lib ALIAS probebake_lib)
target_include_directories(probebake_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(probebake_lib PRIVATE ${TETGEN_INCLUDE_DIR} ${OIIO_INCLUDE_DIR})
target_compile_options(probebake_lib PRIVATE ${PROBEBAKE_WARNINGS})
target_compile_definitions(probebake_lib PUBLIC PROBEBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(probebake_lib
  PUBLIC probebake::formats glm::glm TBB::tbb
  PRIVATE embree TinyGLTF::TinyGLTF ${OIIO_LIBRARY} ${OIIO_UTIL_LIBRARY} nlohmann_json::nlohmann_json
          ${TETGEN_LIBRARY})
