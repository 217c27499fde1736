// SPDX-License-Identifier: AGPL-3.0-or-later
// --report report.json: what a bake did, for build pipelines and CI (counts, warnings, per-probe
// samples and error, timings). Deterministic except for the timing fields.
#pragma once

#include <string>
#include <vector>

#include "core/progress.h"
#include "settings/pipeline_result.h"
#include "settings/pipeline_settings.h"
#include "probebake/probe_file.h"

namespace probebake {

std::string reportJson(const PipelineSettings& settings, const PipelineResult& result,
                       const ProbeFile& file, const std::vector<Warning>& warnings);

// debug-dir/placement.json: every candidate probe with its source (grid, volume, marker,
// positions, refined), status (valid, relocated, dropped_inside_geometry, dropped_merged,
// dropped_pruned), candidate and final position, local spacing and back-face share; kept
// probes carry their id in probes.bin.
std::string placementJson(const Placement& placed);

}  // namespace probebake
