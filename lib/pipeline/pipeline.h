// SPDX-License-Identifier: AGPL-3.0-or-later
// The whole bake, stage by stage (docs/DESIGN.md "Data flow"): import -> ray tracer ->
// placement -> cells -> bake -> priority -> probe file (+ visibility, window, provenance)
// -> outputs. The app fills PipelineSettings, validates them and calls runPipeline.
#pragma once

#include <cmath>

#include "core/progress.h"
#include "core/status.h"
#include "evaluate/end_to_end.h"
#include "output/outputs.h"
#include "pipeline/pipeline_result.h"
#include "pipeline/pipeline_settings.h"
#include "pipeline/plan_file.h"

namespace probebake {

// Builds the probe file in memory (and, with a debug folder, the scene view); writes nothing.
Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result);

// Validates the settings, bakes, and writes the outputs atomically: either every output is
// replaced, or none is touched.
Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result);

// A sharded bake (README "Sharded bakes"), the one-machine bake in three steps that may run
// on different machines and give the same probe file:
//  - planBake: import, placement and cells, once; settings.plan_args and plan_inputs give
//    the plan its identity.
//  - bakeShard: shard `index` of `count` of the plan's probes (the radiance cache, the paths,
//    their depth maps); settings are the plan's.
//  - mergeShards: checks that the shards are the plan's, all of them and each once, then runs
//    what reads the whole set (held-out bakes, priority, target rounds, SH orders, depth maps
//    of added probes, deringing, evaluation) and writes the outputs.
Status planBake(const PipelineSettings& settings, Reporter& reporter, BakePlan* plan,
                PipelineResult* result);
Status bakeShard(const PipelineSettings& settings, const BakePlan& plan, uint32_t index,
                 uint32_t count, Reporter& reporter, BakedSlice* slice);
// Each refusal (kBadInput) names the shard file: other settings, another plan, another split,
// twice the same shard; or the plan when a shard is missing.
Status checkShards(const std::string& plan_path, const BakePlan& plan,
                   const std::vector<std::string>& paths, const std::vector<BakedSlice>& shards);
Status mergeShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                   const std::vector<std::string>& shard_paths, Reporter& reporter,
                   PipelineResult* result);

// `--dry-run`: what a bake of these settings would take, from the placement alone plus a
// short calibration bake of a few of its probes on this machine. Writes nothing.
struct DryRun {
  std::string placement;
  size_t candidates = 0, probes = 0, triangles = 0;
  uint64_t memory_estimate = 0, memory_available = 0;  // bytes (available: UINT64_MAX unknown)
  // The peak of each stage, estimated (the largest is memory_estimate).
  std::vector<std::pair<std::string, uint64_t>> memory_stages;
  uint32_t paths_min = 0, paths_max = 0;  // per probe: the noise target's range, or --samples
  uint64_t extra_paths = 0;               // the end-to-end target's measurement rounds, at most
  uint64_t visibility_rays = 0;           // depth maps: resolution^2 x 4 a probe
  size_t calibration_probes = 0;
  uint32_t calibration_paths = 0;         // per calibration probe
  double rays_per_path = 0, seconds_per_path = 0, rays_per_second = 0;
  uint64_t rays_min = 0, rays_max = 0;
  double seconds_min = 0, seconds_max = 0;
  RadianceCacheMode radiance_cache = RadianceCacheMode::kOff;  // what the bake would use
  uint64_t cache_rays = 0;                                     // its expected rays (in rays_*)
};
Status dryRun(const PipelineSettings& settings, Reporter& reporter, DryRun* out);

// `probebake evaluate`: the end-to-end error of an existing probe file in its scene.
struct EvaluateRequest {
  std::string probes_path;
  // The scene and its lighting as the bake had them: scene_path, import (sky), env_*, the
  // bake's estimator and bounces, threads.
  PipelineSettings scene;
  std::string points_path;  // a positions file; empty: heldOutPoints
  // Measure at the file's own probe positions instead: each reads its own probe, so the error
  // is its encoding and its noise, no interpolation (what an engine shows where it sits).
  bool at_probes = false;
  EndToEndSettings end_to_end;
  int slice_columns = 0;    // > 0: also an error slice this many points wide
  float slice_y = NAN;      // its height (NaN: the middle of the scene bounds)
};
// The evaluation, and with slice_columns the slice image (EXR-ready) in *slice.
Status runEvaluation(const EvaluateRequest& request, Reporter& reporter, EndToEndResult* result,
                     Image* slice = nullptr);

}  // namespace probebake
