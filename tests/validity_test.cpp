// Probe validity: candidates inside geometry are moved out (to the near side) or dropped.
#include <gtest/gtest.h>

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
  std::vector<glm::vec3> grid;
  float spacing = 0;
  ASSERT_TRUE(placeGrid(s.bounds, {0.4f, 100000}, &grid, &spacing).isOk());
  size_t inside_before = 0;
  for (const auto& p : grid) inside_before += insideByParity(s, *tracer, p, first, last);
  ASSERT_GT(inside_before, 10u);
  const PlacedProbes placed = validateAndRelocate(s, *tracer, grid, spacing, {});
  for (const auto& p : placed.positions)
    EXPECT_FALSE(insideByParity(s, *tracer, p, first, last)) << p.x << " " << p.y << " " << p.z;
  EXPECT_EQ(placed.positions.size() + placed.dropped.size(), grid.size());
  size_t moved = 0;
  for (size_t i = 0; i < placed.positions.size(); ++i) {
    moved += placed.relocated[i];
    EXPECT_LE(glm::length(placed.offsets[i]), 0.45f * spacing + 1e-5f);
  }
  EXPECT_GT(moved, 0u);
  EXPECT_GT(placed.dropped.size(), 0u);  // the block's core is deeper than 0.45 spacing
}

TEST(Validity, ProbeInsideAThinWallMovesToItsNearSideNeverThrough) {
  Scene s;
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(importGltf(testing::sourcePath("scenes/two_rooms.gltf"), {}, quiet, &s).isOk());
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  // The wall spans x in [-0.01, 0.01].
  const PlacedProbes placed =
      validateAndRelocate(s, *tracer, {{0.004f, 1.0f, 0.1f}, {-0.006f, 0.7f, -0.2f}}, 0.5f, {});
  ASSERT_EQ(placed.positions.size(), 2u);
  EXPECT_TRUE(placed.relocated[0] && placed.relocated[1]);
  EXPECT_GT(placed.positions[0].x, 0.01f);  // nearer the +x face: the dark room's side
  EXPECT_LT(placed.positions[0].x, 0.01f + 0.45f * 0.5f);
  EXPECT_LT(placed.positions[1].x, -0.01f);
  EXPECT_GT(placed.positions[1].x, -0.01f - 0.45f * 0.5f);
  EXPECT_LT(backfaceShare(s, *tracer, placed.positions[0], 64), 0.25f);
}

TEST(Validity, OneFloorHighSceneGivesASetTheInterpolationAccepts) {
  Scene s;
  s.materials.push_back({});
  s.addTriangle({-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, 0);
  s.addTriangle({-5, 0, -5}, {5, 0, 5}, {5, 0, -5}, 0);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  std::vector<glm::vec3> grid;
  float spacing = 0;
  ASSERT_TRUE(placeGrid(s.bounds, {1.0f, 100000}, &grid, &spacing).isOk());
  const PlacedProbes placed = validateAndRelocate(s, *tracer, grid, spacing, {});
  Cells cells;
  CellReport report;
  ASSERT_TRUE(buildCells(placed.positions, &cells, &report).isOk());
  EXPECT_GE(cells.dimension, 2u);
}

}  // namespace
}  // namespace probebake
