// SPDX-License-Identifier: AGPL-3.0-or-later
#include "import/scene.h"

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

void Scene::beginObject() {
  if (!object_begin.empty() && object_begin.back() == triangles.size()) return;
  object_begin.push_back(triangles.size());
  object_bounds.emplace_back();
}

bool Scene::addTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                        uint32_t material, const Corners* corners) {
  for (const glm::vec3* p : {&a, &b, &c})
    if (!std::isfinite(p->x) || !std::isfinite(p->y) || !std::isfinite(p->z)) {
      ++counts.triangles_non_finite;
      return false;
    }
  const glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a), e2 = glm::dvec3(c) - glm::dvec3(a);
  const double area2 = glm::length(glm::cross(e1, e2));
  const double longest = std::max({glm::length(e1), glm::length(e2), glm::length(e2 - e1)});
  // Zero area, or so thin that its float normal is meaningless.
  if (!(area2 > 1e-12 * longest * longest) || !std::isfinite(area2)) {
    ++counts.triangles_degenerate;
    return false;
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
  if (object_begin.empty()) beginObject();
  for (const glm::vec3* p : {&a, &b, &c}) object_bounds.back().extend(*p);
  ++counts.triangles_kept;
  if (material < materials.size() && materials[material].emits()) ++counts.emissive_triangles;
  const Corners none;
  const Corners& k = corners ? *corners : none;
  for (int set = 0; set < 2; ++set)
    if (store_uv[set]) corner_uv[set].insert(corner_uv[set].end(), k.uv[set], k.uv[set] + 3);
  if (store_colour) corner_colour.insert(corner_colour.end(), k.colour, k.colour + 3);
  return true;
}

namespace {

template <typename T>
T blend(const std::vector<T>& corners, uint32_t triangle, float u, float v) {
  const size_t i = size_t(triangle) * 3;
  return corners[i] * (1.0f - u - v) + corners[i + 1] * u + corners[i + 2] * v;
}

glm::vec4 lookup(const Scene& s, const TextureRef& ref, uint32_t triangle, float u, float v) {
  const auto& uvs = s.corner_uv[ref.texcoord & 1];
  if (uvs.empty()) return s.textures[size_t(ref.texture)].sample(glm::vec2(0.0f));
  const glm::vec3 t = ref.transform * glm::vec3(blend(uvs, triangle, u, v), 1.0f);
  return s.textures[size_t(ref.texture)].sample(glm::vec2(t));
}

}  // namespace

SurfacePoint Scene::surface(uint32_t triangle, uint32_t material, float u, float v) const {
  const Material& m = materials[material];
  SurfacePoint p{m.albedo, m.emission};
  if (!corner_colour.empty()) p.albedo *= glm::vec3(blend(corner_colour, triangle, u, v));
  if (m.base_color.used()) p.albedo *= glm::vec3(lookup(*this, m.base_color, triangle, u, v));
  if (m.emissive.used() && m.emits())
    p.emission *= glm::vec3(lookup(*this, m.emissive, triangle, u, v));
  return p;
}

double Scene::triangleArea(uint32_t triangle) const {
  const auto& t = triangles[triangle];
  const glm::dvec3 a(vertices[t.x]), b(vertices[t.y]), c(vertices[t.z]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

float Scene::coverage(uint32_t triangle, float u, float v) const {
  const Material& m = materials[triangle_material[triangle]];
  float a = m.alpha;
  if (!corner_colour.empty()) a *= blend(corner_colour, triangle, u, v).w;
  if (m.base_color.used()) a *= lookup(*this, m.base_color, triangle, u, v).w;
  return a;
}

bool Scene::hasCutouts() const {
  for (const auto& m : materials)
    if (m.cutout()) return true;
  return false;
}

namespace {
// Under the sky, around a small object, dynamic objects pass within a hand's reach of it:
// points 4-30 cm from the shared FlightHelmet (72 cm tall, no floor) lay outside a sixteenth's
// margin (4.5 cm) and came out up to 26% dark, the hull's edge probes' light extrapolated
// (tests/reference/flight_helmet: 5.1% RMS, 26% max end to end; with this margin 0.73%, 2.0%).
// glTF's unit is the metre.
constexpr float kOpenMargin = 0.25f;
}  // namespace

Bounds Scene::space() const {
  Bounds b = bounds;
  if (b.empty) return b;
  for (const auto& l : lights)
    if (l.type != PunctualLight::Type::kDirectional) b.extend(l.position);
  const glm::vec3 e = b.extent();
  const float margin = std::max({e.x, e.y, e.z}) / 16.0f;
  for (int a = 0; a < 3; ++a)
    if (e[a] < margin) {
      if (a == 1) {
        b.max.y = b.min.y + margin;
      } else {
        b.min[a] -= 0.5f * (margin - e[a]);
        b.max[a] += 0.5f * (margin - e[a]);
      }
    }
  bool lit_from_outside = !environment.empty() || sky != glm::vec3(0.0f);
  for (const auto& l : lights)
    if (l.type == PunctualLight::Type::kDirectional && l.intensity != glm::vec3(0.0f))
      lit_from_outside = true;
  if (lit_from_outside) {
    const float open = std::max(margin, kOpenMargin);
    b.min.x -= open, b.max.x += open;
    b.min.z -= open, b.max.z += open;
    b.max.y = std::max(b.max.y + open, bounds.min.y + headroom);
  }
  return b;
}

float Scene::scale() const {
  const glm::vec3 e = bounds.extent();
  const float m = std::max({e.x, e.y, e.z});
  return m > 0 ? m : 1.0f;
}

}  // namespace probebake
