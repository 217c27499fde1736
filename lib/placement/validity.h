// SPDX-License-Identifier: AGPL-3.0-or-later
// Probe validity and relocation (the source article's "probes inside the wall"): each
// candidate shoots a fixed set of rays; if at least `backface_threshold` of them hit the back
// of a single-sided surface the probe is inside geometry. It is then moved out by the smallest
// distance that makes it valid -- just past one of the back faces it saw, at most
// `max_move` x its local spacing -- or reported as inside (the caller drops it). A candidate
// below a ground (belowGround) is invalid in the same way and moved up through it or dropped.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "bake/ray_tracer.h"
#include "core/status.h"
#include "import/scene.h"

namespace probebake {

struct ValiditySettings {
  uint32_t rays = 64;
  float backface_threshold = 0.25f;  // as Unity APV and DDGI use
  float max_move = 0.45f;            // fraction of the spacing (DDGI: 45% of a cell)
};

// The box a grid's outer layer spans over `space` at `spacing`: the space inset by a quarter
// of a cell (a flat axis padded to half a step each side). The inset keeps the outer layer off
// the bounding walls: at 5% of a cell, the depth maps of probes that close to a wall speckled
// the wall and cut a sawtooth into a shadow in view.exr.
Bounds gridBox(const Bounds& space, float spacing);

enum class ProbeStatus : uint8_t {
  kValid,      // kept where it was placed
  kRelocated,  // moved out of geometry
  kInside,     // inside geometry and could not be moved out: dropped
  kBelowGround,  // under a ground nothing is ever seen from (up: its back; down: nothing): dropped
  kMerged,     // within the merge tolerance of another probe: dropped
  kPruned,     // predicted by its neighbours within --prune-error: dropped
};

struct Validated {
  ProbeStatus status = ProbeStatus::kValid;  // kValid, kRelocated or kInside
  glm::vec3 position{0.0f};                  // where it ends up (the candidate if not moved)
  float backface_share = 0;                  // at the candidate
};

// Below a ground: the ray straight up (+Y, glTF's up) meets the back of a single-sided
// surface and the ray straight down meets nothing -- the underside of the world, which no
// viewer sees. (A basement under a floor slab has a floor below it and is kept.)
bool belowGround(const Scene& scene, const RayTracer& tracer, const glm::vec3& p);
// The distance from p to the nearest surface along `rays` directions spread over the sphere;
// INFINITY when every ray escapes.
float nearestSurface(const RayTracer& tracer, const glm::vec3& p, uint32_t rays);

// Share of the fixed ray set from p that hits back faces of single-sided surfaces.
float backfaceShare(const Scene& scene, const RayTracer& tracer, const glm::vec3& p,
                    uint32_t rays);

// Classifies and relocates every candidate; spacing[i] bounds how far candidate i may move.
// With `space`, candidate i moved out of geometry is clamped into gridBox(space, box_step[i])
// (0: not clamped), the box its lattice's outer layer spans: one that poked out of that layer
// would make the hull fan from it to the layer's far corners, and a point just outside would
// be extrapolated from probes metres away. Deterministic and parallel over candidates.
std::vector<Validated> validateCandidates(const Scene& scene, const RayTracer& tracer,
                                          const std::vector<glm::vec3>& candidates,
                                          const std::vector<float>& spacing,
                                          const ValiditySettings& settings,
                                          const Bounds& space = {},
                                          const std::vector<float>& box_step = {});

}  // namespace probebake
