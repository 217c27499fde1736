// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target: the plan and shard readers (lib/pipeline/plan_file.h), the first byte
// picking which. What a reader accepts must encode again to the same bytes. Built by
// scripts/fuzz.sh with clang (-fsanitize=fuzzer,address,undefined), also with checksums off
// so that mutations reach the parsers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipeline/plan_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::vector<uint8_t> bytes(data + 1, data + size);
  if (data[0] & 1) {
    probebake::BakedSlice shard;
    uint64_t maps_at = 0;
    if (!probebake::decodeShard("fuzz.shard", bytes, &shard, &maps_at).isOk()) return 0;
    if (maps_at > bytes.size()) __builtin_trap();
#ifndef PROBEBAKE_FUZZING_SKIP_CHECKSUMS
    if (probebake::encodeShard(shard) != bytes) __builtin_trap();
#endif
  } else {
    probebake::BakePlan plan;
    if (!probebake::decodePlan("fuzz.pbp", bytes, &plan).isOk()) return 0;
    (void)plan.probes();
#ifndef PROBEBAKE_FUZZING_SKIP_CHECKSUMS
    if (probebake::encodePlan(plan) != bytes) __builtin_trap();
#endif
  }
  return 0;
}
