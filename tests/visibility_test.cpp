// SPDX-License-Identifier: AGPL-3.0-or-later
// Light leaking through walls: the article's visibility rule, as depth moments at bake time
// and Chebyshev reweighting at run time.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "bake/ray_tracer.h"
#include "bake/visibility.h"
#include "import/gltf_import.h"
#include "pipeline/pipeline.h"
#include "probebake/constants.h"
#include "probebake/interpolation.h"
#include "test_util.h"

namespace probebake {
namespace {

// Mean over the 6 axis normals of the interpolated irradiance (luminance).
double meanIrradiance(const ProbeInterpolator& interp, const std::array<float, 3>& p) {
  const ShRgb sh = interp.interpolate(interp.locate(p));
  const float axes[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  double sum = 0;
  for (const auto& n : axes) {
    const auto e = irradianceFromRadianceSh(sh, n[0], n[1], n[2]);
    sum += std::max(0.0, luminance<double>(e[0], e[1], e[2]));
  }
  return sum / 6;
}

class TwoRooms : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    PipelineSettings s;
    s.scene_path = testing::sourcePath("scenes/two_rooms.gltf");
    // Probes at the centres of 0.5 m cells over the bounds: planes at x = +-0.25, so cells
    // straddle the wall at x = 0 (the default grid puts a layer beside the wall instead).
    Scene scene;
    Reporter quiet(Reporter::Mode::kQuiet);
    ASSERT_TRUE(importGltf(s.scene_path, {}, quiet, &scene).isOk());
    std::string json = "[";
    const glm::vec3 lo = scene.bounds.min, ext = scene.bounds.extent();
    const glm::ivec3 n = glm::max(glm::ivec3(glm::ceil(ext / 0.5f)), glm::ivec3(2));
    for (int k = 0; k < n.z; ++k)
      for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) {
          const glm::vec3 p = lo + ext * (glm::vec3(i, j, k) + 0.5f) / glm::vec3(n);
          json += (json.size() > 1 ? "," : "") + std::string("[") + std::to_string(p.x) + "," +
                  std::to_string(p.y) + "," + std::to_string(p.z) + "]";
        }
    dir_ = new testing::TempDir;
    s.positions_path = dir_->file("positions.json");
    std::ofstream(s.positions_path) << json << "]";
    s.bake.samples = 512;
    s.bake.target_error = 0;
    PipelineResult r;
    BakeOutputs out;
    ASSERT_TRUE(bakeToProbeFile(s, quiet, &out, &r).isOk());
    file_ = new ProbeFile(std::move(out.file));
  }
  static void TearDownTestSuite() {
    delete file_;
    delete dir_;
  }
  // The scene again, its ray tracer and the file's probe positions (for maps of its probes).
  static void traceable(Scene* scene, std::unique_ptr<RayTracer>* tracer, std::vector<glm::vec3>* at) {
    Reporter quiet(Reporter::Mode::kQuiet);
    ASSERT_TRUE(importGltf(testing::sourcePath("scenes/two_rooms.gltf"), {}, quiet, scene).isOk());
    ASSERT_TRUE(RayTracer::build(*scene, tracer).isOk());
    for (const auto& p : file_->positions) at->push_back({p[0], p[1], p[2]});
  }
  static ProbeFile* file_;
  static testing::TempDir* dir_;
};
ProbeFile* TwoRooms::file_ = nullptr;
testing::TempDir* TwoRooms::dir_ = nullptr;

TEST_F(TwoRooms, VisibilityKeepsTheDarkRoomDarkNextToTheWall) {
  ASSERT_GT(file_->visibility.resolution, 0u);
  ProbeInterpolator with(*file_), without(*file_);
  without.setVisibility(false);
  double lit = 0;
  for (float y : {0.6f, 1.0f, 1.4f}) lit += meanIrradiance(with, {-0.6f, y, 0.0f}) / 3;
  ASSERT_GT(lit, 0);
  // "Near the wall": from 0.1 m (a fifth of the probe spacing) into the dark room. Closer,
  // the 16 x 16 depth map blurs the wall's edge: measured up to 6% at 0.05 m at these heights,
  // 1.9% at y = 1, where 32 x 32 gives 0.11% (scripts/chart_leak.py, docs/leak.csv).
  double worst_with = 0, worst_without = 0;
  for (float x : {0.1f, 0.15f, 0.2f, 0.3f})
    for (float y : {0.6f, 1.0f, 1.4f}) {
      worst_with = std::max(worst_with, meanIrradiance(with, {x, y, 0.0f}) / lit);
      worst_without = std::max(worst_without, meanIrradiance(without, {x, y, 0.0f}) / lit);
    }
  EXPECT_LT(worst_with, 0.02) << "with visibility";
  EXPECT_GT(worst_without, 0.1) << "the leak the visibility data must remove";
}

TEST_F(TwoRooms, VisibilityWeightsAreContinuousAsAPointCrossesTheWall) {
  const ProbeInterpolator interp(*file_);
  // A discontinuity shows as a jump that does not shrink with the step.
  auto worstJump = [&](float step) {
    double worst = 0, prev = meanIrradiance(interp, {-0.24f, 1.0f, 0.1f});
    for (float x = -0.24f + step; x <= 0.24f; x += step) {
      const double e = meanIrradiance(interp, {x, 1.0f, 0.1f});
      worst = std::max(worst, std::abs(e - prev));
      prev = e;
    }
    return worst;
  };
  const double coarse = worstJump(1e-3f), fine = worstJump(1e-4f);
  EXPECT_LT(fine, 0.3 * coarse + 1e-9) << "coarse " << coarse << " fine " << fine;
}

// The file's maps are compact (chunk VIS1): float16, and only for the probes whose cells the
// wall cuts. A probe without a map must be one whose map would not have changed its weight:
// at random points in the cells (not the lattice the choice samples), b x (1 - visibility)
// through its full map stays near the bound the choice keeps at its samples.
TEST_F(TwoRooms, CompactMapsAreKeptWhereTheyChangeAWeightAndOnlyThere) {
  const Visibility& vis = file_->visibility;
  ASSERT_TRUE(vis.half);
  const size_t n = file_->positions.size();
  ASSERT_EQ(vis.map_of.size(), n);
  size_t beside_wall = 0;
  for (size_t i = 0; i < n; ++i)
    if (std::abs(file_->positions[i][0]) < 0.3f) {
      ++beside_wall;
      EXPECT_NE(vis.map_of[i], kNoVisibilityMap) << "probe " << i << " next to the wall";
    }
  EXPECT_GT(beside_wall, 0u);
  EXPECT_LT(vis.maps(), n) << "some probe's cells see no wall";

  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  std::vector<glm::vec3> at;
  ASSERT_NO_FATAL_FAILURE(traceable(&scene, &tracer, &at));
  // Every map, rounded as the file rounds them: a 2-D cell set keeps them all.
  Cells flat;
  flat.dimension = 2;
  const Visibility all = compactVisibility(
      computeDepthMoments(*tracer, at, vis.resolution, visibilityDistance(scene)), file_->positions, flat);
  ASSERT_EQ(all.maps(), n);
  for (size_t i = 0; i < n; ++i)
    if (vis.map_of[i] != kNoVisibilityMap)  // the kept maps are the full maps
      ASSERT_TRUE(std::equal(all.mapOf(i), all.mapOf(i) + all.floatsPerMap(), vis.mapOf(i)));
  ProbeInterpolator geometric(*file_);
  geometric.setVisibility(false);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const glm::vec3 lo = scene.bounds.min, ext = scene.bounds.extent();
    const std::array<float, 3> p = {lo.x + u(rng) * ext.x, lo.y + u(rng) * ext.y, lo.z + u(rng) * ext.z};
    const CellWeights w = geometric.locate(p);
    for (uint32_t j = 0; j < w.count; ++j) {
      if (vis.map_of[w.probes[j]] != kNoVisibilityMap) continue;
      const float v = depthMapVisibility(all, all.mapOf(w.probes[j]), file_->positions[w.probes[j]], p);
      worst = std::max(worst, double(w.weights[j]) * (1.0 - v));
    }
  }
  EXPECT_LT(worst, 4 * kVisibilityMapNeed) << "a dropped map mattered";
  std::printf("dropped maps: worst b x (1 - visibility) %.4f at 20000 random points; %zu of %zu maps kept\n",
              worst, vis.maps(), n);
}

// A merge that streams its shards compacts the maps a slice at a time: the same maps, scale
// and index as compactVisibility over every map at once, for any split.
TEST_F(TwoRooms, CompactingInSlicesGivesTheSameMaps) {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  std::vector<glm::vec3> at;
  ASSERT_NO_FATAL_FAILURE(traceable(&scene, &tracer, &at));
  const Visibility dense = computeDepthMoments(*tracer, at, 8, visibilityDistance(scene));
  const Visibility whole = compactVisibility(dense, file_->positions, file_->cells);
  const size_t n = at.size(), per = dense.floatsPerMap();
  ASSERT_GT(whole.maps(), 0u);
  ASSERT_LT(whole.maps(), n);
  for (size_t slices : {size_t(1), size_t(3), size_t(7)}) {
    VisibilityCompactor c(8, largestMean(dense.moments.data(), dense.moments.size()), file_->positions,
                          file_->cells);
    auto slice = [&](size_t k) {
      return std::vector<float>(dense.moments.begin() + std::ptrdiff_t(n * k / slices * per),
                                dense.moments.begin() + std::ptrdiff_t(n * (k + 1) / slices * per));
    };
    for (size_t k = 0; k < slices; ++k) {
      std::vector<float> maps = slice(k);
      c.decide(n * k / slices, &maps);
    }
    c.reserve(c.kept());
    for (size_t k = 0; k < slices; ++k) {
      std::vector<float> maps = slice(k);
      c.keep(n * k / slices, &maps);
    }
    const Visibility v = c.finish();
    EXPECT_EQ(v.scale, whole.scale) << slices << " slices";
    EXPECT_EQ(v.map_of, whole.map_of) << slices << " slices";
    EXPECT_EQ(v.moments, whole.moments) << slices << " slices";
  }
}

}  // namespace
}  // namespace probebake
