// The imported scene as plain data: world-space triangles with Lambertian materials and a
// constant sky. Units (DESIGN.md §3): metres, emission and sky radiance in cd/m^2.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace probebake {

struct Material {
  glm::vec3 albedo{1.0f};    // baseColorFactor.rgb (glTF default 1)
  glm::vec3 emission{0.0f};  // emissiveFactor x KHR_materials_emissive_strength, cd/m^2
  // Single-sided surfaces emit from the front face only; both faces scatter light
  // (README "Conventions": what a back-face hit means).
  bool double_sided = false;
};

// KHR_lights_punctual, in world space. Intensity is colour x intensity: cd for point and
// spot lights, lux for directional lights.
struct PunctualLight {
  enum class Type { kPoint, kSpot, kDirectional };
  Type type = Type::kPoint;
  glm::vec3 position{0.0f};              // point, spot
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit, the way light travels (spot, directional)
  glm::vec3 intensity{0.0f};
  float range = 0.0f;  // 0: infinite
  float cos_inner = 1.0f, cos_outer = 0.70710678f;  // spot cone (defaults 0 and pi/4)
};

// An equirectangular environment (cd/m^2, linear RGB, row 0 at the top). Direction d, after
// undoing `rotation` (radians about +Y), maps to u = 0.5 + atan2(d.x, -d.z) / 2pi and
// v = acos(d.y) / pi: +Y is the top row, the image centre looks along -Z.
struct Environment {
  int width = 0, height = 0;
  std::vector<glm::vec3> texels;
  float rotation = 0.0f;
  bool empty() const { return texels.empty(); }
};

struct Bounds {
  glm::vec3 min{0.0f}, max{0.0f};
  bool empty = true;
  void extend(const glm::vec3& p);
  glm::vec3 extent() const { return empty ? glm::vec3(0.0f) : max - min; }
};

struct ImportCounts {
  uint64_t nodes = 0;
  uint64_t triangles_kept = 0;
  uint64_t triangles_degenerate = 0;  // zero area
  uint64_t triangles_non_finite = 0;
  uint64_t primitives_skipped = 0;    // points / lines
  uint64_t emissive_triangles = 0;
  uint64_t point_lights = 0, spot_lights = 0, directional_lights = 0;
};

struct Scene {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;  // counter-clockwise = front, as in glTF
  std::vector<glm::vec3> normals;     // unit front-face normal per triangle
  std::vector<uint32_t> triangle_material;
  std::vector<Material> materials;
  std::vector<PunctualLight> lights;
  glm::vec3 sky{0.0f};  // constant environment radiance, cd/m^2 (when there is no map)
  Environment environment;  // replaces `sky` when not empty
  Bounds bounds;        // of the triangles
  ImportCounts counts;

  // Appends one triangle, dropping (and counting) zero-area and non-finite ones.
  void addTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, uint32_t material);
  // A length that sets ray offsets and default spacing; 1 for an empty scene.
  float scale() const;
};

}  // namespace probebake
