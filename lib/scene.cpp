#include "scene.h"

#include <algorithm>
#include <cmath>

namespace probebake {

void Bounds::extend(const glm::vec3& p) {
  if (empty) {
    min = max = p;
    empty = false;
  } else {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
}

void Scene::addTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                        uint32_t material) {
  for (const glm::vec3* p : {&a, &b, &c})
    if (!std::isfinite(p->x) || !std::isfinite(p->y) || !std::isfinite(p->z)) {
      ++counts.triangles_non_finite;
      return;
    }
  const glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a), e2 = glm::dvec3(c) - glm::dvec3(a);
  const double area2 = glm::length(glm::cross(e1, e2));
  const double longest = std::max({glm::length(e1), glm::length(e2), glm::length(e2 - e1)});
  // Zero area, or so thin that its float normal is meaningless.
  if (!(area2 > 1e-12 * longest * longest) || !std::isfinite(area2)) {
    ++counts.triangles_degenerate;
    return;
  }
  const uint32_t base = uint32_t(vertices.size());
  vertices.push_back(a);
  vertices.push_back(b);
  vertices.push_back(c);
  triangles.emplace_back(base, base + 1, base + 2);
  normals.push_back(glm::vec3(glm::normalize(glm::cross(e1, e2))));
  triangle_material.push_back(material);
  bounds.extend(a);
  bounds.extend(b);
  bounds.extend(c);
  ++counts.triangles_kept;
  if (material < materials.size() && glm::any(glm::greaterThan(materials[material].emission,
                                                               glm::vec3(0.0f))))
    ++counts.emissive_triangles;
}

float Scene::scale() const {
  const glm::vec3 e = bounds.extent();
  const float m = std::max({e.x, e.y, e.z});
  return m > 0 ? m : 1.0f;
}

}  // namespace probebake
