// SPDX-License-Identifier: AGPL-3.0-or-later
// The drivers: each verb's run as a short list of the stages in pipeline/stages.h
// (docs/DESIGN.md "Data flow"). The app fills PipelineSettings and calls one of them.
#pragma once

#include "core/progress.h"
#include "core/status.h"
#include "output/outputs.h"
#include "settings/pipeline_result.h"
#include "settings/pipeline_settings.h"
#include "pipeline/plan_file.h"

namespace probebake {

// Builds the probe file in memory (and, with a debug folder, the scene view); writes nothing.
Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result);

// Validates the settings, bakes, and writes the outputs atomically: either every output is
// replaced, or none is touched.
Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result);

// --if-changed: whether settings.output_path is a probe file whose META `inputs_hash` is these
// settings' (the build, the options, the bytes of every input file, the scene's buffers and
// images included), so a bake would write the same bytes. Imports the scene; traces nothing.
// Says so on `reporter` when it is.
Status outputIsCurrent(const PipelineSettings& settings, Reporter& reporter, bool* current);

// A sharded bake (docs/scale.md "Sharded bakes"), the one-machine bake in three steps that may run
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
Status mergeShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                   const std::vector<std::string>& shard_paths, Reporter& reporter,
                   PipelineResult* result);

}  // namespace probebake
