// SPDX-License-Identifier: AGPL-3.0-or-later
// The imported scene as plain data: world-space triangles with Lambertian materials and a
// constant sky. Units (docs/DESIGN.md "Conventions"): metres, emission and sky radiance in cd/m^2.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "import/texture.h"

namespace probebake {

// The largest coordinate magnitude a probe position may have: Embree refuses (asserts on)
// rays whose origin lies beyond its FLT_LARGE, 1.844e18, so probes out there are refused at
// input and such rays are treated as misses.
constexpr float kMaxTraceableCoordinate = 1e18f;

// glTF alphaMode. MASK keeps a hit whose coverage is >= alpha_cutoff; BLEND keeps it with
// probability equal to the coverage (stochastic transparency, from a hash of the ray, so the
// bake stays deterministic).
enum class AlphaMode : uint8_t { kOpaque, kMask, kBlend };

// The diffuse part of a glTF material: what probes need, no more.
struct Material {
  glm::vec3 albedo{1.0f};    // baseColorFactor.rgb (glTF default 1)
  float alpha = 1.0f;        // baseColorFactor.a
  TextureRef base_color;     // x albedo and alpha; sRGB-decoded
  glm::vec3 emission{0.0f};  // emissiveFactor x KHR_materials_emissive_strength, cd/m^2
  TextureRef emissive;       // x emission; sRGB-decoded
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;
  // Single-sided surfaces emit from the front face only; both faces scatter light
  // (docs/scenes_and_placement.md "Conventions": what a back-face hit means).
  bool double_sided = false;

  static Material lambert(const glm::vec3& albedo, const glm::vec3& emission = glm::vec3(0.0f)) {
    Material m;
    m.albedo = albedo;
    m.emission = emission;
    return m;
  }
  bool emits() const { return emission.x > 0 || emission.y > 0 || emission.z > 0; }
  bool cutout() const { return alpha_mode != AlphaMode::kOpaque; }
};

// What a ray hit sees at one point of a surface.
struct SurfacePoint {
  glm::vec3 albedo{1.0f};
  glm::vec3 emission{0.0f};
};

// Per-corner vertex attributes of one triangle, for addTriangle.
struct Corners {
  glm::vec2 uv[2][3] = {};          // TEXCOORD_0, TEXCOORD_1
  glm::vec4 colour[3] = {glm::vec4(1.0f), glm::vec4(1.0f), glm::vec4(1.0f)};  // COLOR_0
};

// What of a light the probes hold, as engines split lights (Unity's Baked and Mixed, Godot's
// Static and Dynamic): all of it; only the light it gives after a bounce, its direct light
// being the engine's own at run time; or none.
enum class LightBake : uint8_t { kAll, kIndirect, kNone };
inline constexpr EnumName<LightBake> kLightBakeNames[] = {
    {LightBake::kAll, "all"}, {LightBake::kIndirect, "indirect"}, {LightBake::kNone, "none"}};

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
  LightBake bake = LightBake::kAll;  // never kNone in Scene::lights
  std::string name;                  // the KHR light's name, or its node's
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
  // The box of `points` (empty for none).
  static Bounds of(const std::vector<glm::vec3>& points) {
    Bounds b;
    for (const glm::vec3& p : points) b.extend(p);
    return b;
  }
  glm::vec3 extent() const { return empty ? glm::vec3(0.0f) : max - min; }
  // Inside or on the box (never, when empty).
  bool contains(const glm::vec3& p) const {
    return !empty && p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= max.x &&
           p.y <= max.y && p.z <= max.z;
  }
};

struct ImportCounts {
  uint64_t nodes = 0;
  uint64_t triangles_kept = 0;
  uint64_t triangles_degenerate = 0;  // zero area
  uint64_t triangles_non_finite = 0;
  uint64_t primitives_skipped = 0;    // points / lines
  uint64_t emissive_triangles = 0;
  uint64_t materials = 0, textures = 0, textures_failed = 0;  // textures: decoded and used
  uint64_t markers = 0, volumes = 0;  // authored probe markers and volumes (node extras)
  uint64_t point_lights = 0, spot_lights = 0, directional_lights = 0;
  uint64_t lights_indirect = 0, lights_none = 0;  // lights baked `indirect` and `none` (LightBake)
};

// A probe volume authored in the scene (node extras, docs/scenes_and_placement.md "Authoring probes"): a grid over
// the node's cube [-1, 1]^3, transformed to world space.
struct ProbeVolume {
  glm::mat4 world_from_cube{1.0f};
  float spacing = 0.0f;  // scene units; 0: the command line's --spacing
  uint32_t node = 0;     // glTF node index, for messages
};

// The first perspective camera met walking the default scene (glTF: it looks along its local
// -Z with +Y up), for the scene view.
struct Camera {
  glm::vec3 position{0.0f}, forward{0.0f, 0.0f, -1.0f}, up{0.0f, 1.0f, 0.0f};
  float yfov = 0.8f;  // radians
  uint32_t node = 0;
};

struct Scene {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;  // counter-clockwise = front, as in glTF
  std::vector<glm::vec3> normals;     // unit front-face normal per triangle
  std::vector<uint32_t> triangle_material;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  // Per triangle corner (3 x triangle index + corner), filled only when some material needs
  // them: corner_uv[k] when a texture reads TEXCOORD_k, corner_colour when a mesh has COLOR_0.
  bool store_uv[2] = {false, false};
  bool store_colour = false;
  std::vector<glm::vec2> corner_uv[2];
  std::vector<glm::vec4> corner_colour;
  // The lights that take part in the bake (a light baked as `none` is not among them), and
  // what of each light of the scene the probes hold, in scene order, `none` included.
  std::vector<PunctualLight> lights;
  std::vector<LightBake> light_bake;
  std::vector<glm::vec3> markers;      // authored probe positions, world space
  std::vector<uint32_t> marker_nodes;  // their glTF node indices
  std::vector<ProbeVolume> volumes;
  bool has_camera = false;
  Camera camera;
  glm::vec3 sky{0.0f};  // constant environment radiance, cd/m^2 (when there is no map)
  // In a scene lit from outside (space()), how far above the geometry's lowest point the
  // probe space reaches at least (scene units: metres in glTF): room for people and props
  // above the ground, where an open scene's geometry alone would end the space just above
  // its tallest object.
  float headroom = 2.0f;
  Environment environment;  // replaces `sky` when not empty
  Bounds bounds;        // of the triangles
  // Objects, for probes at an object's own scale (placement): object i is the triangles from
  // object_begin[i] to the next object's first (one glTF mesh instance), object_bounds[i]
  // their bounds. Triangles added before any beginObject() form object 0.
  std::vector<size_t> object_begin;
  std::vector<Bounds> object_bounds;
  ImportCounts counts;
  // The files the import read besides the scene file itself (external buffers and images),
  // resolved, each once, in the order first read: what a plan of the scene must cover.
  std::vector<std::string> files;

  // Appends one triangle, dropping (and counting) zero-area and non-finite ones. Returns
  // whether it was kept. `corners` (optional) supplies the stored vertex attributes.
  bool addTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, uint32_t material,
                   const Corners* corners = nullptr);
  // The triangles added from now on form a new object (an empty one is dropped).
  void beginObject();
  // Albedo and emission at barycentrics (u, v) of a triangle, Embree's convention:
  // p = (1 - u - v) a + u b + v c. Factors x textures x vertex colour.
  SurfacePoint surface(uint32_t triangle, float u, float v) const {
    return surface(triangle, triangle_material[triangle], u, v);
  }
  // The same, given the triangle's material (as a ray hit carries it).
  SurfacePoint surface(uint32_t triangle, uint32_t material, float u, float v) const;
  // The triangle's area, in double precision.
  double triangleArea(uint32_t triangle) const;
  // Alpha coverage at (u, v): baseColorFactor.a x texture alpha x COLOR_0 alpha.
  float coverage(uint32_t triangle, float u, float v) const;
  bool hasCutouts() const;
  // A length that sets ray offsets and default spacing; 1 for an empty scene.
  float scale() const;
  // The space probes must cover, where dynamic objects may go (docs/DESIGN.md "Placement"):
  // the triangles' bounds with the point and spot lights in them; an axis thinner than a
  // sixteenth of the longest grown to that (a floor upwards only: things stand on it); and
  // where light comes from outside (a sky, an environment map, a sun), a margin of a
  // sixteenth of the longest extent, at least 25 cm, on every side but the bottom, so the air
  // around an object under the sky is inside the probes' hull, and upwards at least `headroom`
  // above the lowest point. It depends on the scene (and its headroom) alone, so held-out
  // points are the same for any bake settings. Empty for a scene without triangles.
  Bounds space() const;
};

}  // namespace probebake
