// SPDX-License-Identifier: AGPL-3.0-or-later
// How well a probe set predicts the lighting where no probe sits: checkpoints baked directly,
// compared with the probes' interpolation there by the irradiance difference of
// probebake/irradiance_difference.h. Probe priority trains on such checkpoints; the report's
// held-out evaluation measures on checkpoints that never become probes.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "core/status.h"
#include "import/scene.h"
#include "probebake/probe_file.h"
#include "probebake/sh.h"

namespace probebake {

// n deterministic points uniformly inside the scene's probe space (Scene::space) and outside geometry (validity's
// back-face test), from `seed`. Fewer when the bounds are mostly solid.
std::vector<glm::vec3> checkpointPositions(const Scene& scene, const RayTracer& tracer, size_t n,
                                           uint64_t seed);

struct ErrorSummary {
  size_t count = 0;
  double mean = 0, rms = 0, median = 0, p95 = 0, max = 0;
};
ErrorSummary summarize(std::vector<double> errors);

// A probe file that can be interpolated: positions, SH, optional depth moments, and `cells`
// when given (the positions' own), else fresh ones.
Status interpolatableFile(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                          const Visibility* visibility, ProbeFile* file,
                          const Cells* cells = nullptr);

// The difference at each checkpoint between the interpolation through `file` (visibility
// weighted when the file has depth moments, as the run time does) and `want`.
std::vector<double> interpolationErrors(const ProbeFile& file, const std::vector<glm::vec3>& at,
                                        const std::vector<ShRgb>& want, double floor);

// The same for a probe set given as positions and SH (cells built here).
Status interpolationErrors(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                           const std::vector<glm::vec3>& at, const std::vector<ShRgb>& want,
                           double floor, std::vector<double>* errors,
                           const Visibility* visibility = nullptr);

// Held-out checkpoints: baked directly with a seed of their own, the same points for any
// placement, never added as probes.
struct HeldOut {
  std::vector<glm::vec3> at;
  std::vector<ShRgb> want;
  double floor = 0;
  bool empty() const { return at.empty(); }
};
Status bakeHeldOut(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                   size_t points, HeldOut* out);

// The held-out error of a file's probes, through its own cells (and depth moments, if any):
// its L2 SH alone, as the set's below.
ErrorSummary evaluateHeldOut(const HeldOut& held_out, const ProbeFile& file);

// The held-out error of a probe set (with its depth moments, or none).
Status evaluateHeldOut(const HeldOut& held_out, const std::vector<glm::vec3>& positions,
                       const std::vector<ShRgb>& sh, const Visibility* visibility,
                       ErrorSummary* out);

}  // namespace probebake
