// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/memory_model.h"

#include <algorithm>

namespace probebake {

uint64_t estimatedBakeBytes(const PipelineSettings& settings, size_t probes, size_t triangles) {
  const uint64_t texels = settings.visibilityTexels();
  const uint64_t per_probe = 2304 + texels * 36;
  const uint64_t cache = settings.radiance_cache != RadianceCacheMode::kOff ? kRadianceCacheBuildBytes : 0;
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 + uint64_t(probes) * per_probe + cache;
}

std::vector<std::pair<std::string, uint64_t>> stageMemoryEstimates(const PipelineSettings& settings,
                                                                   size_t probes, size_t triangles) {
  const uint64_t scene = (uint64_t(160) << 20) + uint64_t(triangles) * 300;
  return {{"import and ray tracer", scene},
          {"cells (TetGen's child)", (uint64_t(50) << 20) + uint64_t(probes) * 1075},
          {"bake to probe file", estimatedBakeBytes(settings, probes, triangles)}};
}

uint64_t cellBytes(const Cells& cells) {
  return cells.vertices.size() * (sizeof(cells.vertices[0]) + sizeof(cells.neighbours[0])) +
         cells.hull.vertices.size() * 40 + cells.hull.normals.size() * 12;
}

uint64_t shardBytes(const PipelineSettings& settings, const BakePlan& plan, size_t probes,
                    size_t triangles) {
  const uint64_t texels = settings.visibilityTexels();
  const uint64_t held = cellBytes(plan.cells) + plan.placed.probes.size() * sizeof(PlacedProbe);
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 +
         std::max(2 * held, held + uint64_t(probes) * (1700 + texels * 8));
}

uint64_t streamedMergeBytes(size_t probes, const Cells& cells, uint64_t largest_shard, size_t triangles) {
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 + uint64_t(probes) * 580 +
         2 * cellBytes(cells) + 2 * largest_shard;
}

}  // namespace probebake
