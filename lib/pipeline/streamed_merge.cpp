// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/streamed_merge.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "bake/cache_check.h"
#include "bake/dering.h"
#include "bake/probe_denoise.h"
#include "bake/ray_tracer.h"
#include "bake/shadow_map.h"
#include "bake/visibility.h"
#include "core/atomic_file.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "evaluate/refine_to_target.h"
#include "import/environment.h"
#include "import/positions_file.h"
#include "output/provenance.h"
#include "output/scene_view.h"
#include "pipeline/memory_model.h"
#include "pipeline/shard_plan.h"
#include "pipeline/validate_settings.h"
#include "placement/evaluation.h"
#include "placement/priority.h"
#include "placement/probe_set.h"

namespace probebake {

Status streamShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                    const std::vector<std::string>& shard_paths, Clock::time_point start,
                    Reporter& reporter, PipelineResult* result) {
  std::vector<BakedSlice> shards(shard_paths.size());
  std::vector<uint64_t> maps_at(shard_paths.size(), 0), sizes(shard_paths.size(), 0);
  float far = 0;
  for (size_t k = 0; k < shard_paths.size(); ++k) {
    PB_RETURN_IF_ERROR(readShard(shard_paths[k], &shards[k], &maps_at[k]));
    if (shards[k].visibility_resolution != settings.visibility_resolution)
      return {ErrorCode::kBadInput, shard_paths[k] + ": its depth maps are not of " + plan_path +
                                        "'s resolution"};
    far = std::max(far, largestMean(shards[k].moments.data(), shards[k].moments.size()));
    std::error_code ec;
    sizes[k] = std::filesystem::file_size(shard_paths[k], ec);
    std::vector<ProbeBake>().swap(shards[k].baked);
    std::vector<float>().swap(shards[k].moments);
  }
  PB_RETURN_IF_ERROR(checkShards(plan_path, plan, shard_paths, shards));
  std::vector<size_t> order(shards.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return shards[a].index < shards[b].index; });
  reporter.stage("merge: " + std::to_string(shards.size()) + " shards of " +
                 std::to_string(plan.probes()) + " probes, streamed (one shard in memory at a time)");
  markStage(result, "shards checked");
  const ThreadLimit limit(settings.threads);
  Placed p;
  PB_RETURN_IF_ERROR(placedFromPlan(settings, plan, reporter, result, &p));
  plan.placed = Placement{};  // result->placed holds it now
  const size_t n = p.probes.size();
  result->memory_estimate = streamedMergeBytes(n, plan.cells, *std::max_element(sizes.begin(), sizes.end()),
                                               p.scene.triangles.size());
  if (const Status fits = checkMemory("a merge of " + std::to_string(n) + " probes", result->memory_estimate,
                                      availableMemoryBytes(), "split the plan into more shards");
      !fits.isOk())
    return {fits.code(), plan_path + ": " + fits.message()};
  markStage(result, "import");

  BakeOutputs out;
  ProbeFile& file = out.file;
  file.sh_half = settings.sh_half;
  file.positions.reserve(n);
  for (const glm::vec3& q : p.probes.positions) file.positions.push_back({q.x, q.y, q.z});
  file.cells = std::move(plan.cells);
  file.radiance_sh.reserve(n);
  file.stats.reserve(n);
  file.sh_order.reserve(n);
  file.sh_high.reserve(n);
  const bool lobes = settings.storesLobes(), vis = settings.visibility_resolution > 0;
  const size_t per = size_t(settings.visibility_resolution) * settings.visibility_resolution * 2;
  std::unique_ptr<VisibilityCompactor> compactor;
  if (vis && settings.visibility_encoding == VisibilityEncoding::kCompact)
    compactor = std::make_unique<VisibilityCompactor>(settings.visibility_resolution, far, file.positions,
                                                      file.cells);
  else if (vis) {
    file.visibility.resolution = settings.visibility_resolution;
    file.visibility.moments.reserve(n * per);
  }
  if (lobes) startPunctualLobes(p.scene.lights, &file);
  for (size_t k : order) {
    BakedSlice slice;
    PB_RETURN_IF_ERROR(readShard(shard_paths[k], &slice));
    if (slice.plan_id != shards[k].plan_id || slice.index != shards[k].index ||
        slice.begin != shards[k].begin || slice.end != shards[k].end)
      return {ErrorCode::kBadInput, shard_paths[k] + ": changed while it was merged"};
    appendToFile(p.probes.records, size_t(slice.begin), slice.baked, result->placed, &file);
    appendShOrders(slice.baked, evaluationNormals(), settings.sh_order, settings.sh_order_error, lobes,
                   &file.sh_order, &file.sh_high);
    if (lobes) appendPunctualLobes(slice.baked, &file);
    if (compactor)
      compactor->decide(size_t(slice.begin), &slice.moments);
    else if (vis)
      file.visibility.moments.insert(file.visibility.moments.end(), slice.moments.begin(), slice.moments.end());
    result->rays += slice.rays;
  }
  endShOrders(&file.sh_order, &file.sh_high);
  reportShOrders(file, reporter, result);
  const BakedSlice& first = shards[order.front()];
  result->cache_mode = first.cache_mode;
  result->cache = first.cache;
  if (result->cache_mode != RadianceCacheMode::kOff) result->rays += first.cache.rays;
  if (lobes) {
    endPunctualLobes(&file);
    shadowMapsOf(p.scene, *p.tracer, settings.shadow_map_resolution, &file);
  }
  markStage(result, "shards in");
  if (compactor) {
    const uint64_t bytes = uint64_t(compactor->kept()) * per * sizeof(float);
    if (const Status fits = checkMemory("the merge's " + std::to_string(compactor->kept()) + " kept depth maps",
                                        bytes, availableMemoryBytes(), "lower --visibility-resolution");
        !fits.isOk())
      return {fits.code(), plan_path + ": " + fits.message()};
    compactor->reserve(compactor->kept());
    std::vector<float> maps;
    constexpr size_t kMapsARead = 65536;
    for (size_t k : order)
      for (size_t at = size_t(shards[k].begin); at < size_t(shards[k].end); at += kMapsARead) {
        const size_t count = std::min(kMapsARead, size_t(shards[k].end) - at);
        PB_RETURN_IF_ERROR(readShardMaps(shard_paths[k],
                                         maps_at[k] + (at - shards[k].begin) * per * sizeof(float),
                                         count * per, &maps));
        compactor->keep(at, &maps);
      }
    file.visibility = compactor->finish();
    compactor.reset();
  }
  if (vis) reportVisibility(settings, file, reporter);
  markStage(result, "depth maps in");
  const auto merge_start = Clock::now();
  HeldOut held_out;
  PB_RETURN_IF_ERROR(bakeHeldOut(p.scene, *p.tracer, settings.bake, settings.evaluate_points, &held_out));
  result->bake_seconds = secondsSince(merge_start);
  PB_RETURN_IF_ERROR(finishFileTail(settings, p.scene, *p.tracer, held_out, reporter, &file, result));
  markStage(result, "probe file");
  closeBake(settings, p, start, reporter, &out, result);
  return writeOutputs(settings, std::move(out), reporter, result);
}

}  // namespace probebake
