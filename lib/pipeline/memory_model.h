// SPDX-License-Identifier: AGPL-3.0-or-later
// What each stage of a bake holds at its peak, estimated before the work from the probe and
// triangle counts (fitted to measured peaks; each estimate says what it was fitted to).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cells/tetrahedralize.h"
#include "pipeline/plan_file.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// What a bake of `probes` probes over `triangles` triangles holds at its peak, a line fitted
// to measured peaks with ~10% headroom. Measured (bundled Cornell box, --samples 4, peak RSS):
// 23k probes 396 MB and 110k probes 1282 MB with 16x16 depth maps, 110k probes 625 MB at 8x8
// and 386 MB without: 160 MB fixed, then per probe ~2 KB (SH tallies, cells, file) plus ~32
// bytes per depth-map texel (the 8-byte moments, ~4 copies at the peak). Estimates for those
// four: 424, 1420, 690 and 413 MB. Per triangle, Embree's BVH and the scene: ~300 B.
uint64_t estimatedBakeBytes(const PipelineSettings& settings, size_t probes, size_t triangles);

// The peaks of the stages that hold the most, for --dry-run. The scene and its BVH: 160 MB of
// process and ~300 B a triangle. TetGen's child: measured 54 MiB at 10k probes, 144 at 100k,
// 1047 at 1M (probebake_bench --cells): ~50 MB + ~1.05 KB a probe, over the parent's pages.
std::vector<std::pair<std::string, uint64_t>> stageMemoryEstimates(const PipelineSettings& settings,
                                                                   size_t probes, size_t triangles);

// What the plan's cells hold in memory (each shard and the merge read them).
uint64_t cellBytes(const Cells& cells);

// A shard's peak: the scene, then the larger of the plan read (its bytes and the plan) and
// the plan beside the slice's bakes (~1.7 KB a probe with its 26 normals' irradiance and
// bands 4 and 6) and depth maps (8 B a texel). Measured (12,164,912-probe interior, 16x16
// maps, a 3.1 GB plan): 6.38 GB for a 760,307-probe shard; this gives 6.4 GB.
uint64_t shardBytes(const PipelineSettings& settings, const BakePlan& plan, size_t probes,
                    size_t triangles);

// A streamed merge's peak before the maps: the plan, the file's per-probe arrays, one shard
// read whole and decoded. Per probe: position 12 B in the plan's placement (~48 B a record)
// and in the file, SH 108 B, stats 32 B, order 1 B and bands 264 B, map index 4 B, VIS1's
// incidence ~100 B.
uint64_t streamedMergeBytes(size_t probes, const Cells& cells, uint64_t largest_shard, size_t triangles);

}  // namespace probebake
