// SPDX-License-Identifier: AGPL-3.0-or-later
// Placement (lib/placement/placement.h): the geometry-adaptive octree, authored volumes, no
// probe left under a ground, and a hull whose faces are the grid's outer layers.
#include <gtest/gtest.h>

#include <algorithm>

#include "cells/tetrahedralize.h"
#include "import/gltf_import.h"
#include "placement/evaluation.h"
#include "placement/placement.h"
#include "probebake/interpolation.h"
#include "placement/probe_set.h"
#include "scene_builder.h"
#include "test_util.h"

namespace probebake {
namespace {

using testing::addBox;

TEST(Placement, AdaptiveOctreeIsFineNearSurfacesAndCoarseInEmptySpace) {
  // A 16 m open box (floor only) with a 1 m block in the middle: at the same finest spacing
  // the octree needs far fewer probes than the uniform grid, its fine probes sit near the
  // surfaces and the probes far from both are coarse.
  Scene s;
  s.materials.push_back({});
  s.addTriangle({-8, 0, -8}, {-8, 0, 8}, {8, 0, 8}, 0);
  s.addTriangle({-8, 0, -8}, {8, 0, 8}, {8, 0, -8}, 0);
  addBox(&s, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, 0, false);
  s.addTriangle({-8, 16, -8}, {8, 16, 8}, {-8, 16, 8}, 0);  // a ceiling far above
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kGrid;
  ps.grid.spacing = 0.5f;
  ps.validity = false;
  Placement uniform, adaptive;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &uniform).isOk());
  ps.adaptive_levels = 3;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &adaptive).isOk());
  EXPECT_LT(adaptive.probes.size() * 4, uniform.probes.size())
      << adaptive.probes.size() << " vs " << uniform.probes.size();
  float finest = 1e9f, coarsest = 0;
  for (const auto& p : adaptive.probes) {
    finest = std::min(finest, p.spacing);
    coarsest = std::max(coarsest, p.spacing);
    const float to_floor = p.position.y, to_ceiling = 16 - p.position.y;
    const float to_block = glm::length(glm::max(glm::abs(p.position - glm::vec3(0, 0.5f, 0)) -
                                                    glm::vec3(0.5f), glm::vec3(0.0f)));
    const float nearest = std::min({to_floor, to_ceiling, to_block});
    // Fine cells exist only near geometry: marked cells reach up to 2 cells past a triangle's
    // box, their unmarked siblings one more, and a centre is half a cell in: 3.5 cells.
    // Plus the move off the lattice (kGeneralPosition of the spacing along each axis).
    if (p.spacing <= finest + 1e-4f)
      EXPECT_LE(nearest, (3.5f + 1.8f * kGeneralPosition) * p.spacing + 1e-4f) << p.position.y;
  }
  EXPECT_LE(finest, 0.5f);
  EXPECT_GE(coarsest, 4 * finest);
}

TEST(Placement, AdaptiveVolumeStaysInsideItsRotatedCubeAndRefinesOnlyNearGeometry) {
  Scene s;
  s.materials.push_back({});
  addBox(&s, {-0.3f, 0.0f, -0.3f}, {0.3f, 0.6f, 0.3f}, 0, false);  // inside the volume
  addBox(&s, {20.0f, 0.0f, 0.0f}, {21.0f, 1.0f, 1.0f}, 0, false);  // far outside it
  ProbeVolume v;  // a 4 x 2 x 4 m box rotated 45 degrees about +Y, centred at y = 1
  const float c = 0.70710678f;
  v.world_from_cube = glm::mat4(glm::vec4(2 * c, 0, -2 * c, 0), glm::vec4(0, 1, 0, 0),
                                glm::vec4(2 * c, 0, 2 * c, 0), glm::vec4(0, 1, 0, 1));
  v.spacing = 0.25f;
  s.volumes.push_back(v);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kVolumes;
  ps.validity = false;
  Placement uniform, adaptive;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &uniform).isOk());
  ps.adaptive_levels = 2;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &adaptive).isOk());
  EXPECT_LT(adaptive.probes.size() * 2, uniform.probes.size());
  const glm::mat4 inv = glm::inverse(v.world_from_cube);
  size_t fine = 0;
  for (const auto& p : adaptive.probes) {
    const glm::vec3 local = glm::vec3(inv * glm::vec4(p.position, 1.0f));
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(local[k]), 1.0f + 1e-5f);
    EXPECT_EQ(p.source, ProbeSource::kVolume);
    if (p.spacing <= 0.25f + 1e-5f) {
      ++fine;
      EXPECT_LT(glm::length(p.position - glm::vec3(0, 0.3f, 0)), 1.6f);  // near the block
    }
  }
  EXPECT_GT(fine, 8u);
}

TEST(Placement, NoProbeStaysBelowAGround) {
  // A single-sided ground at y = 0 and a pillar reaching 2 m below it: the bounds extend
  // under the ground, but probes there see its back and are moved above it or dropped.
  Scene s;
  s.materials.push_back({});
  s.addTriangle({-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, 0);
  s.addTriangle({-3, 0, -3}, {3, 0, 3}, {3, 0, -3}, 0);
  addBox(&s, {-0.2f, -2.0f, -0.2f}, {0.2f, 2.0f, 0.2f}, 0, false);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kGrid;
  ps.grid.spacing = 0.5f;
  Placement placed;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &placed).isOk());
  size_t below_candidates = 0;
  for (const auto& p : placed.probes) {
    below_candidates += p.candidate.y < 0;
    if (p.kept()) EXPECT_GT(p.position.y, 0.0f) << p.candidate.y;
  }
  EXPECT_GT(below_candidates, 10u);
  EXPECT_GT(keptProbes(placed).positions.size(), 10u);
}

// An 8 m floor under a sky with a block turned 20 degrees standing on it (relocation moves the
// grid probes inside it out, some a little downwards): every kept probe stays inside the
// grid's box, the box's bottom face holds probes over the whole floor, and a point between
// the bottom layer and the floor is extrapolated from the probes right above it. Before,
// one relocated probe 1 mm under the bottom layer made the hull's bottom a fan of slivers
// from it to the far corners, and a point 5 cm over a sunlit floor read probes 3 m away
// (33% too dark); the octree's cell centres, half a cell in for a fine leaf and more for a
// coarse one, did the same.
TEST(Placement, TheHullsFacesAreTheGridsOuterLayersSoAPointOutsideReadsTheProbesNextToIt) {
  Scene s;
  s.materials.push_back({});
  s.addTriangle({-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, 0);
  s.addTriangle({-4, 0, -4}, {4, 0, 4}, {4, 0, -4}, 0);
  const size_t first = s.triangles.size();
  addBox(&s, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.6f, 0.5f}, 0, false);
  const float c = std::cos(0.349f), sn = std::sin(0.349f);
  std::vector<bool> moved(s.vertices.size(), false);
  for (size_t t = first; t < s.triangles.size(); ++t)
    for (uint32_t v : {s.triangles[t].x, s.triangles[t].y, s.triangles[t].z}) {
      if (moved[v]) continue;
      moved[v] = true;
      glm::vec3& q = s.vertices[v];
      q = {c * q.x + sn * q.z, q.y, -sn * q.x + c * q.z};
    }
  s.sky = glm::vec3(0.3f);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  for (uint32_t levels : {0u, 1u}) {
    SCOPED_TRACE(levels);
    PlacementSettings ps;
    ps.mode = PlacementMode::kGrid;
    ps.grid.divisions = 16;
    ps.adaptive_levels = levels;
    Placement placed;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &placed).isOk());
    EXPECT_GT(placed.count(ProbeStatus::kRelocated), 0u);
    const Bounds box = gridBox(s.space(), placed.spacing);
    const ProbeSet probes = keptProbes(placed);
    size_t bottom = 0;
    for (const glm::vec3& p : probes.positions) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(p[a], box.min[a]) << a;
        EXPECT_LE(p[a], box.max[a]) << a;
      }
      bottom += p.y == box.min.y;
    }
    EXPECT_GT(bottom, 64u);
    ProbeFile file;
    ASSERT_TRUE(interpolatableFile(probes.positions, std::vector<ShRgb>(probes.size()), nullptr, &file).isOk());
    const ProbeInterpolator interp(file);
    for (const glm::vec3 at : {glm::vec3(1.5f, 0.05f, -1.5f), glm::vec3(-2.0f, 0.03f, 2.5f),
                               glm::vec3(0.9f, 0.05f, 0.9f)}) {
      const CellWeights w = interp.locate({at.x, at.y, at.z});
      EXPECT_FALSE(w.inside);
      for (uint32_t k = 0; k < w.count; ++k) {
        if (!(w.weights[k] > 0)) continue;
        const auto& q = file.positions[w.probes[k]];
        EXPECT_LT(std::hypot(q[0] - at.x, q[2] - at.z), 1.5f * placed.spacing)
            << "probe " << w.probes[k] << " weight " << w.weights[k];
      }
    }
  }
}

// Feature levels: past the octree's levels, cells split again where two planes meet, while
// they are larger than an eighth of the smallest object there. A 1.5 m block on a 20 m floor
// gets probes at half the finest spacing around it; the open floor, a plane alone, does not;
// nor does a block too big for that spacing to matter to it.
TEST(Placement, UnderTheSkyTheSpaceReachesTheHeadroomAboveTheGroundAndAClosedRoomDoesNot) {
  // A 1 m chair-sized block on a 3 x 3 m ground under a sky: the space (and the probes' hull)
  // reaches 2 m up, so a point 1 m above the block is between probes. The same block in a
  // closed room without sky keeps the room's own bounds.
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.5f)));
  s.addTriangle({-1.5f, 0, -1.5f}, {1.5f, 0, 1.5f}, {1.5f, 0, -1.5f}, 0);
  s.addTriangle({-1.5f, 0, -1.5f}, {-1.5f, 0, 1.5f}, {1.5f, 0, 1.5f}, 0);
  addBox(&s, {-0.25f, 0.0f, -0.25f}, {0.25f, 1.0f, 0.25f}, 0, false);
  s.sky = glm::vec3(1.0f);
  EXPECT_NEAR(s.space().max.y, 2.0f, 1e-6f);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kGrid;
  ps.grid.divisions = 8;
  Placement placed;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &placed).isOk());
  // The hull of the kept probes holds a point 1.9 m up, above the block.
  const ProbeSet probes = keptProbes(placed);
  ProbeFile file;
  ASSERT_TRUE(interpolatableFile(probes.positions, std::vector<ShRgb>(probes.size()), nullptr, &file).isOk());
  EXPECT_TRUE(ProbeInterpolator(file).locate({0.0f, 1.9f, 0.0f}).inside);
  s.headroom = 0.5f;  // less than the geometry's own top: the margin alone
  EXPECT_NEAR(s.space().max.y, 1.0f + 0.25f, 1e-6f);
  Scene room;
  room.materials.push_back(Material::lambert(glm::vec3(0.5f)));
  addBox(&room, {-1.5f, 0.0f, -1.5f}, {1.5f, 1.2f, 1.5f}, 0, true);
  EXPECT_NEAR(room.space().max.y, 1.2f, 1e-6f);
}

TEST(Placement, FeatureLevelsRefineAroundASmallObjectButNotTheFloorOrALargeObject) {
  for (float size : {1.5f, 12.0f}) {
    SCOPED_TRACE(size);
    Scene s;
    s.materials.push_back({});
    s.beginObject();
    s.addTriangle({-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, 0);
    s.addTriangle({-10, 0, -10}, {10, 0, 10}, {10, 0, -10}, 0);
    s.beginObject();
    addBox(&s, {2.0f, 0.0f, 2.0f}, {2.0f + size, size, 2.0f + size}, 0, false);
    s.sky = glm::vec3(1.0f);
    std::unique_ptr<RayTracer> tracer;
    ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
    PlacementSettings ps;
    ps.mode = PlacementMode::kGrid;
    ps.grid.divisions = 24;
    ps.adaptive_levels = 1;
    Placement without, with;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &without).isOk());
    ps.feature_levels = 1;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &with).isOk());
    const float finest = without.spacing;
    size_t finer = 0, finer_far = 0;
    for (const PlacedProbe& p : with.probes) {
      if (!(p.spacing < 0.75f * finest)) continue;
      ++finer;
      // Within two finest cells of the block's bounds.
      const glm::vec3 lo(2.0f), hi(2.0f + size);
      const glm::vec3 d = glm::max(glm::vec3(0.0f), glm::max(lo - p.position, p.position - hi));
      if (std::max(d.x, d.z) > 2.0f * finest) ++finer_far;
    }
    if (size < 2) {
      EXPECT_GT(finer, 50u);
      EXPECT_GT(with.probes.size(), without.probes.size());
    } else {
      EXPECT_EQ(finer, 0u);
      EXPECT_EQ(with.probes.size(), without.probes.size());
    }
    EXPECT_EQ(finer_far, 0u);
  }
}

TEST(Placement, FeatureLevelsRefineBesideASunlitPatchInAShadedRoomButNotUnderAnOpenSun) {
  // A closed 4 x 2 x 4 m room with a window in its +z wall and a sun through it: a floor patch
  // lit in a room left in shade is refined beside as an emitter is. The same room without its
  // ceiling and walls (a ground under the sun, lit all over) is not.
  for (bool open : {false, true}) {
    SCOPED_TRACE(open);
    Scene s;
    s.materials.push_back(Material::lambert(glm::vec3(0.5f)));
    const glm::vec3 centre(0.0f, 1.0f, 0.0f);
    auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {  // facing the centre
      if (glm::dot(glm::cross(b - a, c - a), centre - a) < 0) std::swap(b, d);
      s.addTriangle(a, b, c, 0);
      s.addTriangle(a, c, d, 0);
    };
    quad({-2, 0, -2}, {2, 0, -2}, {2, 0, 2}, {-2, 0, 2});  // floor
    if (!open) {
      quad({-2, 2, -2}, {2, 2, -2}, {2, 2, 2}, {-2, 2, 2});
      quad({-2, 0, -2}, {-2, 2, -2}, {-2, 2, 2}, {-2, 0, 2});
      quad({2, 0, -2}, {2, 2, -2}, {2, 2, 2}, {2, 0, 2});
      quad({-2, 0, -2}, {2, 0, -2}, {2, 2, -2}, {-2, 2, -2});
      // The +z wall around a window x in [-0.5, 0.5], y in [0.8, 1.6].
      quad({-2, 0, 2}, {2, 0, 2}, {2, 0.8f, 2}, {-2, 0.8f, 2});
      quad({-2, 1.6f, 2}, {2, 1.6f, 2}, {2, 2, 2}, {-2, 2, 2});
      quad({-2, 0.8f, 2}, {-0.5f, 0.8f, 2}, {-0.5f, 1.6f, 2}, {-2, 1.6f, 2});
      quad({0.5f, 0.8f, 2}, {2, 0.8f, 2}, {2, 1.6f, 2}, {0.5f, 1.6f, 2});
    }
    s.sky = glm::vec3(1.0f);  // lit from outside either way: the same space with the sun or not
    std::unique_ptr<RayTracer> tracer;
    ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
    PlacementSettings ps;
    ps.mode = PlacementMode::kGrid;
    ps.grid.divisions = 16;
    ps.adaptive_levels = 1;
    ps.feature_levels = 1;
    Placement shaded, sunlit;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &shaded).isOk());
    PunctualLight sun;
    sun.type = PunctualLight::Type::kDirectional;
    sun.direction = glm::normalize(glm::vec3(0.0f, -0.5f, -1.0f));  // the floor patch z in [-1.2, 0.4]
    sun.intensity = glm::vec3(10.0f);
    s.lights.push_back(sun);
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &sunlit).isOk());
    auto beside = [](const Placement& p) {
      size_t n = 0;
      for (const PlacedProbe& q : p.probes)
        n += q.position.y < 0.4f && std::abs(q.position.x) < 0.7f && q.position.z > -1.4f && q.position.z < 0.6f;
      return n;
    };
    if (open) {
      EXPECT_EQ(sunlit.probes.size(), shaded.probes.size());
    } else {
      EXPECT_GT(beside(sunlit), beside(shaded) + 20);
      // Only beside the patch: the rest of the room as without the sun.
      EXPECT_LT(sunlit.probes.size() - shaded.probes.size(), 2 * (beside(sunlit) - beside(shaded)));
    }
  }
}

TEST(Placement, FeatureLevelsRefineBesideALightButNotBesideGlowingWalls) {
  // A closed 8 x 4 x 8 m room with a 1 m emissive quad under its ceiling: the feature level
  // halves the spacing beside the quad (its light changes on the scale of the distance to it)
  // and nowhere else. Made all emissive (every wall glowing, as in a furnace), nothing is
  // refined: such light is even.
  for (bool all_glow : {false, true}) {
    SCOPED_TRACE(all_glow);
    Scene s;
    s.materials.push_back({});
    s.materials.push_back({});
    s.materials[1].emission = glm::vec3(5.0f);
    if (all_glow) s.materials[0].emission = glm::vec3(1.0f);
    const uint32_t quad = all_glow ? 0 : 1;  // all aglow: the quad is one more glowing wall
    addBox(&s, {-4.0f, 0.0f, -4.0f}, {4.0f, 4.0f, 4.0f}, 0, true);
    s.addTriangle({-0.5f, 3.99f, -0.5f}, {0.5f, 3.99f, 0.5f}, {-0.5f, 3.99f, 0.5f}, quad);
    s.addTriangle({-0.5f, 3.99f, -0.5f}, {0.5f, 3.99f, -0.5f}, {0.5f, 3.99f, 0.5f}, quad);
    std::unique_ptr<RayTracer> tracer;
    ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
    PlacementSettings ps;
    ps.mode = PlacementMode::kGrid;
    ps.grid.divisions = 16;
    ps.adaptive_levels = 1;
    ps.feature_levels = 1;
    Placement placed;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, {}, &placed).isOk());
    const float finest = 8.0f / 16;
    size_t beside = 0, elsewhere = 0;
    for (const PlacedProbe& p : placed.probes) {
      if (!(p.spacing < 0.75f * finest)) continue;
      // Room corners and edges refine too (planes meet there): count those apart.
      const glm::vec3 a = glm::abs(p.position);
      const int at_walls = (a.x > 4 - 2 * finest) + (a.z > 4 - 2 * finest) +
                           (p.position.y < 2 * finest || p.position.y > 4 - 2 * finest);
      if (at_walls >= 2) continue;
      const glm::vec3 d = glm::max(glm::vec3(0.0f), glm::abs(p.position - glm::vec3(0, 3.99f, 0)) -
                                                        glm::vec3(0.5f, 0.0f, 0.5f));
      // Marked cells reach two fine cells past a triangle's box grown by one, their unmarked
      // siblings a coarse cell more.
      ++(glm::length(d) < 4 * finest ? beside : elsewhere);
    }
    if (all_glow) {
      EXPECT_EQ(beside, 0u);
    } else {
      EXPECT_GT(beside, 20u);
    }
    EXPECT_EQ(elsewhere, 0u);
  }
}

// The smallest, over every cell, of how far the nearest other probe around it (a vertex of a
// cell sharing one of its vertices) lies outside its circumsphere: its power |q - o|^2 - r^2
// over the cell's longest edge squared. Above 0 the tetrahedralization is Delaunay; well above
// rounding, the only one there is, so any Delaunay of the positions (an engine's) gives these
// cells.
double delaunayMargin(const std::vector<glm::vec3>& positions, const Cells& cells) {
  std::vector<std::vector<uint32_t>> around(positions.size());
  for (uint32_t c = 0; c < cells.vertices.size(); ++c)
    for (int k = 0; k < 4; ++k) around[cells.vertices[c][size_t(k)]].push_back(c);
  double margin = INFINITY;
  for (const auto& cell : cells.vertices) {
    glm::dvec3 v[4];
    for (int k = 0; k < 4; ++k) v[k] = glm::dvec3(positions[cell[size_t(k)]]);
    // Circumcentre o: 2 (v_k - v_0) . o = |v_k|^2 - |v_0|^2, relative to v_0.
    const glm::dvec3 a = v[1] - v[0], b = v[2] - v[0], c = v[3] - v[0];
    const double det = 2 * glm::dot(a, glm::cross(b, c));
    const glm::dvec3 o = (glm::dot(a, a) * glm::cross(b, c) + glm::dot(b, b) * glm::cross(c, a) +
                          glm::dot(c, c) * glm::cross(a, b)) / det;
    const double r2 = glm::dot(o, o);
    double edge2 = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) edge2 = std::max(edge2, glm::dot(v[i] - v[j], v[i] - v[j]));
    for (int k = 0; k < 4; ++k)
      for (uint32_t other : around[cell[size_t(k)]])
        for (int j = 0; j < 4; ++j) {
          const uint32_t q = cells.vertices[other][size_t(j)];
          if (std::find(cell.begin(), cell.end(), q) != cell.end()) continue;
          const glm::dvec3 d = glm::dvec3(positions[q]) - v[0] - o;
          margin = std::min(margin, (glm::dot(d, d) - r2) / edge2);
        }
  }
  return margin;
}

TEST(Placement, LatticeProbesAreMovedToGeneralPositionSoTheirDelaunayIsUnique) {
  // A plain lattice: eight corners of every cube on one sphere (margin 0: many Delaunays).
  Bounds box;
  box.extend({0, 0, 0});
  box.extend({2, 1, 1.5f});
  GridSettings g;
  g.spacing = 0.25f;
  std::vector<glm::vec3> lattice;
  float used = 0;
  ASSERT_TRUE(placeGrid(box, g, &lattice, &used).isOk());
  Cells cells;
  CellReport report;
  ASSERT_TRUE(buildCells(lattice, &cells, &report).isOk());
  EXPECT_LT(delaunayMargin(lattice, cells), 1e-9);
  // Moved off it (as placement moves grid probes), the cells' spheres are empty with room.
  std::vector<PlacedProbe> placed;
  for (const glm::vec3& q : lattice) {
    PlacedProbe p;
    p.candidate = p.position = q;
    p.spacing = p.box_step = used;
    placed.push_back(p);
  }
  toGeneralPosition(box, &placed);
  std::vector<glm::vec3> moved;
  size_t on_layer = 0, in_lattice_layer = 0;
  float bottom = INFINITY;
  for (const glm::vec3& q : lattice) bottom = std::min(bottom, q.y);
  for (const glm::vec3& q : lattice) in_lattice_layer += q.y == bottom;
  for (size_t i = 0; i < placed.size(); ++i) {
    moved.push_back(placed[i].position);
    EXPECT_LE(glm::length(placed[i].position - lattice[i]), 1.8f * kGeneralPosition * used);
    on_layer += placed[i].position.y == bottom;  // the outer layers stay planar
  }
  EXPECT_EQ(on_layer, in_lattice_layer);
  EXPECT_GT(on_layer, 20u);
  ASSERT_TRUE(buildCells(moved, &cells, &report).isOk());
  EXPECT_GT(delaunayMargin(moved, cells), 1e-6);
  // And so does a default placement of the bundled Cornell box (octree levels, relocated
  // probes, probes around the light).
  Scene scene;
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(importGltf(testing::sourcePath("scenes/cornell_box.gltf"), {}, quiet, &scene).isOk());
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(scene, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kGrid;
  ps.adaptive_levels = 1;
  ps.feature_levels = 1;
  Placement placement;
  ASSERT_TRUE(placeProbes(scene, *tracer, ps, {}, &placement).isOk());
  const ProbeSet probes = keptProbes(placement);
  ASSERT_TRUE(buildCells(probes.positions, &cells, &report).isOk());
  EXPECT_GT(delaunayMargin(probes.positions, cells), 1e-6) << probes.size() << " probes";
}

}  // namespace
}  // namespace probebake
