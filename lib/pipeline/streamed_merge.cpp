// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/streamed_merge.h"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <string>

#include "core/memory_budget.h"
#include "core/parallel.h"
#include "pipeline/memory_model.h"
#include "pipeline/shard_plan.h"
#include "placement/probe_file_builder.h"
#include "probebake/crc32c.h"

namespace probebake {
namespace {

// What the first pass learns of the shards: their headers (no bakes, no maps), where each
// one's maps start, their sizes, their order by index, and the largest mean of any map. Each
// later pass checks that a shard is still what the first read: the whole file's checksum in
// the second, the checksum of its maps (taken in the second) in the third, so a shard replaced
// or edited while the merge runs is refused, never merged in.
struct ShardIndex {
  std::vector<BakedSlice> shards;
  std::vector<uint64_t> maps_at, sizes;
  std::vector<uint32_t> maps_crc;
  std::vector<size_t> order;
  float far = 0;
};

Status indexShards(const PipelineSettings& settings, const std::string& plan_path, const BakePlan& plan,
                   const std::vector<std::string>& paths, ShardIndex* ix) {
  const size_t n = paths.size();
  ix->shards.assign(n, BakedSlice{});
  ix->maps_at.assign(n, 0);
  ix->sizes.assign(n, 0);
  ix->maps_crc.assign(n, 0);
  for (size_t k = 0; k < n; ++k) {
    BakedSlice& s = ix->shards[k];
    PB_RETURN_IF_ERROR(readShard(paths[k], &s, &ix->maps_at[k]));
    if (s.visibility_resolution != settings.visibility_resolution)
      return {ErrorCode::kBadInput, paths[k] + ": its depth maps are not of " + plan_path + "'s resolution"};
    ix->far = std::max(ix->far, largestMean(s.moments.data(), s.moments.size()));
    std::error_code ec;
    ix->sizes[k] = std::filesystem::file_size(paths[k], ec);
    std::vector<ProbeBake>().swap(s.baked);
    std::vector<float>().swap(s.moments);
  }
  PB_RETURN_IF_ERROR(checkShards(plan_path, plan, paths, ix->shards));
  ix->order.resize(n);
  std::iota(ix->order.begin(), ix->order.end(), size_t(0));
  std::sort(ix->order.begin(), ix->order.end(),
            [&](size_t a, size_t b) { return ix->shards[a].index < ix->shards[b].index; });
  return Status::ok();
}

// The second pass: each shard's probes, in order, into the file, and its maps decided.
Status addShards(const std::vector<std::string>& paths, ShardIndex& ix, const Placed& p,
                 ProbeFileBuilder* builder, PipelineResult* result) {
  for (size_t k : ix.order) {
    BakedSlice slice;
    PB_RETURN_IF_ERROR(readShard(paths[k], &slice));
    const BakedSlice& was = ix.shards[k];
    if (slice.file_crc != was.file_crc || slice.plan_id != was.plan_id || slice.index != was.index ||
        slice.begin != was.begin || slice.end != was.end)
      return {ErrorCode::kBadInput, paths[k] + ": changed while it was merged"};
    ix.maps_crc[k] = crc32c(slice.moments.data(), slice.moments.size() * sizeof(float));
    builder->addProbes(size_t(slice.begin), slice.baked, &p.probes.records, &result->placed);
    builder->decideMaps(size_t(slice.begin), &slice.moments);
    result->rays += slice.rays;
  }
  const BakedSlice& first = ix.shards[ix.order.front()];
  result->cache_mode = first.cache_mode;
  result->cache = first.cache;
  if (result->cache_mode != RadianceCacheMode::kOff) result->rays += first.cache.rays;
  return Status::ok();
}

// The third pass, when the file compacts its maps: the kept ones, read 65536 maps at a time.
Status keepShardMaps(const PipelineSettings& settings, const std::string& plan_path,
                     const std::vector<std::string>& paths, const ShardIndex& ix, Reporter& reporter,
                     ProbeFileBuilder* builder) {
  if (!builder->needsSecondPass()) return Status::ok();
  const size_t per = size_t(settings.visibilityTexels()) * 2;
  const uint64_t bytes = uint64_t(builder->keptMaps()) * per * sizeof(float);
  if (const Status fits = checkMemory("the merge's " + std::to_string(builder->keptMaps()) + " kept depth maps",
                                      bytes, availableMemoryBytes(), "lower --visibility-resolution");
      !fits.isOk())
    return {fits.code(), plan_path + ": " + fits.message()};
  builder->reserveMaps();
  reporter.stage("merge: " + std::to_string(builder->keptMaps()) + " depth maps kept, read again from the shards");
  std::vector<float> maps;
  constexpr size_t kMapsARead = 65536;
  for (size_t k : ix.order) {
    const BakedSlice& s = ix.shards[k];
    uint32_t crc = 0;
    for (size_t at = size_t(s.begin); at < size_t(s.end); at += kMapsARead) {
      const size_t count = std::min(kMapsARead, size_t(s.end) - at);
      PB_RETURN_IF_ERROR(readShardMaps(paths[k], ix.maps_at[k] + (at - s.begin) * per * sizeof(float),
                                       count * per, &maps));
      crc = crc32c(maps.data(), maps.size() * sizeof(float), crc);
      builder->keepMaps(at, &maps);
    }
    // (keepMaps stored what it kept: a change shows only now, and nothing was written.)
    if (crc != ix.maps_crc[k]) return {ErrorCode::kBadInput, paths[k] + ": changed while it was merged"};
  }
  return Status::ok();
}

}  // namespace

Status streamShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                    const std::vector<std::string>& shard_paths, Clock::time_point start,
                    Reporter& reporter, BakeOutputs* out, PipelineResult* result) {
  ShardIndex ix;
  PB_RETURN_IF_ERROR(indexShards(settings, plan_path, plan, shard_paths, &ix));
  reporter.stage("merge: " + std::to_string(ix.shards.size()) + " shards of " +
                 std::to_string(plan.probes()) + " probes, streamed (one shard in memory at a time)");
  markStage(result, "shards checked");
  Placed p;
  PB_RETURN_IF_ERROR(placedFromPlan(settings, plan, reporter, result, &p));
  plan.placed = Placement{};  // result->placed holds it now
  const size_t n = p.probes.size();
  result->memory_estimate = streamedMergeBytes(n, plan.cells, *std::max_element(ix.sizes.begin(), ix.sizes.end()),
                                               p.scene.triangles.size());
  if (const Status fits = checkMemory("a merge of " + std::to_string(n) + " probes", result->memory_estimate,
                                      availableMemoryBytes(), "split the plan into more shards");
      !fits.isOk())
    return {fits.code(), plan_path + ": " + fits.message()};
  markStage(result, "import");
  ProbeFileBuilder builder(probeFileLayout(settings), p.probes.positions, std::move(plan.cells), p.scene.lights);
  builder.startMaps(ix.far);
  PB_RETURN_IF_ERROR(addShards(shard_paths, ix, p, &builder, result));
  markStage(result, "shards in");
  PB_RETURN_IF_ERROR(keepShardMaps(settings, plan_path, shard_paths, ix, reporter, &builder));
  out->file = builder.finish(p.scene, *p.tracer);
  reportShOrders(out->file, reporter, result);
  if (settings.visibility_resolution > 0) reportVisibility(settings, out->file, reporter);
  markStage(result, "depth maps in");
  const auto merge_start = Clock::now();
  HeldOut held_out;
  PB_RETURN_IF_ERROR(bakeHeldOut(p.scene, *p.tracer, settings.bake, settings.evaluate_points, &held_out));
  result->bake_seconds = secondsSince(merge_start);
  PB_RETURN_IF_ERROR(finishFileTail(settings, p.scene, *p.tracer, held_out, reporter, &out->file, result));
  markStage(result, "probe file");
  closeBake(settings, p, start, reporter, out, result);
  return Status::ok();
}

}  // namespace probebake
