// SPDX-License-Identifier: AGPL-3.0-or-later
// Writing a bake's outputs: probes.bin, the debug folder (EXRs, PNG previews,
// placement.json) and the JSON report. Every output is first written as a temporary file
// beside its target; only when all are written are they renamed over their targets, so a
// failure leaves no partial output and every earlier output intact.
#pragma once

#include <string>
#include <vector>

#include "core/image_io.h"
#include "core/progress.h"
#include "settings/pipeline_result.h"
#include "settings/pipeline_settings.h"
#include "probebake/probe_file.h"

namespace probebake {

struct BakeOutputs {
  ProbeFile file;
  Image view;                 // view.exr (only with a debug folder)
  ProbeFile reference;        // the reference probe file (only with one)
};

// The files a bake writes, in commit order (probes.bin first).
std::vector<std::string> outputPaths(const PipelineSettings& settings);

// Appends the final paths to result->written, in commit order.
Status writeOutputs(const PipelineSettings& settings, BakeOutputs outputs,
                    const Reporter& reporter, PipelineResult* result);

}  // namespace probebake
