// SPDX-License-Identifier: AGPL-3.0-or-later
// A merge of shard files that holds one shard at a time (docs/scale.md).
#pragma once

#include <string>
#include <vector>

#include "pipeline/stages.h"

namespace probebake {

// A merge that holds one shard at a time (README "Sharded bakes"): every shard is read whole
// once to check it (its checksum, that it belongs), then again in order for its probes' SH,
// stats, orders, lobes and which of its depth maps the file keeps, then its maps a third time
// for the kept ones. The same bytes as mergeStage's.
Status streamShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                    const std::vector<std::string>& shard_paths, Clock::time_point start,
                    Reporter& reporter, PipelineResult* result);

}  // namespace probebake
