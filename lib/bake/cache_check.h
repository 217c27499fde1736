// SPDX-License-Identifier: AGPL-3.0-or-later
// The radiance cache's bias check: a few probes of the set baked twice at equal paths, through
// the cache and with full paths, and their mean irradiance compared. The cache's cells are
// means over a few fixed surface points, built once for every probe, so whatever error they
// hold is shared by the whole bake and no number of probe paths averages it away; auto mode
// keeps the cache only when the check finds no difference beyond the two bakes' noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "core/status.h"
#include "import/scene.h"

namespace probebake {

struct CacheCheck {
  uint32_t probes = 0;  // checked (0: no check ran)
  uint32_t paths = 0;   // per probe and bake
  // Mean over the checked probes of (L00 through the cache - L00 with full paths) / L00 with
  // full paths, in luminance: the mean irradiance over every direction. And its standard
  // error, paired: each probe's paths are baked in kCacheCheckBatches batches of their own
  // streams, each batch once through the cache and once with full paths from the same
  // stream, so both see the same directions, first hits and light at them, and the spread of
  // the batches' differences holds only what the cache changes (the bundled window room at
  // 4,096 paths: 1.86% unpaired).
  double difference = 0, standard_error = 0;
  // Beyond 3 standard errors and 0.5%: the cache is not kept.
  bool biased() const { return probes > 0 && std::abs(difference) > 3 * standard_error && std::abs(difference) > 0.005; }
};

inline constexpr uint32_t kCacheCheckBatches = 8;

// The probes checked, spread over the set by index, at most `count`.
std::vector<uint32_t> cacheCheckProbes(size_t probes, uint32_t count);

// Bakes the chosen probes of `positions` with `cached` (its cache set) and again without the
// cache, both at `paths` paths from the probes' own random streams, and compares them.
Status checkCacheBias(const Scene& scene, const RayTracer& tracer, const std::vector<glm::vec3>& positions,
                      const BakeSettings& cached, uint32_t count, uint32_t paths, CacheCheck* out);

}  // namespace probebake
