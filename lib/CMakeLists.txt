# SPDX-License-Identifier: AGPL-3.0-or-later
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
# Images (core/image_io): OpenEXR for EXR, libpng, libjpeg-turbo and libwebp for textures.
# Each is a few shared libraries (Debian's OpenImageIO would load 265 at every start: 0.3 s and
# 130 MB before main).
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_library(WEBP_LIBRARY NAMES webp REQUIRED)
find_path(WEBP_INCLUDE_DIR webp/decode.h REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)

add_library(probebake_lib STATIC
  # core/: shared by every stage: status, reporter, thread pool, atomic files, random streams, images
  core/atomic_file.cpp
  core/interrupt.cpp
  core/memory_budget.cpp
  core/image_io.cpp
  core/parallel.cpp
  core/progress.cpp
  core/sampling.cpp
  # import/: glTF, textures, environment maps, positions files -> Scene
  import/environment.cpp
  import/gltf_import.cpp
  import/positions_file.cpp
  import/scene.cpp
  import/texture.cpp
  # bake/: ray tracer, light sampling, path tracing into SH, depth moments, deringing
  bake/bake.cpp
  bake/next_event.cpp
  bake/path.cpp
  bake/radiance_cache.cpp
  bake/cache_check.cpp
  bake/dering.cpp
  bake/probe_denoise.cpp
  bake/probe_fit.cpp
  bake/lights.cpp
  bake/sh_order.cpp
  bake/shadow_map.cpp
  bake/ray_tracer.cpp
  bake/visibility.cpp
  # placement/: where probes go, validity, the probe set, priority and its evaluation
  placement/evaluation.cpp
  placement/placement.cpp
  placement/priority.cpp
  placement/probe_set.cpp
  placement/probe_file_builder.cpp
  placement/validity.cpp
  # cells/: tetrahedralization (TetGen in a forked child)
  cells/tetrahedralize.cpp
  # evaluate/: the end-to-end error of a probe file against exact irradiance
  evaluate/end_to_end.cpp
  evaluate/refine_to_target.cpp
  evaluate/fit_to_samples.cpp
  # output/: debug images, scene view, provenance, JSON report, atomic staging of every output
  output/debug_images.cpp
  output/engine_export.cpp
  output/godot_bsp.cpp
  output/evaluation_report.cpp
  output/outputs.cpp
  output/provenance.cpp
  output/report.cpp
  output/scene_view.cpp
  # settings/: what a bake is asked (the quality presets resolved) and what it did
  settings/pipeline_settings.cpp
  settings/quality.cpp
  # pipeline/: the settings' checks, the stages, and the drivers that run them in order
  pipeline/validate_settings.cpp
  pipeline/stages.cpp
  pipeline/memory_model.cpp
  pipeline/shard_plan.cpp
  pipeline/streamed_merge.cpp
  pipeline/dry_run.cpp
  pipeline/evaluate_file.cpp
  pipeline/pipeline.cpp
  pipeline/plan_file.cpp
)
add_library(probebake::lib ALIAS probebake_lib)
target_include_directories(probebake_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(probebake_lib PRIVATE ${TETGEN_INCLUDE_DIR} ${WEBP_INCLUDE_DIR})
target_compile_options(probebake_lib PRIVATE ${PROBEBAKE_WARNINGS})
target_compile_definitions(probebake_lib PUBLIC PROBEBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(probebake_lib
  PUBLIC probebake::formats glm::glm
  PRIVATE TBB::tbb embree TinyGLTF::TinyGLTF OpenEXR::OpenEXR PNG::PNG JPEG::JPEG ${WEBP_LIBRARY}
          nlohmann_json::nlohmann_json
          ${TETGEN_LIBRARY})
