// SPDX-License-Identifier: AGPL-3.0-or-later
// What a path needs at a vertex, shared by the probe bake (bake.cpp) and the radiance cache
// (radiance_cache.cpp): the tracing context, the random dimensions of a sample, ray offsets,
// visibility, one emitter sample, and next-event estimation of the direct light at a
// Lambertian surface point.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/lights.h"
#include "bake/ray_tracer.h"
#include "core/sampling.h"
#include "import/environment.h"
#include "import/scene.h"

namespace probebake {

struct PathContext {
  const Scene& scene;
  const RayTracer& tracer;
  const EmitterTable& emitters;
  float offset_floor;                     // smallest ray offset, scene units
  const BakeSettings& settings;
  bool light_sampling;  // next_event and there are emitters
  uint64_t* rays;
  const EnvironmentSampler* env;      // null: constant sky
  const ProbeInterpolator* feedback;  // probe feedback mode (may hold no file in pass 0)
  bool feedback_mode;
  int32_t* feedback_hint;
};

// The random numbers of one probe sample, by dimension. With low-discrepancy sampling on,
// the probe's own light samples are randomly shifted R_d points: the emitter sample (dims
// 0-2) from R_3, the environment sample (dims 3-5) from the first 3 coordinates of R_4, so
// the two do not share a generator with each other or with the R2 directions. The path's
// dimensions come from the probe's PCG stream: measured, R_d across 40 path dimensions made
// the error worse (neighbouring coordinates of R_d for large d are nearly parallel for the
// first hundreds of samples), and so would reusing one low-dimensional set at every bounce.
constexpr uint32_t kDimProbeEmitter = 0;  // 3 dims: emitter sample at the probe
constexpr uint32_t kDimProbeEnv = 3;      // 3 dims: environment sample at the probe
constexpr uint32_t kDimBounce = 6;        // then per bounce:
constexpr uint32_t kDimsPerBounce = 9;    //   emitter 3, environment 3, BSDF 2, roulette 1

class SampleDims {
 public:
  SampleDims(bool low_discrepancy, const float* shifts, uint64_t k, Rng& rng)
      : ld_(low_discrepancy), shifts_(shifts), k_(k), rng_(rng) {}
  float operator()(uint32_t dim) const {
    static const RdSequence kR3(3), kR4(4);
    if (!ld_ || dim >= kDimBounce) return rng_.next();
    return dim < kDimProbeEnv ? kR3.value(k_, dim, shifts_[dim])
                              : kR4.value(k_, dim - kDimProbeEnv, shifts_[dim]);
  }

 private:
  bool ld_;
  const float* shifts_;
  uint64_t k_;
  Rng& rng_;
};

// MIS weight of a strategy with density `pdf` against one of density `other`: the power
// heuristic, or (mis off) all weight to light sampling.
inline float misWeight(const PathContext& c, float pdf, float other, bool is_light_sample) {
  if (!c.settings.mis()) return is_light_sample ? 1.0f : 0.0f;
  return powerHeuristic(pdf, other);
}

// The MIS weight of a BSDF- or sphere-sampled ray (density dir_pdf, from `origin`) that hits
// emitting `triangle` (normal n) at x, against the emitter sample there; 1 when lights are
// not sampled.
inline float emitterHitWeight(const PathContext& c, float dir_pdf, uint32_t triangle,
                              const glm::vec3& origin, const glm::vec3& x, const glm::vec3& n) {
  return c.light_sampling ? misWeight(c, dir_pdf, c.emitters.pdfSolidAngle(triangle, origin, x, n), false)
                          : 1.0f;
}

// The same for a ray that escapes along `dir` to the environment map (c.env set).
inline float environmentHitWeight(const PathContext& c, float dir_pdf, const glm::vec3& dir) {
  return c.settings.nextEvent() ? misWeight(c, dir_pdf, c.env->pdf(dir), false) : 1.0f;
}

inline bool emitsTowards(const Material& m, const glm::vec3& normal, const glm::vec3& dir_out) {
  return m.double_sided || glm::dot(normal, dir_out) > 0.0f;
}

// Ray offset: a few float ulps of the point's coordinates, at least the floor.
inline float offsetAt(const PathContext& c, const glm::vec3& p) {
  return 1e-5f * std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) + c.offset_floor;
}

// Unoccluded from `from` along unit `dir` up to `distance` (infinite: to the sky)? Counts a ray.
inline bool visible(const PathContext& c, const glm::vec3& from, const glm::vec3& dir, float distance) {
  ++*c.rays;
  const float far = std::isinf(distance) ? INFINITY : distance * (1.0f - 1e-4f);
  return !c.tracer.occluded(from, dir, 0.0f, far);
}

// One emitter sample seen from `x`: emitted radiance / pdf, the direction in *dir and the
// solid-angle pdf in *pdf (0 when the sample is occluded or faces away). The caller applies
// the MIS weight against its other strategy.
glm::vec3 sampleEmitter(const PathContext& c, const glm::vec3& x, const SampleDims& u,
                        uint32_t dim, glm::vec3* dir, float* pdf);

// Next-event estimation at `p` (already offset) on the side with unit normal `ns`: adds
// `scale` x each light's irradiance estimate to *sum. Punctual lights exactly (one shadow ray
// each), then one emitter sample (dims dim..dim+2) and one environment sample (dim+3..dim+5).
// With `mis` the two samples carry their power-heuristic weight against cosine BSDF sampling
// (whose hits on emitters and the map count the rest); without, weight 1 (nothing else will
// find those lights from p). scale = throughput x albedo/pi gives the reflected radiance.
// Without `punctual`, the punctual lights are left out (a radiance cache's cells hold the
// rest: addPunctualLight adds them where the cache is read).
void addDirectLight(const PathContext& c, const glm::vec3& p, const glm::vec3& ns,
                    const SampleDims& u, uint32_t dim, bool mis, const glm::vec3& scale,
                    glm::vec3* sum, bool punctual = true);

// The punctual lights alone, exactly (one shadow ray each), as addDirectLight adds them.
void addPunctualLight(const PathContext& c, const glm::vec3& p, const glm::vec3& ns,
                      const glm::vec3& scale, glm::vec3* sum);

}  // namespace probebake
