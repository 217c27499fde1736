// Scenes the tests build in code: boxes of triangles.
#pragma once

#include <glm/glm.hpp>

#include "import/scene.h"

namespace probebake::testing {

// An axis-aligned box of 12 triangles, facing outward (a solid block) or inward (a room).
inline void addBox(Scene* s, const glm::vec3& lo, const glm::vec3& hi, uint32_t material, bool inward) {
  const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                          {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
  // Outward-facing (counter-clockwise from outside) quads.
  const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  for (const auto& f : q) {
    if (inward) {
      s->addTriangle(c[f[0]], c[f[2]], c[f[1]], material);
      s->addTriangle(c[f[0]], c[f[3]], c[f[2]], material);
    } else {
      s->addTriangle(c[f[0]], c[f[1]], c[f[2]], material);
      s->addTriangle(c[f[0]], c[f[2]], c[f[3]], material);
    }
  }
}

}  // namespace probebake::testing
