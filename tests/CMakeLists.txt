# SPDX-License-Identifier: AGPL-3.0-or-later
find_package(GTest REQUIRED)
include(GoogleTest)

# formats/ alone: the reader, SH, the irradiance difference. Links nothing of lib/, so these
# tests prove the engine-side library stands on the C++ standard library.
add_executable(probebake_formats_tests
  engine_sh_test.cpp
  irradiance_difference_test.cpp
  probe_file_test.cpp
  sh_high_test.cpp
  sh_test.cpp
)
target_link_libraries(probebake_formats_tests PRIVATE probebake::formats GTest::gtest GTest::gtest_main)
target_compile_definitions(probebake_formats_tests PRIVATE
  PROBEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(probebake_formats_tests DISCOVERY_TIMEOUT 60)
add_test(NAME formats_links_only_the_standard_library
  COMMAND bash -c "! ldd $<TARGET_FILE:probebake_formats_tests> | grep -iE 'embree|tet|OpenEXR|png|jpeg|webp|tbb|gltf'")

add_executable(probebake_tests
  bake_test.cpp
  dering_test.cpp
  end_to_end_test.cpp
  environment_test.cpp
  gltf_features_test.cpp
  gltf_import_test.cpp
  image_io_test.cpp
  interpolation_test.cpp
  pipeline_test.cpp
  plan_file_test.cpp
  radiance_cache_test.cpp
  placement_test.cpp
  priority_test.cpp
  probe_denoise_test.cpp
  probe_fit_test.cpp
  settings_test.cpp
  tetrahedralize_test.cpp
  validity_test.cpp
  visibility_test.cpp
)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(probebake_tests PRIVATE probebake::lib probebake_cli GTest::gtest GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(probebake_tests PRIVATE
  PROBEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(probebake_tests DISCOVERY_TIMEOUT 60)

# The command-line contract: exit codes, one-line errors, atomic outputs, determinism.
add_test(NAME cli_contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# The option reference is written from --help (scripts/make_cli_reference.py) and is current;
# the README is a manual (tests/readme_test.sh).
add_test(NAME cli_reference_current
  COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/make_cli_reference.py $<TARGET_FILE:probebake> --check)
add_test(NAME readme_manual
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# The installed package: find_package(probebake) from a separate project, formats only.
add_test(NAME installed_package_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:probebake>)

# Degenerate probe sets through the CLI (0-3 probes, collinear, coplanar, duplicates, NaN/Inf,
# a 1e13 outlier, a 60^3 grid, 200k random points): a defined result or one error line.
add_test(NAME probe_set_stability
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stability_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# The generated hall at 4.5M triangles: the default placement goes through (dry run).
add_test(NAME scale_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scale_smoke_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
set_tests_properties(scale_smoke PROPERTIES SKIP_RETURN_CODE 77)

# kill -9 while a large probes.bin is being written leaves the previous file intact.
add_test(NAME kill_during_write
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# SIGINT and SIGTERM stop every verb (the work or the write) with 130, nothing written.
add_test(NAME signals
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signal_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# Probes read where they sit (given positions, markers) at default settings: within 3
# standard errors of a furnace's and a sky's closed form, standard errors <= 0.5% of the peak;
# markers equal given positions; `evaluate --at-probes`.
add_test(NAME authored_probes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/authored_probes_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# Every bundled scene bakes at every quality preset.
add_test(NAME bundled_scenes_every_preset
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/presets_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# Sharded bakes: plan + shards + merge equal the one-machine bake for any N; merge refusals;
# a killed shard and a killed checkpointed bake resumed.
add_test(NAME sharded_bake
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shard_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# A real single-node Slurm (installed when missing, started on localhost): a 4-shard job array
# and its merge job equal the one-machine bake. Skips (77) only where Slurm cannot start.
add_test(NAME slurm_single_node
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_single_node PROPERTIES SKIP_RETURN_CODE 77)

# Optional: real public scenes from the team's shared folder (absent in clones elsewhere).
# Skips (exit 77) unless PROBEBAKE_SHARED_DIR or a sibling "shared" folder exists.
# Every JSON document the CLI writes against docs/schemas.
add_test(NAME json_schemas
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/json_schemas_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
set_tests_properties(json_schemas PROPERTIES SKIP_RETURN_CODE 77)

# formats/python: the numpy reader and its interpolation against the C++ reader and `sample`.
add_test(NAME python_reader
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_reader_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
set_tests_properties(python_reader PROPERTIES SKIP_RETURN_CODE 77)

# The end-to-end target against Cycles: default bakes of the scenes with a Cycles reference
# (tests/reference: the bundled open sky and sunlit object; with the team's shared folder also
# FlightHelmet and shared/reference), read at the reference points as an engine does: RMS
# <= 2% and max <= 6% of each point's peak (README "What an engine shows").
add_test(NAME cycles_end_to_end
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/compare_reference.py --end-to-end
          --probebake $<TARGET_FILE:probebake> --fail-rms 0.02 --fail-max 0.06)
set_tests_properties(cycles_end_to_end PROPERTIES SKIP_RETURN_CODE 77)

add_test(NAME shared_scenes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shared_scenes_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
set_tests_properties(shared_scenes PROPERTIES SKIP_RETURN_CODE 77)

# The readers under libFuzzer + ASan + UBSan (clang), scripts/fuzz.sh: probes.bin 300,000 runs
# with checksums on and 100,000 with them off; the scene inputs (glTF text and binary,
# positions files) through the real importers, 30,000; plans and shards 300,000 each way;
# --config files through the bake's command line, 3,000.
find_program(CLANGXX clang++)
if(CLANGXX)
  add_test(NAME fuzz_inputs COMMAND ${CMAKE_COMMAND} -E env
    PROBEBAKE=$<TARGET_FILE:probebake> FUZZ_DIR=${CMAKE_BINARY_DIR}/fuzz
    bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh 300000)
endif()

# The project's own malformed corpus (tests/malformed, scripts/make_malformed.py): documented
# exit code, one error line naming the file and the JSON pointer, no output.
add_test(NAME malformed_corpus
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/malformed_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})

# Golden regression (tests/golden/<case>: cmd, thresholds, reference probes.bin + EXRs), and
# its sensitivity: a changed colour, light or sample count must fail with a readable report.
add_test(NAME golden_regression
  COMMAND ${CMAKE_COMMAND} -E env PROBEBAKE=$<TARGET_FILE:probebake>
          bash ${PROJECT_SOURCE_DIR}/scripts/golden.sh)
add_test(NAME golden_sensitivity
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden_sensitivity_test.sh $<TARGET_FILE:probebake> ${PROJECT_SOURCE_DIR})
