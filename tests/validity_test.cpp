// Probe validity: candidates inside geometry are moved out (to the near side) or dropped.
#include <gtest/gtest.h>

#include <algorithm>

#include "gltf_import.h"
#include "placement.h"
#include "tetrahedralize.h"
#include "test_util.h"
#include "validity.h"

namespace probebake {
namespace {

void addBox(Scene* s, const glm::vec3& lo, const glm::vec3& hi, uint32_t material, bool inward) {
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

// Crossings of the box's triangles along +x from p: odd = inside.
bool insideByParity(const Scene& s, const RayTracer& tracer, const glm::vec3& p, size_t first,
                    size_t last) {
  int crossings = 0;
  float t_near = 0;
  Hit hit;
  for (int i = 0; i < 64 && tracer.intersect(p, {1, 0, 0}, t_near, INFINITY, &hit); ++i) {
    if (hit.triangle >= first && hit.triangle < last) ++crossings;
    t_near = hit.t * (1 + 1e-6f) + 1e-7f;
  }
  (void)s;
  return crossings % 2 == 1;
}

TEST(Validity, NoGridProbeEndsInsideASolidBox) {
  Scene s;
  s.materials.push_back({});
  addBox(&s, {-2, 0, -2}, {2, 3, 2}, 0, true);  // the room
  const size_t first = s.triangles.size();
  addBox(&s, {-0.7f, 0.0f, -0.6f}, {0.8f, 1.9f, 0.9f}, 0, false);  // a solid block
  const size_t last = s.triangles.size();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  for (uint32_t levels : {0u, 2u}) {  // uniform grid and geometry-adaptive octree
    PlacementSettings ps;
    ps.mode = PlacementMode::kGrid;
    ps.grid.spacing = 0.4f;
    ps.adaptive_levels = levels;
    ps.validity = false;
    Placement raw;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, &raw).isOk());
    size_t inside_before = 0;
    for (const auto& p : raw.probes) inside_before += insideByParity(s, *tracer, p.candidate, first, last);
    ASSERT_GT(inside_before, 2u) << levels;
    ps.validity = true;
    Placement placed;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, &placed).isOk());
    ASSERT_EQ(placed.probes.size(), raw.probes.size());
    for (const auto& p : placed.probes) {
      if (!p.kept()) continue;
      EXPECT_FALSE(insideByParity(s, *tracer, p.position, first, last))
          << p.position.x << " " << p.position.y << " " << p.position.z;
      EXPECT_LE(glm::length(p.position - p.candidate), 0.45f * p.spacing + 1e-5f);
    }
    EXPECT_GT(placed.count(ProbeStatus::kRelocated), 0u) << levels;
    // The block's core is deeper than 0.45 spacing.
    EXPECT_GT(placed.count(ProbeStatus::kInside), 0u) << levels;
  }
}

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
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &uniform).isOk());
  ps.adaptive_levels = 3;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &adaptive).isOk());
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
    if (p.spacing <= finest + 1e-4f) EXPECT_LE(nearest, 3.5f * p.spacing + 1e-4f) << p.position.y;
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
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &uniform).isOk());
  ps.adaptive_levels = 2;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &adaptive).isOk());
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
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &placed).isOk());
  size_t below_candidates = 0;
  for (const auto& p : placed.probes) {
    below_candidates += p.candidate.y < 0;
    if (p.kept()) EXPECT_GT(p.position.y, 0.0f) << p.candidate.y;
  }
  EXPECT_GT(below_candidates, 10u);
  EXPECT_GT(placed.keptPositions().size(), 10u);
}

TEST(Validity, MarkersStayWhereAuthoredButOneInsideGeometryIsReported) {
  Scene s;
  s.materials.push_back({});
  addBox(&s, {-2, 0, -2}, {2, 3, 2}, 0, true);
  addBox(&s, {-0.5f, 0.0f, -0.5f}, {0.5f, 1.0f, 0.5f}, 0, false);
  s.markers = {{0.0f, 0.5f, 0.0f}, {1.5f, 1.5f, 1.5f}};  // inside the block; in free air
  s.marker_nodes = {4, 5};
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  PlacementSettings ps;
  ps.mode = PlacementMode::kMarkers;
  Placement placed;
  ASSERT_TRUE(placeProbes(s, *tracer, ps, &placed).isOk());
  ASSERT_EQ(placed.keptPositions().size(), 2u);
  EXPECT_EQ(placed.keptPositions()[0], glm::vec3(0.0f, 0.5f, 0.0f));  // not moved
  ASSERT_EQ(placed.warnings.size(), 1u);
  EXPECT_EQ(placed.warnings[0].pointer, "/nodes/4") << placed.warnings[0].text();
}

TEST(Validity, ProbeInsideAThinWallMovesToItsNearSideNeverThrough) {
  Scene s;
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(importGltf(testing::sourcePath("scenes/two_rooms.gltf"), {}, quiet, &s).isOk());
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  // The wall spans x in [-0.01, 0.01].
  const auto placed = validateCandidates(
      s, *tracer, {{0.004f, 1.0f, 0.1f}, {-0.006f, 0.7f, -0.2f}}, {0.5f, 0.5f}, {});
  ASSERT_EQ(placed.size(), 2u);
  EXPECT_TRUE(placed[0].status == ProbeStatus::kRelocated && placed[1].status == ProbeStatus::kRelocated);
  EXPECT_GT(placed[0].position.x, 0.01f);  // nearer the +x face: the dark room's side
  EXPECT_LT(placed[0].position.x, 0.01f + 0.45f * 0.5f);
  EXPECT_LT(placed[1].position.x, -0.01f);
  EXPECT_GT(placed[1].position.x, -0.01f - 0.45f * 0.5f);
  EXPECT_LT(backfaceShare(s, *tracer, placed[0].position, 64), 0.25f);
}

TEST(Validity, OneFloorHighSceneGivesASetTheInterpolationAccepts) {
  Scene s;
  s.materials.push_back({});
  s.addTriangle({-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, 0);
  s.addTriangle({-5, 0, -5}, {5, 0, 5}, {5, 0, -5}, 0);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  for (uint32_t levels : {0u, 2u}) {
    PlacementSettings ps;
    ps.grid.spacing = 1.0f;
    ps.adaptive_levels = levels;
    Placement placed;
    ASSERT_TRUE(placeProbes(s, *tracer, ps, &placed).isOk());
    Cells cells;
    CellReport report;
    ASSERT_TRUE(buildCells(placed.keptPositions(), &cells, &report).isOk()) << levels;
    EXPECT_GE(cells.dimension, 2u);
  }
}

}  // namespace
}  // namespace probebake
