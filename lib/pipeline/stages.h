// SPDX-License-Identifier: AGPL-3.0-or-later
// The stages of a bake (docs/DESIGN.md "Data flow"), each a step the drivers in pipeline.cpp
// list: import, placement, plan (memory, cells), the radiance cache, a slice's bake, and the
// merge of slices into the probe file with every stage that reads the whole set.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "bake/radiance_cache.h"
#include "bake/ray_tracer.h"
#include "core/progress.h"
#include "core/status.h"
#include "import/scene.h"
#include "output/outputs.h"
#include "pipeline/plan_file.h"
#include "placement/evaluation.h"
#include "placement/probe_file_builder.h"
#include "placement/probe_set.h"
#include "settings/pipeline_result.h"
#include "settings/pipeline_settings.h"

namespace probebake {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// What the bake reads besides the scene, read before the import so a bad file fails first.
struct Inputs {
  std::vector<glm::vec3> positions;
  ProbeFile reference;
};

// What every bake starts from: the inputs, the imported scene, its ray tracer and the placed
// probes (a bake and a dry run alike).
struct Placed {
  Inputs in;
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  ProbeSet probes;
};

// What the file stores per probe, from the settings.
ProbeFileLayout probeFileLayout(const PipelineSettings& settings);

Status readInputs(const PipelineSettings& settings, Inputs* in);

Status importScene(const PipelineSettings& settings, Reporter& reporter, Scene* scene);

// The cache mode a bake uses: auto resolved by its expected rays (*expected) against the
// probes' expected paths (*paths per probe).
RadianceCacheMode resolveCacheMode(const PipelineSettings& settings, const Scene& scene,
                                   size_t probes, const BakeSettings& b, uint64_t* expected,
                                   uint64_t* paths);

// The radiance cache the probes' paths share, when the bake uses one (*cache stays null
// otherwise). `positions` are the whole set's, so every shard of a plan decides (and checks) alike.
Status cacheStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, Reporter& reporter,
                  std::unique_ptr<RadianceCache>* cache, BakedSlice* slice);

// Probes [slice->begin, slice->end) of `positions`, baked (with the shared cache, or none),
// and their depth maps. Feedback passes read every probe: only a slice of all of them.
Status sliceStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const ProbeSet& probes, const Placement& placed, const Cells& cells,
                  const RadianceCache* cache, Reporter& reporter, BakedSlice* slice);

// Each probe's SH order and its bands 4 and 6 (none stored when every probe is L2).
void reportShOrders(const ProbeFile& file, Reporter& reporter, PipelineResult* result);

void reportVisibility(const PipelineSettings& settings, const ProbeFile& file, Reporter& reporter);

// What follows the probes' own arrays (SH, orders, lobes, maps): the held-out evaluation with
// them, the ringing window, provenance, --evaluate.
Status finishFileTail(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                      const HeldOut& held_out, Reporter& reporter, ProbeFile* file,
                      PipelineResult* result);

// Closes a stage in the log: its time and peak since the last mark, then a fresh peak.
void markStage(PipelineResult* result, const std::string& name);

Status placeScene(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result,
                  Placed* p);

// Plan: the memory check and the cells of the placed probes (placement itself is
// placeScene's). Cells first: a set the interpolation cannot use fails before the bake.
Status planStage(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                 PipelineResult* result, BakePlan* plan, bool sharded = false);

// What a bake that takes up a plan starts from: the inputs, the imported scene, its ray
// tracer, and the plan's probes, placement and cells in the result.
Status placedFromPlan(const PipelineSettings& settings, const BakePlan& plan, Reporter& reporter,
                      PipelineResult* result, Placed* p);

// After the probe file: the scene view (with a debug folder) and the result's counts.
void closeBake(const PipelineSettings& settings, Placed& p, Clock::time_point start,
               Reporter& reporter, BakeOutputs* out, PipelineResult* result);

// Merge: the slices' probes, then every stage that reads the whole set (held-out bakes,
// priority, target rounds, SH orders, depth maps of added probes, deringing, evaluation) and
// the scene view.
Status mergeStage(const PipelineSettings& settings, Placed& p, Cells cells,
                  std::vector<BakedSlice> slices, const RadianceCache* cache,
                  Clock::time_point start, Reporter& reporter, BakeOutputs* out,
                  PipelineResult* result);

}  // namespace probebake
