// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

#include "pipeline/stages.h"

namespace probebake {

// A merge that holds one shard at a time (docs/scale.md): every shard is read whole once to
// check it (its checksum, that it belongs), then again in order for its probes' SH, stats,
// orders, lobes and which of its depth maps the file keeps, then its maps a third time for
// the kept ones. The same bytes as mergeStage's; the outputs in *out, written by the caller.
Status streamShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                    const std::vector<std::string>& shard_paths, Clock::time_point start,
                    Reporter& reporter, BakeOutputs* out, PipelineResult* result);

}  // namespace probebake
