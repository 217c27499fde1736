// SPDX-License-Identifier: AGPL-3.0-or-later
// The path integrator: the radiance arriving along one ray, traced through the scene's
// Lambertian surfaces with next-event estimation at each vertex. The probe bake (bake.cpp)
// gathers with it, and so do the radiance cache's own passes (radiance_cache.cpp).
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "bake/next_event.h"

namespace probebake {

// Set for the radiance cache's own gathers. The path reads the cache (c.settings.cache) at
// every vertex from c.settings.cache_depth on, not only there: a vertex whose read fails (no
// cell, or none the point sees) goes on as a path, and the next vertex tries again. The first
// surface's emission (and on a miss at once, the environment) is left out of the returned
// radiance, in *first_emission alone. Counts, per call (0 or 1 each):
struct CacheGather {
  uint32_t reads = 0;      // a read was tried
  uint32_t continued = 0;  // a read failed and the path went on
  uint32_t lost = 0;       // ... and then the bounce cap ended it: light lost
};

// Radiance arriving at `origin` from direction `dir` (cd/m^2), excluding punctual lights seen
// directly from the origin. `dir_pdf` is the density with which `dir` was chosen (for MIS with
// emitter sampling at the origin). *first_emission receives the part emitted by the first
// surface hit itself (or, on a miss, the environment's share). With a cache in the settings
// the path ends at vertex cache_depth with albedo/pi x the cached irradiance there, or goes on
// as a full path where that read fails; `gather` changes this as above.
glm::vec3 incomingRadiance(const PathContext& c, glm::vec3 origin, glm::vec3 dir, float dir_pdf,
                           const SampleDims& u, glm::vec3* first_emission,
                           CacheGather* gather = nullptr);

}  // namespace probebake
