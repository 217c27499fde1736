// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/pipeline.h"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/memory_budget.h"
#include "output/provenance.h"
#include "core/parallel.h"
#include "pipeline/memory_model.h"
#include "pipeline/shard_plan.h"
#include "pipeline/stages.h"
#include "pipeline/streamed_merge.h"
#include "pipeline/validate_settings.h"

namespace probebake {

namespace {

// A checkpointed bake's plan: the one in the folder when it is this bake's (same options and
// inputs), else placement and cells made now and written there.
Status checkpointPlan(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                      PipelineResult* result, BakePlan* plan) {
  std::error_code ec;
  std::filesystem::create_directories(settings.checkpoint_dir, ec);
  if (ec || !std::filesystem::is_directory(settings.checkpoint_dir))
    return {ErrorCode::kIo, settings.checkpoint_dir + ": cannot create the checkpoint folder"};
  const std::string plan_path = (std::filesystem::path(settings.checkpoint_dir) / "plan.pbp").string();
  // The plan found is this bake's when its options are, the files they name are among those
  // it recorded, and every file it recorded (the scene's buffers and images too) has its bytes.
  BakePlan found;
  if (std::filesystem::exists(plan_path) && readPlan(plan_path, &found).isOk() &&
      found.settings_id == planSettingsIdOf(settings)) {
    const Status same = checkPlanFiles(plan_path, found, settings);
    if (same.isOk()) {
      *plan = std::move(found);
      reporter.stage("checkpoint: " + plan_path + " taken up (placement and cells)");
      return placedFromPlan(settings, *plan, reporter, result, &p);
    }
    reporter.stage("checkpoint: " + same.message() + "; planning again");
  }
  PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &p));
  PB_RETURN_IF_ERROR(planIdentity(settings, p.scene.files, plan));
  PB_RETURN_IF_ERROR(planStage(settings, p, reporter, result, plan, false));
  sealPlan(plan);
  return writePlanFile(plan_path, *plan);
}

// A checkpointed one-machine bake (settings.checkpoint_dir): the plan and each slice are
// written there as they finish, and a bake of the same options and inputs started again
// takes up the plan and the slices it finds. The cache is built once, for the first slice
// baked, and counted once (its stats ride on every slice).
Status checkpointedSlices(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                          PipelineResult* result, BakePlan* plan, std::vector<BakedSlice>* slices) {
  PB_RETURN_IF_ERROR(checkpointPlan(settings, p, reporter, result, plan));
  const uint32_t count = checkpointShards(p.probes.size());
  std::unique_ptr<RadianceCache> cache;
  BakedSlice shared;
  bool cache_built = false;
  size_t reused = 0;
  for (uint32_t i = 0; i < count; ++i) {
    const std::string path = shardPath(settings.checkpoint_dir, i);
    BakedSlice slice;
    // A slice is taken up only as the one this bake would make: its plan, options, place in
    // the split, probe range and map size (a shifted range gave another file with exit 0).
    if (std::filesystem::exists(path) && readShard(path, &slice).isOk() &&
        slice.plan_id == plan->plan_id && slice.settings_id == plan->settings_id &&
        slice.index == i && slice.count == count &&
        slice.begin == shardBegin(p.probes.size(), i, count) &&
        slice.end == shardBegin(p.probes.size(), i + 1, count) &&
        slice.visibility_resolution == settings.visibility_resolution) {
      slices->push_back(std::move(slice));
      ++reused;
      continue;
    }
    if (!cache_built)
      PB_RETURN_IF_ERROR(cacheStage(settings, p.scene, *p.tracer, p.probes.positions, reporter, &cache, &shared));
    cache_built = true;
    slice = sliceOf(*plan, p.probes.size(), i, count);
    slice.cache_mode = shared.cache_mode;
    slice.cache = shared.cache;
    slice.cache_seconds = shared.cache_seconds;
    PB_RETURN_IF_ERROR(sliceStage(settings, p.scene, *p.tracer, p.probes, result->placed, plan->cells,
                                  cache.get(), reporter, &slice));
    PB_RETURN_IF_ERROR(writeShardFile(path, slice));
    slices->push_back(std::move(slice));
  }
  reporter.stage("checkpoint: " + std::to_string(reused) + " of " + std::to_string(count) +
                 " slices taken up from " + settings.checkpoint_dir);
  for (size_t i = 1; i < slices->size(); ++i) (*slices)[i].cache_seconds = 0;
  return Status::ok();
}

// A merge that holds every shard's probes at once: what probe priority, target rounds and
// denoising read.
Status mergeWholeSet(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                     const std::vector<std::string>& shard_paths, Clock::time_point start,
                     Reporter& reporter, BakeOutputs* out, PipelineResult* result) {
  // The whole-set stages hold every probe's bake and map: the one-machine bake's peak (its
  // probes' share; the scene's is not known before the import).
  const Status fits = checkMemory("a merge of " + std::to_string(plan.probes()) +
                                      " probes that runs probe priority, target rounds or denoising",
                                  estimatedBakeBytes(settings, plan.probes(), 0), availableMemoryBytes(),
                                  "a merge streams its shards only without them");
  if (!fits.isOk()) return {fits.code(), plan_path + ": " + fits.message()};
  std::vector<BakedSlice> shards(shard_paths.size());
  for (size_t k = 0; k < shard_paths.size(); ++k) {
    PB_RETURN_IF_ERROR(readShard(shard_paths[k], &shards[k]));
    // As the streamed merge checks: a map of another size would be read past its end.
    if (shards[k].visibility_resolution != settings.visibility_resolution)
      return {ErrorCode::kBadInput, shard_paths[k] + ": its depth maps are not of " + plan_path + "'s resolution"};
  }
  PB_RETURN_IF_ERROR(checkShards(plan_path, plan, shard_paths, shards));
  std::sort(shards.begin(), shards.end(),
            [](const BakedSlice& a, const BakedSlice& b) { return a.index < b.index; });
  for (size_t i = 1; i < shards.size(); ++i) shards[i].cache_seconds = 0;
  reporter.stage("merge: " + std::to_string(shards.size()) + " shards of " +
                 std::to_string(plan.probes()) + " probes");
  Placed placed;
  PB_RETURN_IF_ERROR(placedFromPlan(settings, plan, reporter, result, &placed));
  markStage(result, "import");
  return mergeStage(settings, placed, std::move(plan.cells), std::move(shards),
                                nullptr, start, reporter, out, result);
}

}  // namespace

Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  const ThreadLimit limit(settings.threads);
  Placed placed;
  BakePlan plan;
  std::vector<BakedSlice> slices;
  std::unique_ptr<RadianceCache> cache;  // the bake's, for the target rounds (null: none built)
  if (!settings.checkpoint_dir.empty()) {
    PB_RETURN_IF_ERROR(checkpointedSlices(settings, placed, reporter, result, &plan, &slices));
    markStage(result, "bake and depth maps (checkpointed slices)");
  } else {
    PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &placed));
    PB_RETURN_IF_ERROR(planIdentity(settings, placed.scene.files, &plan));
    PB_RETURN_IF_ERROR(planStage(settings, placed, reporter, result, &plan, false));
    BakedSlice all;
    all.end = placed.probes.size();
    PB_RETURN_IF_ERROR(cacheStage(settings, placed.scene, *placed.tracer, placed.probes.positions,
                                  reporter, &cache, &all));
    markStage(result, "radiance cache");
    PB_RETURN_IF_ERROR(sliceStage(settings, placed.scene, *placed.tracer, placed.probes, result->placed,
                                  plan.cells, cache.get(), reporter, &all));
    markStage(result, "bake and depth maps");
    slices.push_back(std::move(all));
  }
  result->cells = plan.cell_report;
  result->inputs_id = inputsId(settings, plan);
  return mergeStage(settings, placed, std::move(plan.cells), std::move(slices), cache.get(), start,
                    reporter, out, result);
}

// --if-changed: `settings.output_path` holds a probe file whose META records these inputs'
// id. The scene is imported (for the files it reads), nothing is placed or traced.
Status outputIsCurrent(const PipelineSettings& settings, Reporter& reporter, bool* current) {
  *current = false;
  std::vector<uint8_t> bytes;
  if (settings.output_path == kStdout || !readFile(settings.output_path, &bytes).isOk()) return Status::ok();
  const DecodeResult old = decodeProbeFile(bytes.data(), bytes.size());
  if (!old.ok) return Status::ok();
  Scene scene;
  Reporter quiet(Reporter::Mode::kQuiet);  // the bake, if it runs, warns
  PB_RETURN_IF_ERROR(importScene(settings, quiet, &scene));
  BakePlan identity;
  PB_RETURN_IF_ERROR(planIdentity(settings, scene.files, &identity));
  const std::string id = hashHex(inputsId(settings, identity));
  *current = metadataValue(old.file.metadata, "inputs_hash") == id;
  if (*current)
    reporter.stage("--if-changed: " + settings.output_path + " is current (inputs_hash " + id +
                   "); nothing to do, nothing written");
  return Status::ok();
}

Status planBake(const PipelineSettings& settings, Reporter& reporter, BakePlan* plan,
                PipelineResult* result) {
  *result = PipelineResult{};
  PB_RETURN_IF_ERROR(validateSettings(settings));
  if (settings.feedback_passes > 0)
    return {ErrorCode::kUsage, "probe feedback passes read every probe at once: a sharded bake "
                               "cannot use them"};
  const ThreadLimit limit(settings.threads);
  Placed placed;
  *plan = BakePlan{};
  PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &placed));
  PB_RETURN_IF_ERROR(planIdentity(settings, placed.scene.files, plan));
  PB_RETURN_IF_ERROR(planStage(settings, placed, reporter, result, plan, true));
  plan->cwd = std::filesystem::current_path().string();
  sealPlan(plan);
  return Status::ok();
}

Status bakeShard(const PipelineSettings& settings, const BakePlan& plan, uint32_t index,
                 uint32_t count, Reporter& reporter, BakedSlice* slice) {
  const ThreadLimit limit(settings.threads);
  Scene scene;
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &scene));
  std::unique_ptr<RayTracer> tracer;
  PB_RETURN_IF_ERROR(RayTracer::build(scene, &tracer));
  const ProbeSet probes = keptProbes(plan.placed);
  *slice = sliceOf(plan, probes.size(), index, count);
  const uint64_t needed = shardBytes(settings, plan, size_t(slice->end - slice->begin),
                                     scene.triangles.size());
  PB_RETURN_IF_ERROR(checkMemory("shard " + std::to_string(index) + " of " + std::to_string(count) +
                                     " (" + std::to_string(slice->end - slice->begin) + " probes)",
                                 needed, availableMemoryBytes(), "split the plan into more shards"));
  std::unique_ptr<RadianceCache> cache;
  PB_RETURN_IF_ERROR(cacheStage(settings, scene, *tracer, probes.positions, reporter, &cache, slice));
  return sliceStage(settings, scene, *tracer, probes, plan.placed, plan.cells, cache.get(), reporter, slice);
}

Status mergeShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                   const std::vector<std::string>& shard_paths, Reporter& reporter,
                   PipelineResult* result) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  PB_RETURN_IF_ERROR(validateSettings(settings));
  const ThreadLimit limit(settings.threads);
  result->inputs_id = inputsId(settings, plan);  // what a one-machine bake of the plan's inputs records
  BakeOutputs out;
  if (streamsShards(settings))
    PB_RETURN_IF_ERROR(streamShards(settings, plan_path, std::move(plan), shard_paths, start, reporter, &out, result));
  else
    PB_RETURN_IF_ERROR(mergeWholeSet(settings, plan_path, std::move(plan), shard_paths, start, reporter, &out, result));
  return writeOutputs(settings, std::move(out), reporter, result);
}

Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result) {
  PB_RETURN_IF_ERROR(validateSettings(settings));
  BakeOutputs out;
  PB_RETURN_IF_ERROR(bakeToProbeFile(settings, reporter, &out, result));
  return writeOutputs(settings, std::move(out), reporter, result);
}

}  // namespace probebake
