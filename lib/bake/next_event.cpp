// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/next_event.h"

#include <algorithm>
#include <cmath>

#include "probebake/constants.h"

namespace probebake {

glm::vec3 sampleEmitter(const PathContext& c, const glm::vec3& x, const SampleDims& u,
                        uint32_t dim, glm::vec3* dir, float* pdf) {
  *pdf = 0;
  const float u0 = u(dim), u1 = u(dim + 1), u2 = u(dim + 2);
  const EmitterTable::Sample s = c.emitters.sample(x, u0, u1, u2);
  const glm::vec3 d = s.point - x;
  const float dist = glm::length(d);
  if (!(dist > 0)) return glm::vec3(0.0f);
  *dir = d / dist;
  const glm::vec3& n = c.scene.normals[s.triangle];
  const Material& m = c.scene.materials[c.scene.triangle_material[s.triangle]];
  if (!emitsTowards(m, n, -*dir)) return glm::vec3(0.0f);
  *pdf = c.emitters.pdfSolidAngle(s.triangle, x, s.point, n);
  if (!(*pdf > 0) || !visible(c, x, *dir, dist)) return glm::vec3(0.0f);
  return c.scene.surface(s.triangle, s.u, s.v).emission / *pdf;
}

void addPunctualLight(const PathContext& c, const glm::vec3& p, const glm::vec3& ns,
                      const glm::vec3& scale, glm::vec3* sum) {
  for (const auto& light : c.scene.lights) {
    glm::vec3 wl;
    float dist;
    const glm::vec3 e = punctualIlluminance(light, p, &wl, &dist);
    const float cos_x = glm::dot(ns, wl);
    if (cos_x > 0 && (e.x > 0 || e.y > 0 || e.z > 0) && visible(c, p, wl, dist))
      *sum += scale * e * cos_x;
  }
}

void addDirectLight(const PathContext& c, const glm::vec3& p, const glm::vec3& ns,
                    const SampleDims& u, uint32_t dim, bool mis, const glm::vec3& scale,
                    glm::vec3* sum, bool punctual) {
  constexpr float kInvPiF = float(kInvPi);
  if (punctual) addPunctualLight(c, p, ns, scale, sum);
  if (c.light_sampling) {
    glm::vec3 wl;
    float pdf;
    const glm::vec3 le = sampleEmitter(c, p, u, dim, &wl, &pdf);
    const float cos_x = glm::dot(ns, wl);
    if (pdf > 0 && cos_x > 0)
      *sum += scale * le * cos_x * (mis ? misWeight(c, pdf, cos_x * kInvPiF, true) : 1.0f);
  }
  if (c.env && c.settings.nextEvent()) {
    float pdf;
    const glm::vec3 wl = c.env->sample(u(dim + 3), u(dim + 4), u(dim + 5), &pdf);
    const float cos_x = glm::dot(ns, wl);
    if (pdf > 0 && cos_x > 0 && visible(c, p, wl, INFINITY))
      *sum += scale * c.env->radiance(wl) * (cos_x / pdf) *
              (mis ? misWeight(c, pdf, cos_x * kInvPiF, true) : 1.0f);
  }
}

}  // namespace probebake
