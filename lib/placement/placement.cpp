// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/placement.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace probebake {
namespace {
}  // namespace

Status placeGrid(const Bounds& bounds, const GridSettings& settings, std::vector<glm::vec3>* out,
                 float* spacing_used) {
  out->clear();
  if (bounds.empty)
    return {ErrorCode::kBadInput,
            "the scene has no geometry to place a grid over; give explicit probe positions"};
  const glm::vec3 extent = bounds.extent();
  const float longest = std::max({extent.x, extent.y, extent.z});
  float spacing = settings.spacing > 0 ? settings.spacing : longest / float(std::max(1u, settings.divisions));
  if (!(spacing > 0) || !std::isfinite(spacing)) spacing = 1.0f;
  // The probes span the bounds, inset by a quarter of a cell, so the hull holds the scene's
  // free air (held-out points 2% of the scene's size from walls: 8 of 256 outside on the
  // bundled Cornell box, against 79 for cell centres).
  const Bounds box = gridBox(bounds, spacing);
  uint64_t count[3], total = 1;
  glm::vec3 lo, span;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil(double(extent[a]) / double(spacing));
    count[a] = uint64_t(std::max(2.0, std::min(cells + 1.0, 1e7)));
    total *= count[a];
    if (total > settings.max_probes)
      return {ErrorCode::kUsage, "a grid at spacing " + std::to_string(spacing) +
                                     " would exceed " + std::to_string(settings.max_probes) +
                                     " probes; raise the spacing or the probe limit"};
    lo[a] = box.min[a];
    span[a] = box.max[a] - box.min[a];
  }
  out->reserve(size_t(total));
  for (uint64_t k = 0; k < count[2]; ++k)
    for (uint64_t j = 0; j < count[1]; ++j)
      for (uint64_t i = 0; i < count[0]; ++i) {
        const uint64_t at[3] = {i, j, k};
        glm::vec3 p;
        // The outer layers exactly on the box's faces (a relocated probe clamped into the box
        // lands on the same plane), the rest evenly between.
        for (int a = 0; a < 3; ++a)
          p[a] = at[a] == 0               ? box.min[a]
                 : at[a] + 1 == count[a] ? box.max[a]
                                         : float(double(lo[a]) + double(at[a]) / double(count[a] - 1) *
                                                                     double(span[a]));
        out->push_back(p);
      }
  if (spacing_used) *spacing_used = spacing;
  return Status::ok();
}

size_t Placement::count(ProbeStatus s) const {
  return size_t(std::count_if(probes.begin(), probes.end(),
                              [s](const PlacedProbe& p) { return p.status == s; }));
}

namespace {

float defaultSpacing(const Bounds& b, const GridSettings& grid) {
  if (grid.spacing > 0) return grid.spacing;
  const glm::vec3 e = b.extent();
  const float longest = std::max({e.x, e.y, e.z});
  return longest > 0 ? longest / float(std::max(1u, grid.divisions)) : 1.0f;
}

// Cell centres of a grid over a volume's cube [-1, 1]^3: at least 2 per axis of non-zero
// length, so a volume alone still spans 3-D.
Status placeVolume(const ProbeVolume& v, float spacing, uint64_t max_probes, uint32_t index,
                   std::vector<PlacedProbe>* out) {
  uint64_t n[3], total = 1;
  for (int a = 0; a < 3; ++a) {
    const float len = 2.0f * glm::length(glm::vec3(v.world_from_cube[a]));
    n[a] = len > 0 ? uint64_t(std::max(2.0, std::min(1e7, std::ceil(double(len) / spacing)))) : 1;
    total *= n[a];
    if (total > max_probes)
      return {ErrorCode::kUsage, "/nodes/" + std::to_string(v.node) + ": the probe volume at spacing " +
                                     std::to_string(spacing) + " would exceed " +
                                     std::to_string(max_probes) + " probes"};
  }
  for (uint64_t k = 0; k < n[2]; ++k)
    for (uint64_t j = 0; j < n[1]; ++j)
      for (uint64_t i = 0; i < n[0]; ++i) {
        const glm::vec3 local(float(-1.0 + (2.0 * double(i) + 1.0) / double(n[0])),
                              float(-1.0 + (2.0 * double(j) + 1.0) / double(n[1])),
                              float(-1.0 + (2.0 * double(k) + 1.0) / double(n[2])));
        PlacedProbe p;
        p.candidate = p.position = glm::vec3(v.world_from_cube * glm::vec4(local, 1.0f));
        p.spacing = spacing;
        p.source = ProbeSource::kVolume;
        p.origin = index;
        out->push_back(p);
      }
  return Status::ok();
}

using Key = std::tuple<int64_t, int64_t, int64_t>;
constexpr double kObjectCells = 8;  // feature levels: cells across an object's diagonal
struct KeyHash {
  size_t operator()(const Key& k) const {
    uint64_t h = uint64_t(std::get<0>(k)) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(std::get<1>(k)) * 0xC2B2AE3D27D4EB4Full + (h >> 29);
    h ^= uint64_t(std::get<2>(k)) * 0x165667B19E3779F9ull + (h >> 31);
    return size_t(h);
  }
};

// Points on the surfaces a sun lights, in a scene it leaves mostly in shade (a floor patch under
// a window): the light they reflect changes as fast beside them as beside an area light, and
// the patch is often the brightest thing in the room, so the feature levels refine beside them
// as beside emitters. A lattice of about one point per step^2 of each triangle (at least
// one), each lit when it faces a sun and sees it. Empty when the suns light more than a tenth
// of the surface (an open scene under the sun is lit evenly) or there is none.
std::vector<glm::vec3> sunlitPatches(const Scene& scene, const RayTracer& tracer, double step) {
  std::vector<glm::vec3> suns;
  for (const PunctualLight& l : scene.lights)
    if (l.type == PunctualLight::Type::kDirectional && l.intensity != glm::vec3(0.0f))
      suns.push_back(-glm::normalize(l.direction));
  std::vector<glm::vec3> lit;
  if (suns.empty() || !(step > 0)) return lit;
  constexpr size_t kMaxPoints = size_t(1) << 22;
  double total = 0, lit_area = 0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) total += scene.triangleArea(t);
  const double per_point = std::max(step * step, total / double(kMaxPoints));
  const float eps = 1e-4f * scene.scale();
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const double area = scene.triangleArea(t);
    const glm::uvec3& tri = scene.triangles[t];
    const glm::vec3 a = scene.vertices[tri.x], b = scene.vertices[tri.y], c = scene.vertices[tri.z];
    const bool two_sided = scene.materials[scene.triangle_material[t]].double_sided;
    const uint32_t k = uint32_t(std::clamp(std::ceil(std::sqrt(2.0 * area / per_point)), 1.0, 4096.0));
    const double share = area / (0.5 * double(k) * double(k + 1));
    for (uint32_t i = 0; i < k; ++i)
      for (uint32_t j = 0; i + j < k; ++j) {
        const float u = (float(i) + 1.0f / 3.0f) / float(k), v = (float(j) + 1.0f / 3.0f) / float(k);
        const glm::vec3 p = a + u * (b - a) + v * (c - a);
        for (const glm::vec3& l : suns) {
          glm::vec3 n = scene.normals[t];
          if (glm::dot(n, l) <= 0 && two_sided) n = -n;
          if (glm::dot(n, l) <= 0 || tracer.occluded(p + eps * n, l, 0.0f, INFINITY)) continue;
          lit.push_back(p);
          lit_area += share;
          break;
        }
      }
  }
  if (lit_area > 0.1 * total) lit.clear();
  return lit;
}

// Geometry-adaptive octree over the bounds: a cell is split while geometry passes within it
// (a triangle's bounding box, grown by one finest cell, overlaps it), down to `levels` levels;
// each leaf holds one probe at its centre. Surfaces get the finest spacing, empty space the
// coarsest, and the probe count follows the surface area rather than the volume.
// With `faces` (the scene grid: gridBox at the finest spacing), a leaf on the box's boundary
// puts its probe on that face, as the uniform grid's outer layer is: leaves of every size then
// share each face's plane, so the hull is the box and extrapolates from the probes next to a
// point (cell centres, half a cell in for a fine leaf and eight for a coarse one, made a hull
// of slivers from a few low probes to far corners: 75% error beside a floor).
Status placeAdaptive(const Scene& scene, const glm::dmat4& world_from_box, float spacing,
                     uint32_t levels, uint64_t max_probes, ProbeSource source, uint32_t origin,
                     std::vector<PlacedProbe>* out, const Bounds* faces = nullptr,
                     uint32_t feature_levels = 0, const std::vector<glm::vec3>* bright = nullptr) {
  // The lattice lives in the box's coordinates [0, 1]^3; `length` is each axis in the world.
  const glm::dmat4 box_from_world = glm::inverse(world_from_box);
  glm::dvec3 length;
  for (int a = 0; a < 3; ++a) length[a] = glm::length(glm::dvec3(world_from_box[a]));
  const double coarse = double(spacing) * double(1u << levels);
  const uint32_t depth = levels + feature_levels;  // the deepest level
  int64_t roots[3];
  glm::dvec3 fine;  // finest cell size per axis, box units
  for (int a = 0; a < 3; ++a) {
    roots[a] = int64_t(std::max(2.0, std::ceil(length[a] / coarse)));
    fine[a] = 1.0 / double(roots[a] << depth);
  }
  const int64_t res[3] = {roots[0] << depth, roots[1] << depth, roots[2] << depth};
  if (double(res[0]) * double(res[1]) * double(res[2]) > 1e12)
    return {ErrorCode::kUsage, "adaptive placement at spacing " + std::to_string(spacing) +
                                   " is too fine for the scene; raise the spacing"};
  // split[l]: the cells at level l that split. Below L, those geometry passes near (marked at
  // level L, then halved up); from L on, those where two planes meet (marked at the deepest
  // level, an edge, a corner, an object on a floor).
  std::vector<std::unordered_set<Key, KeyHash>> split(depth);
  struct Plane {
    glm::dvec3 n;
    double d;
    bool several;    // another plane passes near the cell too
    double object;   // the smallest object's diagonal among them (world units)
  };
  std::unordered_map<Key, Plane, KeyHash> planes;  // at the deepest level
  // Beside an emitter (cells at the deepest level within two of its triangles' bounds): its
  // direct light changes on the scale of the distance to it, and within a cell of a large one
  // a grid probe's neighbours see it from angles far apart (the bundled two rooms: 8 cm under
  // a 60 cm light, 42% error at the default's spacing, 9% at half of it).
  // Only lights, not glowing walls: an emissive material covering more than a tenth of the
  // surface (the furnace's every wall) lights the space evenly, and is left out.
  std::vector<uint8_t> light_material(scene.materials.size(), 0);
  if (feature_levels > 0) {
    std::vector<double> area(scene.materials.size(), 0.0);
    double total = 0;
    for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
      const double a = scene.triangleArea(t);
      area[scene.triangle_material[t]] += a;
      total += a;
    }
    for (size_t m = 0; m < scene.materials.size(); ++m)
      light_material[m] = scene.materials[m].emits() && area[m] <= 0.1 * total;
  }
  std::unordered_set<Key, KeyHash> beside_emitters;
  const double flat = 0.125 * std::min({fine[0] * length[0], fine[1] * length[1], fine[2] * length[2]});
  uint64_t marks = 0;
  // The visits allowed in all: a triangle smaller than a cell visits 27 a call, 3 calls at
  // most, so a fine mesh of small triangles (10M on the generated hall) always fits; what is
  // refused is large triangles at a spacing far too fine for them.
  const uint64_t max_marks = 200000000ull + 81ull * scene.triangles.size();
  // Visits the cells of size `cell` (box units; n per axis) that the triangle's bounds, grown
  // by one cell, overlap.
  auto mark = [&](const glm::dvec3& mn, const glm::dvec3& mx, const glm::dvec3& cell,
                  const int64_t* n, auto&& at) -> bool {
    int64_t i0[3], i1[3];
    for (int k = 0; k < 3; ++k) {
      i0[k] = std::clamp<int64_t>(int64_t(std::floor(mn[k] / cell[k])) - 1, 0, n[k] - 1);
      i1[k] = std::clamp<int64_t>(int64_t(std::floor(mx[k] / cell[k])) + 1, 0, n[k] - 1);
    }
    marks += uint64_t(i1[0] - i0[0] + 1) * uint64_t(i1[1] - i0[1] + 1) * uint64_t(i1[2] - i0[2] + 1);
    if (marks > max_marks) return false;
    for (int64_t z = i0[2]; z <= i1[2]; ++z)
      for (int64_t y = i0[1]; y <= i1[1]; ++y)
        for (int64_t x = i0[0]; x <= i1[0]; ++x) at({x, y, z});
    return true;
  };
  auto tooManyCells = [&]() -> Status {
    return {ErrorCode::kUsage, "adaptive placement at spacing " + std::to_string(spacing) +
                                   " touches too many cells; raise the spacing or lower the levels"};
  };
  const glm::dvec3 base_cell = fine * double(1u << feature_levels);
  const int64_t base_res[3] = {roots[0] << levels, roots[1] << levels, roots[2] << levels};
  size_t object = 0;
  for (size_t t = 0; t < scene.triangles.size(); ++t) {
    while (object + 1 < scene.object_begin.size() && scene.object_begin[object + 1] <= t) ++object;
    const double object_size = object < scene.object_bounds.size()
                                   ? double(glm::length(scene.object_bounds[object].extent()))
                                   : INFINITY;
    const auto& tri = scene.triangles[t];
    glm::dvec3 mn(INFINITY), mx(-INFINITY);
    for (uint32_t v : {tri.x, tri.y, tri.z}) {
      const glm::dvec3 q = glm::dvec3(box_from_world * glm::dvec4(glm::dvec3(scene.vertices[v]), 1.0));
      mn = glm::min(mn, q);
      mx = glm::max(mx, q);
    }
    bool outside = false;
    for (int k = 0; k < 3; ++k) outside |= mx[k] < -2 * base_cell[k] || mn[k] > 1 + 2 * base_cell[k];
    if (outside) continue;  // a volume sees only the geometry inside it
    bool ok = mark(mn, mx, base_cell, base_res, [&](const Key& k) {
      if (levels > 0) split[levels - 1].insert({std::get<0>(k) >> 1, std::get<1>(k) >> 1, std::get<2>(k) >> 1});
    });
    if (ok && light_material[scene.triangle_material[t]])
      ok = mark(mn - fine, mx + fine, fine, res, [&](const Key& k) { beside_emitters.insert(k); });
    if (ok && feature_levels > 0) {
      const glm::dvec3 a(scene.vertices[tri.x]), b(scene.vertices[tri.y]), c(scene.vertices[tri.z]);
      const glm::dvec3 cr = glm::cross(b - a, c - a);
      const double area2 = glm::length(cr);
      if (area2 > 0) {
        // The plane, one way round (a floor and a block's bottom face on it are one plane).
        glm::dvec3 n = cr / area2;
        const int big = std::abs(n.x) >= std::abs(n.y) && std::abs(n.x) >= std::abs(n.z) ? 0
                        : std::abs(n.y) >= std::abs(n.z)                             ? 1
                                                                                     : 2;
        if (n[big] < 0) n = -n;
        const double d = glm::dot(n, a);
        ok = mark(mn, mx, fine, res, [&](const Key& k) {
          auto [it, added] = planes.try_emplace(k, Plane{n, d, false, object_size});
          Plane& p = it->second;
          if (added) return;
          p.object = std::min(p.object, object_size);
          if (!p.several && (glm::dot(p.n, n) < 0.985 || std::abs(p.d - d) > flat)) p.several = true;
        });
      }
    }
    if (!ok) return tooManyCells();
  }
  // Beside a sunlit patch (`bright`), as beside an emitter.
  if (bright && feature_levels > 0)
    for (const glm::vec3& q : *bright) {
      const glm::dvec3 b = glm::dvec3(box_from_world * glm::dvec4(glm::dvec3(q), 1.0));
      if (!mark(b, b, fine, res, [&](const Key& k) { beside_emitters.insert(k); })) return tooManyCells();
    }
  for (uint32_t l = levels; l-- > 1;)
    for (const auto& [x, y, z] : split[l]) split[l - 1].insert({x >> 1, y >> 1, z >> 1});
  // The feature levels: a deepest-level cell's ancestors from level `levels` down split where
  // splits(up) holds, `up` levels above the deepest.
  auto splitAncestors = [&](const Key& k, auto&& splits) {
    const auto [x, y, z] = k;
    for (uint32_t l = depth; l-- > levels;) {
      const uint32_t up = depth - l;
      if (splits(up)) split[l].insert({x >> up, y >> up, z >> up});
    }
  };
  // Where planes meet, a cell at level l splits while it is larger than 1/kObjectCells of the
  // smallest object there: probes at the object's own scale, none finer for a large one.
  const double fine_size = std::max({fine[0] * length[0], fine[1] * length[1], fine[2] * length[2]});
  for (const auto& [k, plane] : planes)
    if (plane.several)
      splitAncestors(k, [&, object = plane.object](uint32_t up) {
        return fine_size * double(1u << up) > object / kObjectCells;
      });
  // Beside a light, at every level.
  for (const Key& k : beside_emitters) splitAncestors(k, [](uint32_t) { return true; });
  struct Cell {
    int64_t x, y, z;
    uint32_t level;
  };
  double fine_world = 0;
  for (int a = 0; a < 3; ++a) fine_world = std::max(fine_world, fine[a] * length[a]);

  for (int64_t rz = 0; rz < roots[2]; ++rz)
    for (int64_t ry = 0; ry < roots[1]; ++ry)
      for (int64_t rx = 0; rx < roots[0]; ++rx) {
        std::vector<Cell> stack{{rx, ry, rz, 0}};
        while (!stack.empty()) {
          const Cell c = stack.back();
          stack.pop_back();
          if (c.level < depth && split[c.level].count({c.x, c.y, c.z})) {
            for (int child = 7; child >= 0; --child)  // pushed in reverse: visited 0..7
              stack.push_back({2 * c.x + (child & 1), 2 * c.y + (child >> 1 & 1),
                               2 * c.z + (child >> 2 & 1), c.level + 1});
            continue;
          }
          const double size = double(1u << (depth - c.level));
          glm::dvec3 local;
          int64_t at[3];
          for (int a = 0; a < 3; ++a) {
            at[a] = a == 0 ? c.x : a == 1 ? c.y : c.z;
            local[a] = (double(at[a]) + 0.5) * size * fine[a];
          }
          PlacedProbe p;
          p.candidate = glm::vec3(world_from_box * glm::dvec4(local, 1.0));
          if (faces) {
            for (int a = 0; a < 3; ++a) {
              if (at[a] == 0) p.candidate[a] = faces->min[a];
              if ((at[a] + 1) * int64_t(size) == res[a]) p.candidate[a] = faces->max[a];
            }
            p.box_step = spacing;
          }
          p.position = p.candidate;
          p.spacing = float(size * fine_world);
          p.source = source;
          p.origin = origin;
          out->push_back(p);
          if (out->size() > max_probes)
            return {ErrorCode::kUsage, "adaptive placement would exceed " + std::to_string(max_probes) +
                                           " probes; raise the spacing or the probe limit"};
        }
      }
  return Status::ok();
}

// Density around point and spot lights. A light's direct light falls off as 1/r^2 and the
// surfaces nearest it are lit most, so close by it changes far faster than the grid's spacing.
// Level L adds a lattice of spacing h = spacing / 2^L centred on the light (its nodes half a
// step off it) reaching kLightReach h from it, while h is at least a quarter of the light's
// distance to the nearest surface: the scale of the pool of light it casts, and so of its
// bounced light. Nodes are clamped into gridBox(space, h), so levels coarser than a thin space
// still fill its layers; near-duplicates merge later.
constexpr int kLightReach = 4;       // lattice half-width, in steps
constexpr int kMaxLightLevels = 8;
constexpr size_t kMaxRefinedLights = 64;  // the brightest, by intensity

void placeAroundLights(const Scene& scene, const RayTracer& tracer, const Bounds& space,
                       float spacing, std::vector<PlacedProbe>* out) {
  std::vector<uint32_t> lights;
  for (uint32_t i = 0; i < scene.lights.size(); ++i) {
    const PunctualLight& l = scene.lights[i];
    if (l.type != PunctualLight::Type::kDirectional && l.intensity != glm::vec3(0.0f)) lights.push_back(i);
  }
  auto power = [&](uint32_t i) {
    const glm::vec3 c = scene.lights[i].intensity;
    return c.x + c.y + c.z;
  };
  std::stable_sort(lights.begin(), lights.end(), [&](uint32_t a, uint32_t b) { return power(a) > power(b); });
  if (lights.size() > kMaxRefinedLights) lights.resize(kMaxRefinedLights);
  for (uint32_t li : lights) {
    const glm::vec3 c = scene.lights[li].position;
    const float pool = nearestSurface(tracer, c, 64);
    const float h_min = std::isfinite(pool) ? 0.25f * pool : spacing;
    float h = 0.5f * spacing;
    for (int level = 1; level <= kMaxLightLevels && h >= h_min; ++level, h *= 0.5f) {
      const Bounds box = gridBox(space, h);
      for (int k = -kLightReach; k < kLightReach; ++k)
        for (int j = -kLightReach; j < kLightReach; ++j)
          for (int i = -kLightReach; i < kLightReach; ++i) {
            const glm::vec3 step(float(i) + 0.5f, float(j) + 0.5f, float(k) + 0.5f);
            PlacedProbe p;
            p.candidate = p.position = glm::clamp(c + h * step, box.min, box.max);
            p.spacing = p.box_step = h;
            p.source = ProbeSource::kLight;
            p.origin = li;
            out->push_back(p);
          }
    }
  }
}

// The scene bounds as a box (flat axes padded to one spacing).
glm::dmat4 boundsBox(const Bounds& bounds, float spacing) {
  Bounds b = bounds;
  for (int a = 0; a < 3; ++a)
    if (b.max[a] - b.min[a] <= 0) b.min[a] -= 0.5f * spacing, b.max[a] += 0.5f * spacing;
  glm::dmat4 m(1.0);
  for (int a = 0; a < 3; ++a) {
    m[a][a] = double(b.max[a]) - double(b.min[a]);
    m[3][a] = double(b.min[a]);
  }
  return m;
}

// A volume's cube [-1, 1]^3 as a box [0, 1]^3.
glm::dmat4 volumeBox(const ProbeVolume& v) {
  glm::dmat4 shift(1.0);
  for (int a = 0; a < 3; ++a) shift[a][a] = 2.0, shift[3][a] = -1.0;
  return glm::dmat4(v.world_from_cube) * shift;
}

// Marks probes within a tenth of their local spacing of an earlier kept probe as merged.
// Priority: markers, then probes that did not move, then relocated ones; ties by order.
void mergeNearDuplicates(float marker_tolerance, std::vector<PlacedProbe>* probes) {
  auto tolerance = [&](const PlacedProbe& p) {
    return p.spacing > 0 ? 0.1f * p.spacing : marker_tolerance;
  };
  float cell = marker_tolerance;
  for (const auto& p : *probes) cell = std::max(cell, tolerance(p));
  std::unordered_map<Key, std::vector<glm::vec3>, KeyHash> grid;
  auto key = [&](const glm::vec3& p, int dx, int dy, int dz) {
    return Key{int64_t(std::floor(p.x / cell)) + dx, int64_t(std::floor(p.y / cell)) + dy,
               int64_t(std::floor(p.z / cell)) + dz};
  };
  auto rank = [](const PlacedProbe& p) {
    return p.source == ProbeSource::kMarker ? 0 : p.status == ProbeStatus::kValid ? 1 : 2;
  };
  for (int pass = 0; pass < 3; ++pass)
    for (auto& p : *probes) {
      if (!p.kept() || rank(p) != pass) continue;
      const float r = tolerance(p);
      bool near = false;
      for (int dz = -1; dz <= 1 && !near; ++dz)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dx = -1; dx <= 1 && !near; ++dx) {
            auto it = grid.find(key(p.position, dx, dy, dz));
            if (it == grid.end()) continue;
            for (const auto& q : it->second)
              if (glm::length(q - p.position) < r) near = true;
          }
      if (near) p.status = ProbeStatus::kMerged;
      else grid[key(p.position, 0, 0, 0)].push_back(p.position);
    }
}

}  // namespace

namespace {

// Each component in [-1, 1), from a hash of the point's bits: the same for the same point,
// whatever the order probes come in.
glm::vec3 offAxisShift(const glm::vec3& point) {
  uint64_t h = 0x9E3779B97F4A7C15ull;
  for (int k = 0; k < 3; ++k) {
    uint32_t bits;
    std::memcpy(&bits, &point[k], 4);
    h = (h ^ bits) * 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
  }
  glm::vec3 u;
  for (int k = 0; k < 3; ++k) {
    h = h * 6364136223846793005ull + 1442695040888963407ull;
    u[k] = float(double(h >> 40) / double(1u << 24) * 2.0 - 1.0);
  }
  return u;
}

}  // namespace

void toGeneralPosition(const Bounds& space, std::vector<PlacedProbe>* probes) {
  for (PlacedProbe& p : *probes) {
    if (p.source == ProbeSource::kMarker || p.source == ProbeSource::kPositions || !(p.spacing > 0)) continue;
    // A probe on its lattice's outer layer stays in it (the hull's faces stay the layers'
    // planes, which HUL0's outer cells read from): it moves only within the layer, where four
    // points off a circle are enough.
    const Bounds box = p.box_step > 0 ? gridBox(space, p.box_step) : Bounds{};
    glm::vec3 offset = offAxisShift(p.candidate);
    for (int k = 0; k < 3; ++k)
      if (!box.empty && (p.position[k] == box.min[k] || p.position[k] == box.max[k])) offset[k] = 0.0f;
    p.candidate += kGeneralPosition * p.spacing * offset;
    p.position = p.candidate;
  }
}

void placeBesideThinWalls(const RayTracer& tracer, std::vector<PlacedProbe>* probes) {
  static const glm::vec3 kAxes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<PlacedProbe> added;
  for (size_t i = 0; i < probes->size(); ++i) {
    const PlacedProbe& p = (*probes)[i];
    if (!p.kept() || (p.source != ProbeSource::kGrid && p.source != ProbeSource::kVolume) || !(p.spacing > 0))
      continue;
    const float s = p.spacing, offset = kWallOffset * s;
    for (const glm::vec3& dir : kAxes) {
      Hit front, back;
      if (!tracer.intersect(p.position, dir, 0.0f, s, &front) || glm::dot(front.normal, dir) >= 0.0f) continue;
      if (front.t < 2.0f * offset) continue;  // the probe is at the face already
      const glm::vec3 at = p.position + front.t * dir;
      if (!tracer.intersect(at + 1e-4f * s * dir, dir, 0.0f, s, &back) || glm::dot(back.normal, dir) <= 0.0f)
        continue;  // not a wall with a back within the spacing
      PlacedProbe w = p;
      w.candidate = w.position = p.position + (front.t - offset) * dir;
      // Off the layer's plane (along the axis only: across it the probe is its parent's, which
      // validity accepted), by less than the offset.
      w.candidate = w.position += kGeneralPosition * s * glm::dot(offAxisShift(w.position), dir) * dir;
      w.source = ProbeSource::kWall;
      w.status = ProbeStatus::kValid;
      w.box_step = 0;
      added.push_back(w);
    }
  }
  probes->insert(probes->end(), added.begin(), added.end());
}

Status placeProbes(const Scene& scene, const RayTracer& tracer, const PlacementSettings& settings,
                   const std::vector<glm::vec3>& positions, Placement* out) {
  *out = Placement{};
  PlacementMode mode = settings.mode;
  if (mode == PlacementMode::kAuto)
    mode = !positions.empty() ? PlacementMode::kPositions
           : !scene.markers.empty() || !scene.volumes.empty() ? PlacementMode::kVolumes
                                                              : PlacementMode::kGrid;
  out->mode = mode;
  auto& probes = out->probes;
  const float spacing = defaultSpacing(scene.bounds, settings.grid);
  out->spacing = spacing;
  switch (mode) {
    case PlacementMode::kPositions:
      if (positions.empty())
        return {ErrorCode::kUsage, "placement 'positions' needs a positions file"};
      if (positions.size() > settings.grid.max_probes)
        return {ErrorCode::kUsage, std::to_string(positions.size()) +
                                       " given positions exceed the probe limit of " +
                                       std::to_string(settings.grid.max_probes)};
      for (size_t i = 0; i < positions.size(); ++i) {
        PlacedProbe p;
        p.candidate = p.position = positions[i];
        p.source = ProbeSource::kPositions;
        p.origin = uint32_t(i);
        probes.push_back(p);
      }
      out->spacing = 0;
      return Status::ok();  // exactly as given: no validity, no merging
    case PlacementMode::kGrid:
      if (settings.adaptive_levels > 0) {
        if (scene.bounds.empty)
          return {ErrorCode::kBadInput, "the scene has no geometry to place a grid over; give "
                                        "explicit probe positions"};
        const Bounds faces = gridBox(scene.space(), spacing);
        const std::vector<glm::vec3> bright =
            settings.feature_levels > 0 ? sunlitPatches(scene, tracer, 0.5 * double(spacing))
                                        : std::vector<glm::vec3>{};
        PB_RETURN_IF_ERROR(placeAdaptive(scene, boundsBox(scene.space(), spacing), spacing,
                                         settings.adaptive_levels, settings.grid.max_probes,
                                         ProbeSource::kGrid, 0, &probes, &faces,
                                         settings.feature_levels, &bright));
      } else {
        std::vector<glm::vec3> grid;
        float used = 0;
        // Over the space objects may go, at the spacing the triangles' bounds give.
        GridSettings grid_settings = settings.grid;
        grid_settings.spacing = spacing;
        PB_RETURN_IF_ERROR(placeGrid(scene.space(), grid_settings, &grid, &used));
        out->spacing = used;
        for (const auto& g : grid) {
          PlacedProbe p;
          p.candidate = p.position = g;
          p.spacing = p.box_step = used;
          probes.push_back(p);
        }
      }
      if (settings.around_lights) placeAroundLights(scene, tracer, scene.space(), spacing, &probes);
      if (probes.size() > settings.grid.max_probes)
        return {ErrorCode::kUsage, "the grid and the probes around lights would exceed " +
                                       std::to_string(settings.grid.max_probes) +
                                       " probes; raise the spacing or the probe limit"};
      break;
    case PlacementMode::kMarkers:
    case PlacementMode::kVolumes:
      // "volumes" places the authored volumes' grids and the markers (what an artist who
      // authored either expects); "markers" the markers alone.
      if (mode == PlacementMode::kMarkers && scene.markers.empty())
        return {ErrorCode::kUsage, "placement 'markers': the scene has no probe markers "
                                   "(node extras probebake.probe)"};
      if (mode == PlacementMode::kVolumes && scene.volumes.empty() && scene.markers.empty())
        return {ErrorCode::kUsage, "placement 'volumes': the scene has no probe volumes or "
                                   "markers (node extras probebake.volume / probebake.probe)"};
      for (size_t i = 0; i < scene.markers.size(); ++i) {
        PlacedProbe p;
        p.candidate = p.position = scene.markers[i];
        p.source = ProbeSource::kMarker;
        p.origin = scene.marker_nodes[i];
        probes.push_back(p);
      }
      if (mode == PlacementMode::kVolumes)
        for (size_t v = 0; v < scene.volumes.size(); ++v) {
          const ProbeVolume& vol = scene.volumes[v];
          const float s = vol.spacing > 0 ? vol.spacing : spacing;
          // Adaptive inside a volume too, unless it is flat (a zero scale cannot be inverted).
          if (settings.adaptive_levels > 0 && settings.adaptive_volumes &&
              std::abs(glm::determinant(glm::mat3(vol.world_from_cube))) > 0)
            PB_RETURN_IF_ERROR(placeAdaptive(scene, volumeBox(vol), s, settings.adaptive_levels,
                                             settings.grid.max_probes, ProbeSource::kVolume,
                                             uint32_t(v), &probes));
          else
            PB_RETURN_IF_ERROR(placeVolume(vol, s, settings.grid.max_probes, uint32_t(v), &probes));
        }
      if (probes.size() > settings.grid.max_probes)
        return {ErrorCode::kUsage, "the authored volumes hold more than " +
                                       std::to_string(settings.grid.max_probes) + " probes"};
      break;
    case PlacementMode::kAuto: break;
  }
  // Before validity, which then judges (and relocates) the moved candidates.
  toGeneralPosition(scene.space(), &probes);
  if (settings.validity) {
    std::vector<glm::vec3> candidates;
    std::vector<float> spacings, box_steps;
    std::vector<size_t> index;
    for (size_t i = 0; i < probes.size(); ++i)
      if (probes[i].source != ProbeSource::kMarker) {
        candidates.push_back(probes[i].candidate);
        spacings.push_back(probes[i].spacing);
        box_steps.push_back(probes[i].box_step);
        index.push_back(i);
      }
    const auto v = validateCandidates(scene, tracer, candidates, spacings, settings.validity_settings,
                                      scene.space(), box_steps);
    for (size_t k = 0; k < v.size(); ++k) {
      PlacedProbe& p = probes[index[k]];
      p.status = v[k].status;
      p.position = v[k].position;
      p.backface_share = v[k].backface_share;
    }
  }
  if (settings.wall_probes) placeBesideThinWalls(tracer, &probes);
  // Markers stay where the artist put them, but one inside geometry will come out dark.
  for (auto& p : probes)
    if (p.source == ProbeSource::kMarker) {
      p.backface_share = backfaceShare(scene, tracer, p.position, settings.validity_settings.rays);
      if (p.backface_share >= settings.validity_settings.backface_threshold)
        out->warnings.push_back({"", "/nodes/" + std::to_string(p.origin),
                                 "probe marker lies inside geometry (" +
                                     std::to_string(int(std::lround(100 * p.backface_share))) +
                                     "% of its rays hit back faces); kept where authored",
                                 "W201"});
    }
  mergeNearDuplicates(1e-4f * scene.scale(), &probes);
  return Status::ok();
}

}  // namespace probebake
