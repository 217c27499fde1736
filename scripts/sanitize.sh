#!/usr/bin/env bash
# SPDX-License-Identifier: AGPL-3.0-or-later
# The sanitizer job: an AddressSanitizer + UndefinedBehaviorSanitizer build (build-asan/) runs
# the unit tests, the malformed corpus and the degenerate-probe-set suite. Any report fails.
# Run by scripts/test.sh (and so by CI); PROBEBAKE_SKIP_SANITIZE=1 skips it.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "${PROBEBAKE_SKIP_SANITIZE:-0}" = 1 ] && { echo "sanitize: skipped"; exit 0; }
# -O1 -g1 (line tables: the reports still name file and line): the sanitized build compiles
# 2.2-2.6x faster than at -O2 -g (gltf_import.cpp 66 s -> 25 s, bake_test.cpp 19 s -> 8.7 s),
# its build (5 min) and tests (5 min) are ~10 of CI's 25 minutes.
# Only what its tests run (not the benchmark).
BUILD_DIR=build-asan BUILD_TARGETS="probebake probebake_tests probebake_formats_tests" bash scripts/build.sh -DPROBEBAKE_SANITIZE=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
# detect_leaks is on with no suppressions. halt_on_error makes every report a failure. The
# excluded tests drive the CLI end to end or bake at full quality (every bundled scene at
# every preset, authored probes at their 0.5% noise target) or check documents (the README,
# the option reference): the plain build runs them.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:fast_unwind_on_malloc=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" \
  -E '^(sharded_bake|slurm_single_node|json_schemas|python_reader|cycles_end_to_end|cli_contract|installed_package_consumer|kill_during_write|signals|shared_scenes|fuzz_inputs|golden_regression|golden_sensitivity|formats_links_only_the_standard_library|bundled_scenes_every_preset|authored_probes|readme_manual|cli_reference_current)$'
