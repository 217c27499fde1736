// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cmath>
#include <string>

#include "core/image_io.h"
#include "core/progress.h"
#include "core/status.h"
#include "evaluate/end_to_end.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// The most points one evaluation measures at (given or held out): each is a bake of its own.
inline constexpr size_t kMaxEvaluationPoints = size_t(1) << 20;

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
  Reader reader = Reader::kProbebake;  // whose reading of the file is scored
  int slice_columns = 0;    // > 0: also an error slice this many points wide
  float slice_y = NAN;      // its height (NaN: the middle of the scene bounds)
};
// The evaluation, and with slice_columns the slice image (EXR-ready) in *slice.
Status runEvaluation(const EvaluateRequest& request, Reporter& reporter, EndToEndResult* result,
                     Image* slice = nullptr);

}  // namespace probebake
