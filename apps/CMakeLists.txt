# SPDX-License-Identifier: AGPL-3.0-or-later
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The option groups and the bake's options onto PipelineSettings: the app's, and the tests'
# (tests/settings_test.cpp checks that the command line only overrides the defaults).
add_library(probebake_cli STATIC probebake/bake_options.cpp probebake/option_groups.cpp)
target_include_directories(probebake_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/probebake)
target_link_libraries(probebake_cli PUBLIC probebake::lib CLI11::CLI11)
target_compile_options(probebake_cli PRIVATE ${PROBEBAKE_WARNINGS})

add_executable(probebake probebake/main.cpp probebake/info.cpp probebake/sample.cpp
  probebake/compare.cpp probebake/evaluate.cpp probebake/export.cpp probebake/shards.cpp)
target_link_libraries(probebake PRIVATE probebake_cli probebake::lib CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(probebake PRIVATE ${PROBEBAKE_WARNINGS})
install(TARGETS probebake RUNTIME DESTINATION bin)

add_executable(probebake_bench probebake_bench/main.cpp probebake_bench/cells_bench.cpp)
target_link_libraries(probebake_bench PRIVATE probebake::lib CLI11::CLI11)
target_compile_options(probebake_bench PRIVATE ${PROBEBAKE_WARNINGS})

# The man page (docs/probebake.1; tests/cli_test.sh checks it names every option).
include(GNUInstallDirs)
install(FILES ${PROJECT_SOURCE_DIR}/docs/probebake.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
