// SPDX-License-Identifier: AGPL-3.0-or-later
// Probe priority (lib/priority.h): pruning keeps what its neighbours cannot predict, and
// refinement lowers the interpolation error at held-out checkpoints.
#include <gtest/gtest.h>

#include "cells/tetrahedralize.h"
#include "core/sampling.h"
#include "import/gltf_import.h"
#include "placement/evaluation.h"
#include "placement/priority.h"
#include "probebake/interpolation.h"
#include "probebake/irradiance_difference.h"
#include "test_util.h"

namespace probebake {
namespace {

struct Room {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  Room() {
    Reporter quiet(Reporter::Mode::kQuiet);
    EXPECT_TRUE(importGltf(testing::sourcePath("scenes/point_light_room.gltf"), {}, quiet, &scene).isOk());
    EXPECT_TRUE(RayTracer::build(scene, &tracer).isOk());
  }
};

BakeSettings quick() {
  BakeSettings b;
  b.target_error = 0;
  b.samples = 128;
  return b;
}

ProbeSet bakeGrid(const Room& r, int n, float lo, float hi, float ylo, float yhi) {
  std::vector<glm::vec3> p;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const float f = 1.0f / float(n - 1);
        p.push_back({lo + (hi - lo) * f * float(i), ylo + (yhi - ylo) * f * float(j), lo + (hi - lo) * f * float(k)});
      }
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> baked;
  uint64_t rays = 0;
  EXPECT_TRUE(bakeProbes(r.scene, *r.tracer, p, quick(), quiet, &baked, &rays).isOk());
  ProbeSet out;
  for (size_t i = 0; i < p.size(); ++i) out.append(p[i], baked[i], int64_t(i));
  return out;
}

double heldOutError(const Room& r, const ProbeSet& probes) {
  const auto at = checkpointPositions(r.scene, *r.tracer, 150, 99);
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> ref;
  uint64_t rays = 0;
  BakeSettings b = quick();
  b.seed = 12345;
  EXPECT_TRUE(bakeProbes(r.scene, *r.tracer, at, b, quiet, &ref, &rays).isOk());
  std::vector<ShRgb> want;
  for (const auto& x : ref) want.push_back(x.radiance_sh);
  std::vector<double> e;
  EXPECT_TRUE(interpolationErrors(probes.positions, probes.radianceSh(), at, want,
                                  irradianceDifferenceFloor(want), &e)
                  .isOk());
  return summarize(e).mean;
}

TEST(Priority, LeaveOneOutFromTheStarEqualsRebuildingTheSetWithoutTheProbe) {
  // Random points and random SH: for every interior probe, the star-based prediction must be
  // what a full TetGen rebuild of the set minus that probe interpolates at its position.
  Rng rng = probeStream(7, 0);
  std::vector<glm::vec3> p;
  std::vector<ShRgb> sh;
  for (int i = 0; i < 60; ++i) {
    p.push_back({rng.next(), rng.next(), rng.next()});
    ShRgb s{};
    for (auto& v : s) v = rng.next() - 0.5f;
    sh.push_back(s);
  }
  Cells cells;
  CellReport report;
  ASSERT_TRUE(buildCells(p, &cells, &report).isOk());
  std::vector<ShRgb> predicted;
  std::vector<char> has;
  ASSERT_TRUE(leaveOneOut(p, sh, cells, nullptr, &predicted, &has).isOk());
  size_t interior = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    std::vector<glm::vec3> q = p;
    std::vector<ShRgb> qs = sh;
    q.erase(q.begin() + long(i));
    qs.erase(qs.begin() + long(i));
    ProbeFile f;
    for (const auto& x : q) f.positions.push_back({x.x, x.y, x.z});
    f.radiance_sh = qs;
    ASSERT_TRUE(buildCells(q, &f.cells, &report).isOk());
    const ProbeInterpolator interp(f);
    const CellWeights w = interp.locate({p[i].x, p[i].y, p[i].z});
    EXPECT_EQ(bool(has[i]), w.inside) << i;
    if (!has[i] || !w.inside) continue;
    ++interior;
    const ShRgb want = interp.interpolate(w);
    for (size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(predicted[i][k], want[k], 1e-4f) << i << " " << k;
  }
  EXPECT_GT(interior, 10u);
}

TEST(Priority, RefinementAddsProbesWhereCheckpointsMissAndLowersHeldOutError) {
  Room r;
  auto probes = bakeGrid(r, 2, -1.9f, 1.9f, 0.1f, 2.9f);  // 8 probes near the room's corners
  const double before = heldOutError(r, probes);
  PrioritySettings s;
  s.refine_error = 0.15f;
  s.training_points = 120;
  s.max_rounds = 3;
  PriorityResult res;
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(prioritize(r.scene, *r.tracer, quick(), s, 0, quiet, &probes, &res).isOk());
  EXPECT_GT(res.added, 0u);
  EXPECT_EQ(probes.size(), 8u + res.added);
  // None outside the set's box: that would bump the hull out (the checkpoints fill the room,
  // 10 cm past the box on every side).
  for (const glm::vec3& q : probes.positions) {
    EXPECT_LE(std::abs(q.x), 1.9f + 1e-5f);
    EXPECT_LE(std::abs(q.z), 1.9f + 1e-5f);
    EXPECT_GE(q.y, 0.1f - 1e-5f);
    EXPECT_LE(q.y, 2.9f + 1e-5f);
  }
  const double after = heldOutError(r, probes);
  EXPECT_LT(after, 0.8 * before) << before << " -> " << after;
}

TEST(Priority, PruningDropsOnlyProbesTheirNeighboursPredictAndKeepsTheHull) {
  Room r;
  auto probes = bakeGrid(r, 4, -1.8f, 1.8f, 0.2f, 2.8f);  // 64 probes
  const double before = heldOutError(r, probes);
  PrioritySettings s;
  s.prune_error = 0.15f;  // above the 128-path noise
  PriorityResult res;
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(prioritize(r.scene, *r.tracer, quick(), s, 0, quiet, &probes, &res).isOk());
  EXPECT_GT(res.pruned.size(), 0u);
  EXPECT_EQ(probes.size() + res.pruned.size(), 64u);
  // The 8 corners bound the set: never predicted from inside their neighbours' hull.
  size_t corners = 0;
  for (const auto& q : probes.positions)
    corners += (std::abs(q.x) > 1.7f && std::abs(q.z) > 1.7f && (q.y < 0.3f || q.y > 2.7f));
  EXPECT_EQ(corners, 8u);
  // Pruning at 15% may not cost more than that at held-out points.
  EXPECT_LT(heldOutError(r, probes), before + 0.15);
}

}  // namespace
}  // namespace probebake
