// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/shadow_map.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <glm/glm.hpp>

#include "core/parallel.h"

namespace probebake {

void shadowMapsOf(const Scene& scene, const RayTracer& tracer, uint32_t resolution, ProbeFile* file) {
  file->shadow_maps.clear();
  const Bounds space = scene.space();
  if (resolution == 0 || space.empty) return;
  for (uint32_t s = 0; s < file->punctual_sources.size(); ++s) {
    const PunctualSource& light = file->punctual_sources[s];
    if (light.type != 2) continue;
    const glm::vec3 d = glm::normalize(glm::vec3(light.direction[0], light.direction[1], light.direction[2]));
    const glm::vec3 e1 = glm::normalize(std::abs(d.y) < 0.9f ? glm::cross(d, glm::vec3(0, 1, 0))
                                                             : glm::cross(d, glm::vec3(1, 0, 0)));
    const glm::vec3 e2 = glm::cross(d, e1);
    // The space's corners, a little grown, in the light's frame.
    const glm::vec3 pad = 0.01f * (space.max - space.min) + glm::vec3(1e-6f * scene.scale());
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 corner((c & 1 ? space.max.x + pad.x : space.min.x - pad.x),
                             (c & 2 ? space.max.y + pad.y : space.min.y - pad.y),
                             (c & 4 ? space.max.z + pad.z : space.min.z - pad.z));
      const glm::vec3 f(glm::dot(corner, e1), glm::dot(corner, e2), glm::dot(corner, d));
      lo = glm::min(lo, f);
      hi = glm::max(hi, f);
    }
    const float w = hi.x - lo.x, h = hi.y - lo.y, longest = std::max(w, h);
    ShadowMap m;
    m.source = s;
    m.width = std::max<uint32_t>(1, uint32_t(std::ceil(double(resolution) * w / longest)));
    m.height = std::max<uint32_t>(1, uint32_t(std::ceil(double(resolution) * h / longest)));
    const glm::vec3 origin = lo.x * e1 + lo.y * e2 + lo.z * d, u = w * e1, v = h * e2;
    for (int a = 0; a < 3; ++a) {
      m.origin[size_t(a)] = origin[a];
      m.u[size_t(a)] = u[a];
      m.v[size_t(a)] = v[a];
      m.direction[size_t(a)] = d[a];
    }
    std::vector<float> traced(size_t(m.width) * m.height, FLT_MAX);
    parallelFor(m.height, 8, [&](size_t begin, size_t end) {
      for (size_t j = begin; j != end; ++j)
        for (uint32_t i = 0; i < m.width; ++i) {
          const glm::vec3 p = origin + (float(i) + 0.5f) / float(m.width) * u +
                              (float(j) + 0.5f) / float(m.height) * v;
          Hit hit;
          if (tracer.intersect(p, d, 0.0f, INFINITY, &hit)) traced[j * m.width + i] = hit.t;
        }
    });
    // Each texel keeps the nearest depth of its 3 x 3 neighbourhood on the same surface. The
    // reader filters the four texels around a point's projection, and a surface the sun
    // grazes changes depth by several texels' worth across one: with the depths as traced, a
    // point a few centimetres behind a wall the sun grazes read a neighbour texel's deeper
    // wall as lit (a point 1 cm inside the bundled window room's side wall read 28 times its
    // exact irradiance). A neighbour nearer by more than kSameSurface texels is another
    // surface in front (an occluder's edge over the ground), and is left out: taking it too
    // moved the shadow of the sunlit object's block a texel into the light, and a Cycles point
    // beside its edge read 41% dark.
    constexpr float kSameSurface = 16;
    const float texel = std::max(w / float(m.width), h / float(m.height));
    m.depth.assign(traced.size(), FLT_MAX);
    parallelFor(m.height, 8, [&](size_t begin, size_t end) {
      for (size_t j = begin; j != end; ++j)
        for (uint32_t i = 0; i < m.width; ++i) {
          const float own = traced[j * m.width + i];
          float nearest = own;
          if (own != FLT_MAX)  // a texel that sees no surface keeps seeing none
            for (size_t jj = j > 0 ? j - 1 : 0; jj <= std::min<size_t>(j + 1, m.height - 1); ++jj)
              for (uint32_t ii = i > 0 ? i - 1 : 0; ii <= std::min(i + 1, m.width - 1); ++ii) {
                const float t = traced[jj * m.width + ii];
                if (t < nearest && own - t <= kSameSurface * texel) nearest = t;
              }
          m.depth[j * m.width + i] = nearest;
        }
    });
    file->shadow_maps.push_back(std::move(m));
  }
}

}  // namespace probebake
