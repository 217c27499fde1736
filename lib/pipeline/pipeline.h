// The whole bake, stage by stage (docs/DESIGN.md "Data flow"): import -> ray tracer ->
// placement -> cells -> bake -> priority -> probe file (+ visibility, window, provenance)
// -> outputs. The app fills PipelineSettings, validates them and calls runPipeline.
#pragma once

#include "core/progress.h"
#include "core/status.h"
#include "output/outputs.h"
#include "pipeline/pipeline_result.h"
#include "pipeline/pipeline_settings.h"

namespace probebake {

// Builds the probe file in memory (and, with a debug folder, the scene view); writes nothing.
Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result);

// Validates the settings, bakes, and writes the outputs atomically: either every output is
// replaced, or none is touched.
Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result);

}  // namespace probebake
