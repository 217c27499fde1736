// Probe validity and relocation (the source article's "probes inside the wall"): each grid
// candidate shoots a fixed set of rays; if at least `backface_threshold` of them hit the back
// of a single-sided surface the probe is inside geometry. It is then moved out by the smallest
// distance that makes it valid -- just past one of the back faces it saw, at most
// `max_move` x spacing -- or dropped. Relocated probes that land on another probe are merged
// (dropped).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "ray_tracer.h"
#include "scene.h"
#include "status.h"

namespace probebake {

struct ValiditySettings {
  uint32_t rays = 64;
  float backface_threshold = 0.25f;  // as Unity APV and DDGI use
  float max_move = 0.45f;            // fraction of the spacing (DDGI: 45% of a cell)
};

struct PlacedProbes {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> offsets;  // position - candidate (0 if not moved)
  std::vector<bool> relocated;
  std::vector<glm::vec3> dropped;  // candidates that could not be made valid (or merged)
};

// Share of the fixed ray set from p that hits back faces of single-sided surfaces.
float backfaceShare(const Scene& scene, const RayTracer& tracer, const glm::vec3& p,
                    uint32_t rays);

PlacedProbes validateAndRelocate(const Scene& scene, const RayTracer& tracer,
                                 const std::vector<glm::vec3>& candidates, float spacing,
                                 const ValiditySettings& settings);

}  // namespace probebake
