// --report report.json: what a bake did, for build pipelines and CI (counts, warnings, per-probe
// samples and error, timings). Deterministic except for the timing fields.
#pragma once

#include <string>
#include <vector>

#include "pipeline.h"

namespace probebake {

std::string reportJson(const PipelineSettings& settings, const PipelineResult& result,
                       const ProbeFile& file, const std::vector<std::string>& warnings);

}  // namespace probebake
