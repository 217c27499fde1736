// SPDX-License-Identifier: AGPL-3.0-or-later
// The rules of a sharded or checkpointed bake (docs/scale.md): a plan's identity, how a
// checkpointed bake splits its probes, where its slices go, which shards a merge takes, and
// when a merge can stream them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "pipeline/plan_file.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// The plan's settings id (BakePlan::settings_id): the build and the options, the scene's path
// left out.
uint64_t planSettingsIdOf(const PipelineSettings& settings);

// The plan's identity: its options and its input files' bytes, those the options name and
// `scene_files`, what the scene's import read beside it (Scene::files).
Status planIdentity(const PipelineSettings& settings, const std::vector<std::string>& scene_files,
                    BakePlan* plan);
// What a probe file's META records as `inputs_hash`: the build, settings.options_text and the
// bytes of every input file of `identity` (their hashes in its order, no paths) but the
// --config files, whose options are in the text. Equal ids mean a bake of the same build and
// options from the same bytes, however the options were given: the file it wrote is current.
uint64_t inputsId(const PipelineSettings& settings, const BakePlan& identity);

// Whether `plan` was made from these settings' inputs: every file they name is one it recorded,
// and every file it recorded still has its bytes (checkPlanInputs), each read once.
Status checkPlanFiles(const std::string& plan_path, const BakePlan& plan, const PipelineSettings& settings);

// A checkpointed bake's slice `index`, in its folder.
std::string shardPath(const std::string& dir, uint32_t index);

// How many slices a checkpointed bake writes: about 2048 probes each, at most 256.
uint32_t checkpointShards(size_t probes);

// Slice `index` of `count` of a plan of `probes` probes, before its bake: its identity and
// its probes [begin, end).
BakedSlice sliceOf(const BakePlan& plan, size_t probes, uint32_t index, uint32_t count);

// Each refusal (kBadInput) names the shard file: other settings, another plan, another split,
// twice the same shard; or the plan when a shard is missing.
Status checkShards(const std::string& plan_path, const BakePlan& plan,
                   const std::vector<std::string>& paths, const std::vector<BakedSlice>& shards);

// Whether a merge streams its shards: no stage after the bake reads every probe's bake at
// once (probe priority, the end-to-end target's rounds, denoising and the fit do).
bool streamsShards(const PipelineSettings& s);

}  // namespace probebake
