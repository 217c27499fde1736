// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/path.h"

#include <algorithm>
#include <cmath>

#include "bake/radiance_cache.h"
#include "probebake/constants.h"
#include "probebake/sh.h"

namespace probebake {

glm::vec3 incomingRadiance(const PathContext& c, glm::vec3 origin, glm::vec3 dir, float dir_pdf,
                           const SampleDims& u, glm::vec3* first_emission, CacheGather* gather) {
  constexpr float kInvPiF = float(kInvPi);
  glm::vec3 radiance(0.0f), throughput(1.0f);
  *first_emission = glm::vec3(0.0f);
  // In a gather, the first surface's own light stays out of `radiance`.
  const bool apart = gather != nullptr;
  bool reading = false;  // a gather's read failed: the path is carrying it on
  for (uint32_t depth = 0;; ++depth) {
    const uint32_t dim = kDimBounce + depth * kDimsPerBounce;
    Hit hit;
    ++*c.rays;
    if (!c.tracer.intersect(origin, dir, 0.0f, INFINITY, &hit)) {
      if (c.env) {
        const float w = environmentHitWeight(c, dir_pdf, dir);
        const glm::vec3 l = c.env->radiance(dir) * w;
        if (depth == 0) *first_emission = l;  // surfaces get it by their own env sampling
        if (depth > 0 || !apart) radiance += throughput * l;
      } else {
        radiance += throughput * c.scene.sky;
      }
      break;
    }
    const Material& m = c.scene.materials[hit.material];
    const glm::vec3& n = hit.normal;
    const glm::vec3 x = origin + hit.t * dir;
    const bool front = glm::dot(n, dir) < 0.0f;
    const SurfacePoint sp = c.scene.surface(hit.triangle, hit.material, hit.u, hit.v);
    if ((front || m.double_sided) && m.emits()) {
      const float w = emitterHitWeight(c, dir_pdf, hit.triangle, origin, x, n);
      if (depth == 0) *first_emission = sp.emission * w;
      if (depth > 0 || !apart) radiance += throughput * sp.emission * w;
    }
    if (depth + 1 >= c.settings.max_bounces && !c.feedback_mode) {
      if (reading) gather->lost = 1;
      break;
    }
    // Both faces scatter: continue on the side the ray arrived from.
    const glm::vec3 ns = front ? n : -n;
    const glm::vec3 p = x + offsetAt(c, x) * ns;
    const glm::vec3 f = sp.albedo * kInvPiF;  // Lambertian BRDF
    const bool reflects = f.x > 0 || f.y > 0 || f.z > 0;
    if (c.settings.cache && (depth == c.settings.cache_depth || (reading && depth > c.settings.cache_depth))) {
      if (!reflects) break;
      glm::vec3 direct, rest;
      if (gather) gather->reads = 1;
      if (c.settings.cache->lookup(x, ns, &direct, &rest)) {
        // The punctual lights' hard shadows (a sunlit patch) are exact at x: a cell's mean
        // would carry a lit part's light over its shadowed part (radiance_cache.h).
        radiance += throughput * f * (direct + rest);
        addPunctualLight(c, p, ns, throughput * f, &radiance);
        break;
      }
      if (gather) reading = true, gather->continued = 1;
    }
    // Next-event estimation: punctual lights, then one emitter sample.
    if (reflects) addDirectLight(c, p, ns, u, dim, true, throughput * f, &radiance);
    if (c.feedback_mode) {
      // End here: indirect light at x from the previous pass's probes.
      if (c.feedback && reflects) {
        const CellWeights w = c.feedback->locate({p.x, p.y, p.z}, *c.feedback_hint, false);
        *c.feedback_hint = w.cell;
        const auto e = irradianceFromRadianceSh(c.feedback->interpolate(w), ns.x, ns.y, ns.z);
        radiance += throughput * f * glm::max(glm::vec3(e[0], e[1], e[2]), glm::vec3(0.0f));
      }
      break;
    }
    throughput *= sp.albedo;
    if (depth + 1 >= c.settings.roulette_depth) {
      const float q = std::min(1.0f, std::max({throughput.x, throughput.y, throughput.z}));
      if (!(q > 0.0f) || u(dim + 8) >= q) break;
      throughput /= q;
    }
    origin = p;
    dir = cosineHemisphere(u(dim + 6), u(dim + 7), ns);
    dir_pdf = std::max(0.0f, glm::dot(dir, ns)) * kInvPiF;
  }
  return radiance;
}

}  // namespace probebake
