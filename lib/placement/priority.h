// SPDX-License-Identifier: AGPL-3.0-or-later
// Probe priority (the source article's "Light Grid" chapter): a probe earns its place by
// changing the answer. After a coarse bake, each probe's leave-one-out error -- how well the
// tetrahedral interpolation of its neighbours predicts it -- decides whether it is pruned, and
// checkpoints baked directly decide where probes are added. Error everywhere here is
// irradianceDifference (probebake/irradiance_difference.h), as in probebake compare.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "bake/visibility.h"
#include "core/progress.h"
#include "core/status.h"
#include "import/scene.h"
#include "placement/probe_set.h"
#include "probebake/probe_file.h"
#include "probebake/sh.h"

namespace probebake {

// Leave-one-out: for each probe, what the interpolation of the others gives at its position
// (barycentric x visibility). Exact without rebuilding the set: removing a Delaunay vertex
// re-fills its cavity with the Delaunay tetrahedralization of its star, so the enclosing cell
// is found among the star's tetrahedra. has[i] = 0 for probes on the hull (no prediction).
Status leaveOneOut(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                   const Cells& cells, const Visibility* visibility,
                   std::vector<ShRgb>* predicted, std::vector<char>* has);

struct PrioritySettings {
  float prune_error = 0;     // drop probes their neighbours predict within this (0: off)
  float refine_error = 0;    // add probes where checkpoints miss by more than this (0: off)
  size_t max_probes = 200000;
  size_t training_points = 0;  // refinement checkpoints; 0: max(1000, 4 x the probe count)
  uint32_t max_rounds = 8;
};

struct PriorityResult {
  std::vector<int64_t> pruned;       // placement records removed
  size_t added = 0;
  uint32_t prune_rounds = 0, refine_rounds = 0;
  uint64_t rays = 0;
};

// Prunes, then refines, a baked probe set in place. Only added probes are baked (their
// checkpoint bake is their probe bake); they get record -1 (see recordPriority).
// Errors are measured as the run time will interpolate: with depth-moment visibility at
// `visibility_resolution` (0: barycentric weights only).
Status prioritize(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                  const PrioritySettings& settings, uint32_t visibility_resolution,
                  Reporter& reporter, ProbeSet* probes, PriorityResult* result,
                  DepthMomentCache* moment_cache = nullptr);

}  // namespace probebake
