// SPDX-License-Identifier: AGPL-3.0-or-later
// The exact irradiance estimator against closed forms, and the end-to-end evaluation's split.
// Tolerances are multiples of the estimator's own standard error (fixed seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "bake/bake.h"
#include "bake/lights.h"
#include "cells/tetrahedralize.h"
#include "core/parallel.h"
#include "bake/sh_order.h"
#include "bake/shadow_map.h"
#include "evaluate/end_to_end.h"
#include "evaluate/refine_to_target.h"
#include "probebake/constants.h"
#include "probebake/interpolation.h"
#include "probebake/probe_file.h"
#include "placement/evaluation.h"
#include "scene_builder.h"
#include "test_util.h"

namespace probebake {
namespace {

constexpr double kSigmas = 4.5;

// A bake with the exact irradiance at the evaluation normals and bands 4 and 6.
std::vector<ProbeBake> bakeWithNormals(const Scene& scene, const std::vector<glm::vec3>& at,
                                       uint32_t samples, Estimator estimator = Estimator::kMis,
                                       uint64_t seed = 3) {
  std::unique_ptr<RayTracer> tracer;
  EXPECT_TRUE(RayTracer::build(scene, &tracer).isOk());
  BakeSettings s;
  s.samples = samples;
  s.target_error = 0;
  s.seed = seed;
  s.estimator = estimator;
  s.irradiance_normals = &evaluationNormals();
  s.high_bands = true;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> out;
  EXPECT_TRUE(bakeProbes(scene, *tracer, at, s, quiet, &out, nullptr).isOk());
  return out;
}

TEST(ExactIrradiance, EvaluationNormalsAreTheAxesThenEdgesAndCorners) {
  const auto& n = evaluationNormals();
  ASSERT_EQ(n.size(), 26u);
  EXPECT_EQ(n[0], glm::vec3(1, 0, 0));
  EXPECT_EQ(n[3], glm::vec3(0, -1, 0));
  for (const auto& v : n) EXPECT_NEAR(glm::length(v), 1.0f, 1e-6f);
  for (size_t i = 0; i < n.size(); ++i)
    for (size_t j = 0; j < i; ++j) EXPECT_LT(glm::dot(n[i], n[j]), 0.99f) << i << " " << j;
}

TEST(ExactIrradiance, ADeltaLightGivesTheClampedCosineExactly) {
  // A point light of 4 cd 2 m above (E_perp = 1 lux) and a coloured sun from +x: E(n) =
  // E_perp max(0, n . l) with no noise, where the L2 SH overshoots (1.0625 at the pole).
  Scene s;
  PunctualLight point;
  point.position = {0, 2, 0};
  point.intensity = glm::vec3(4.0f);
  s.lights.push_back(point);
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = {-1, 0, 0};  // travels towards -x: comes from +x
  sun.intensity = {0.5f, 1.0f, 2.0f};
  s.lights.push_back(sun);
  const auto b = bakeWithNormals(s, {{0, 0, 0}}, 16);
  const auto& n = evaluationNormals();
  ASSERT_EQ(b[0].irradiance.size(), n.size());
  for (size_t k = 0; k < n.size(); ++k) {
    const glm::vec3 want = std::max(0.0f, n[k].y) * glm::vec3(1.0f) + std::max(0.0f, n[k].x) * sun.intensity;
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(b[0].irradiance[k][c], want[c], 1e-6) << k;
      EXPECT_EQ(b[0].irradiance_stderr[k][c], 0.0f) << k;
    }
  }
  // L2 of a delta at angle t from n: sum_l A_l (2l+1)/(4pi) P_l(cos t): 1.0625 at t = 0 and
  // 1/4 - 5/32 = 0.09375 at t = 90 degrees (the sun, red 0.5).
  EXPECT_NEAR(irradianceFromRadianceSh(b[0].radiance_sh, 0, 1, 0)[0], 1.0625 + 0.09375 * 0.5, 1e-5);
}

TEST(ExactIrradiance, AUniformSkyGivesPiLAtEveryNormal) {
  Scene s;
  s.sky = glm::vec3(1.0f, 0.5f, 2.0f);
  for (Estimator e : {Estimator::kPlain, Estimator::kMis}) {
    const auto b = bakeWithNormals(s, {{0, 0, 0}, {3, -1, 2}}, 4096, e);
    for (const auto& p : b)
      for (size_t k = 0; k < p.irradiance.size(); ++k)
        for (int c = 0; c < 3; ++c) {
          const double want = kPi * s.sky[c];
          EXPECT_NEAR(p.irradiance[k][c], want, kSigmas * p.irradiance_stderr[k][c] + 1e-5 * want);
          EXPECT_LT(p.irradiance_stderr[k][c], 0.03 * want);  // the test has teeth
        }
  }
}

TEST(ExactIrradiance, AnEmissiveQuadGivesLeTimesItsProjectedSolidAngle) {
  // A 0.6 x 0.4 quad of radiance 3 facing down 0.5 m above: E(+y) = Le x projected solid
  // angle; E(-y) = 0 exactly (nothing below).
  const double a = 0.6, bw = 0.4, h = 0.5, le = 3.0;
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.0f), glm::vec3(float(le))));
  const float x = float(a / 2), z = float(bw / 2), y = float(h);
  s.addTriangle({-x, y, -z}, {x, y, -z}, {x, y, z}, 0);
  s.addTriangle({-x, y, -z}, {x, y, z}, {-x, y, z}, 0);
  const double want = le * testing::rectangleProjectedSolidAngle(a, bw, h);
  for (Estimator e : {Estimator::kLowDiscrepancy, Estimator::kMis}) {
    const auto b = bakeWithNormals(s, {{0, 0, 0}}, 20000, e);
    EXPECT_NEAR(b[0].irradiance[2].x, want, kSigmas * b[0].irradiance_stderr[2].x);
    EXPECT_LT(b[0].irradiance_stderr[2].x, 0.05 * want);
    EXPECT_EQ(b[0].irradiance[3].x, 0.0f);
  }
}

TEST(ExactIrradiance, AskingForItLeavesTheShBytesUnchanged) {
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  BakeSettings settings;
  settings.seed = 9;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> plain, with;
  const std::vector<glm::vec3> at = {{0, 1, 0}, {0.3f, 0.5f, -0.2f}};
  ASSERT_TRUE(bakeProbes(s, *tracer, at, settings, quiet, &plain, nullptr).isOk());
  settings.irradiance_normals = &evaluationNormals();
  settings.high_bands = true;
  ASSERT_TRUE(bakeProbes(s, *tracer, at, settings, quiet, &with, nullptr).isOk());
  for (size_t i = 0; i < at.size(); ++i) {
    EXPECT_EQ(plain[i].radiance_sh, with[i].radiance_sh);
    EXPECT_EQ(plain[i].stats.samples, with[i].stats.samples);
    EXPECT_TRUE(plain[i].irradiance.empty());
    EXPECT_EQ(with[i].irradiance.size(), 26u);
  }
}

TEST(ShOrder, AUniformSkyAndAFurnaceNeedOnlyBandZeroAndTheChoicePicksIt) {
  Scene sky;
  sky.sky = glm::vec3(1.0f);
  Scene furnace;
  furnace.materials.push_back(Material::lambert(glm::vec3(0.5f), glm::vec3(0.5f)));
  testing::addBox(&furnace, {-1, -1, -1}, {1, 1, 1}, 0, true);
  for (const Scene* s : {&sky, &furnace}) {
    const auto b = bakeWithNormals(*s, {{0, 0, 0}, {0.3f, -0.2f, 0.5f}}, 16384, Estimator::kMis, 0);
    for (const auto& p : b) {
      const ShOrderErrors e = shOrderErrors(p, evaluationNormals());
      std::printf("%s: bands 1-2 change E by %.4f of the peak\n", s == &sky ? "sky" : "furnace", e.l0);
      // Bands 1-2 hold only noise here: 0.03-0.05% of the peak for the sky, 0.55-0.96% for
      // the furnace at 16384 paths (its bounces are noisy); so the test's target is 2%.
      EXPECT_LT(e.l0, 0.02);
      EXPECT_EQ(chooseShOrder(p, evaluationNormals(), ShOrderMode::kAuto, 0.02), kShOrderL0);
      EXPECT_EQ(chooseShOrder(p, evaluationNormals(), ShOrderMode::kL2, 0.01), kShOrderL2);
      // Band 0 alone: the sky is constant, so L1 and L2 carry nothing beyond float noise.
      for (int i = 3; i < kShFloats; ++i) EXPECT_NEAR(p.radiance_sh[size_t(i)], 0.0f, 0.05f * p.radiance_sh[0]);
    }
  }
}

TEST(ShOrder, ASkyAboveABlackFloorNeedsBandOneAndNoMore) {
  // Uniform sky L over a black half-space: E(n) = pi L (1 + n_y) / 2 exactly, linear in n, so
  // bands 0-1 hold it (the step's even bands above 0 are zero; its odd bands above 1 have A_l = 0).
  Scene s;
  s.sky = glm::vec3(1.0f);
  s.materials.push_back(Material::lambert(glm::vec3(0.0f), glm::vec3(0.0f)));
  s.addTriangle({-1e4f, -0.5f, -1e4f}, {1e4f, -0.5f, 1e4f}, {1e4f, -0.5f, -1e4f}, 0);
  s.addTriangle({-1e4f, -0.5f, -1e4f}, {-1e4f, -0.5f, 1e4f}, {1e4f, -0.5f, 1e4f}, 0);
  const auto b = bakeWithNormals(s, {{0, 0, 0}}, 4096, Estimator::kMis, 0);
  const ShOrderErrors e = shOrderErrors(b[0], evaluationNormals());
  EXPECT_GT(e.l0, 0.4);   // E runs from 0 (down) to pi L (up): band 0 alone is 50% off
  EXPECT_LT(e.l1, 0.01);
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.01), kShOrderL1);
  std::printf("black floor under a sky: L0 %.4f, L1 %.4f, L2 %.4f of the peak\n", e.l0, e.l1, e.l2);
}

// With its lobe stored (chunk PNC0), a punctual light reads exactly at every normal through
// any order: E_perp max(0, n . l), where L2 alone misses by 9.375% of E_perp at 90 degrees.
TEST(ShOrder, AStoredPunctualLobeMakesAPointLightExactAtEveryOrder) {
  Scene s;
  PunctualLight l;
  l.position = {0.3f, 1.0f, -0.2f};
  l.intensity = glm::vec3(2.0f, 1.0f, 0.5f);
  s.lights.push_back(l);
  const auto b = bakeWithNormals(s, {{0, 0, 0}}, 16, Estimator::kMis, 0);
  ASSERT_EQ(b[0].lobes.size(), 1u);
  const glm::vec3 wl = glm::normalize(l.position);
  const float d2 = glm::dot(l.position, l.position);
  for (uint8_t order : {kShOrderL2, kShOrder4, kShOrder6}) {
    ProbeFile f;
    f.radiance_sh = {b[0].radiance_sh};
    f.sh_order = {order};
    f.sh_high = {b[0].high};
    truncateHighBands(order, &f.sh_high[0]);
    f.lobe_begin = {0, 1};
    f.lobes = b[0].lobes;
    ProbeFile bare = f;
    bare.lobe_begin.clear();
    bare.lobes.clear();
    double worst = 0, worst_bare = 0;
    for (const glm::vec3& n : evaluationNormals()) {
      const auto e = probeIrradiance(f, 0, n.x, n.y, n.z);
      const auto e0 = probeIrradiance(bare, 0, n.x, n.y, n.z);
      for (int c = 0; c < 3; ++c) {
        const double exact = l.intensity[c] / d2 * std::max(0.0f, glm::dot(n, wl));
        worst = std::max(worst, std::abs(e[size_t(c)] - exact) / (2.0 / d2));
        worst_bare = std::max(worst_bare, std::abs(e0[size_t(c)] - exact) / (2.0 / d2));
      }
    }
    EXPECT_LT(worst, 1e-5) << "order " << int(order);
    EXPECT_GT(worst_bare, 0.01) << "order " << int(order) << ": the bands alone ring";
  }
  // The choice sees the lobe: nothing is left for bands 4 and 6 to fix, and L0 is enough.
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.01, true), kShOrderL0);
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.01, false), kShOrder6);
}

// The probes' file with their lights (PNL0) and, at a resolution > 0, the suns' shadow maps
// (PSM0), written and read back.
void fileWithLights(const Scene& s, const std::vector<glm::vec3>& at, const std::vector<ProbeBake>& b,
                    uint32_t shadow_map_resolution, DecodeResult* read) {
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  ProbeFile f;
  std::vector<ShRgb> sh;
  for (const auto& x : b) sh.push_back(x.radiance_sh);
  ASSERT_TRUE(interpolatableFile(at, sh, nullptr, &f).isOk());
  for (const auto& x : b) f.stats.push_back(x.stats);
  punctualLobesOf(s.lights, b, &f);
  shadowMapsOf(s, *tracer, shadow_map_resolution, &f);
  std::string error;
  const std::vector<uint8_t> bytes = encodeProbeFile(f, &error);
  ASSERT_FALSE(bytes.empty()) << error;
  *read = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(read->ok) << read->error;
}

// Chunk PNL0: between probes, a point or spot light is read at the point itself. Four probes
// 0.8 m apart around a point 0.6 m from the lights: interpolating their lobes misses by far
// more than 1% of the peak; reading the lights at the point is exact to float rounding (the
// SH carry only the lights, so nothing else is interpolated). Also through a file's bytes.
TEST(PunctualAtThePoint, PointAndSpotLightsAreExactBetweenProbes) {
  Scene s;
  PunctualLight point;
  point.position = {0.1f, 0.6f, 0.0f};
  point.intensity = glm::vec3(2.0f, 1.0f, 0.5f);
  s.lights.push_back(point);
  PunctualLight spot;
  spot.type = PunctualLight::Type::kSpot;
  spot.position = {-0.2f, 0.5f, 0.3f};
  spot.direction = glm::normalize(glm::vec3(0.1f, -1.0f, -0.2f));
  spot.intensity = glm::vec3(1.0f, 3.0f, 1.0f);
  spot.cos_inner = 0.95f;
  spot.cos_outer = 0.6f;
  spot.range = 3.0f;
  s.lights.push_back(spot);
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
  sun.intensity = glm::vec3(0.5f);
  s.lights.push_back(sun);
  const std::vector<glm::vec3> at = {{-0.4f, -0.3f, -0.4f}, {0.4f, -0.3f, -0.4f}, {0.0f, -0.3f, 0.4f},
                                     {0.0f, 0.5f, 0.0f}};
  const auto b = bakeWithNormals(s, at, 16, Estimator::kMis, 0);
  DecodeResult read;
  ASSERT_NO_FATAL_FAILURE(fileWithLights(s, at, b, 0, &read));
  ASSERT_EQ(read.file.punctual_sources.size(), 3u);  // the sun too (read at the point, its shadow interpolated)
  ASSERT_EQ(read.file.lobe_source.size(), read.file.lobes.size());
  ProbeFile lobes_only = read.file;
  lobes_only.punctual_sources.clear();
  lobes_only.lobe_source.clear();
  const glm::vec3 p(0.05f, 0.0f, -0.05f);
  double peak = 0, worst = 0, worst_lobes = 0;
  std::vector<std::array<double, 3>> exact;
  for (const glm::vec3& n : evaluationNormals()) {
    std::array<double, 3> e{0, 0, 0};
    for (const auto& l : s.lights) {
      glm::vec3 wl;
      float dist;
      const glm::vec3 el = punctualIlluminance(l, p, &wl, &dist);
      for (int c = 0; c < 3; ++c) e[size_t(c)] += el[c] * std::max(0.0f, glm::dot(n, wl));
    }
    for (double v : e) peak = std::max(peak, v);
    exact.push_back(e);
  }
  ProbeInterpolator with(read.file), without(lobes_only);
  const CellWeights w = with.locate({p.x, p.y, p.z});
  ASSERT_TRUE(w.inside);
  for (size_t k = 0; k < evaluationNormals().size(); ++k) {
    const glm::vec3 n = evaluationNormals()[k];
    const auto e = with.irradiance(w, {n.x, n.y, n.z});
    const auto e0 = without.irradiance(without.locate({p.x, p.y, p.z}), {n.x, n.y, n.z});
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(e[size_t(c)] - exact[k][size_t(c)]) / peak);
      worst_lobes = std::max(worst_lobes, std::abs(e0[size_t(c)] - exact[k][size_t(c)]) / peak);
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worst_lobes, 0.05) << "interpolated lobes should miss a light this close";
}

// Chunk PSM0: a sun's shadow at the point. A sun straight down, a black quad over x < 0 at
// y = 1: probes on both sides of the shadow's edge. Interpolated, a point 0.1 m into the light
// gets only the lit probes' share of the sun; read through the file's shadow map it gets all
// of it, and a point 0.1 m into the shadow none.
TEST(PunctualAtThePoint, ASunsShadowIsReadFromItsMapAtThePoint) {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.0f)));
  s.addTriangle({-2, 1, -2}, {0, 1, 2}, {0, 1, -2}, 0);
  s.addTriangle({-2, 1, -2}, {-2, 1, 2}, {0, 1, 2}, 0);
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = {0, -1, 0};
  sun.intensity = glm::vec3(2.0f);
  s.lights.push_back(sun);
  const std::vector<glm::vec3> at = {{-0.5f, -0.5f, -0.5f}, {0.5f, -0.5f, -0.5f}, {0.02f, -0.5f, 0.5f},
                                     {0.02f, 0.5f, 0.0f}};
  const auto b = bakeWithNormals(s, at, 16, Estimator::kMis, 0);
  ASSERT_EQ(b[0].lobes.size(), 0u);  // in the shadow
  ASSERT_EQ(b[1].lobes.size(), 1u);
  DecodeResult read;
  ASSERT_NO_FATAL_FAILURE(fileWithLights(s, at, b, 256, &read));
  ASSERT_EQ(read.file.shadow_maps.size(), 1u);
  ProbeFile no_map = read.file;
  no_map.shadow_maps.clear();
  ProbeInterpolator with(read.file), without(no_map);
  for (const glm::vec3 p : {glm::vec3(0.1f, -0.3f, 0.0f), glm::vec3(-0.1f, -0.3f, 0.0f)}) {
    const double want = p.x > 0 ? 2.0 : 0.0;  // E(+Y)
    const CellWeights w = with.locate({p.x, p.y, p.z});
    ASSERT_TRUE(w.inside);
    EXPECT_NEAR(with.irradiance(w, {0, 1, 0})[0], want, 1e-5) << p.x;
    EXPECT_GT(std::abs(without.irradiance(without.locate({p.x, p.y, p.z}), {0, 1, 0})[0] - want), 0.1)
        << p.x << ": the interpolated shadow should blur here";
  }
}

// A sun that grazes a wall (14 degrees off its plane) changes the wall's depth in the map by
// several times the reader's bias from one texel to the next. A point 2 cm behind the wall is
// in its shadow; read through the 2 x 2 texels around its projection, the deeper neighbour
// texel must not let the sun in (each texel keeps its neighbourhood's nearest depth).
TEST(PunctualAtThePoint, APointBehindAWallTheSunGrazesStaysInItsShadow) {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.0f)));
  s.addTriangle({0, -2, -2}, {0, 2, 2}, {0, -2, 2}, 0);  // the plane x = 0, facing +x
  s.addTriangle({0, -2, -2}, {0, 2, -2}, {0, 2, 2}, 0);
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = glm::normalize(glm::vec3(-0.25f, -0.4f, -0.88f));  // the light's travel
  sun.intensity = glm::vec3(2.0f);
  s.lights.push_back(sun);
  const std::vector<glm::vec3> at = {{0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, {-0.5f, -0.5f, 0.5f},
                                     {-0.5f, 0.5f, -0.5f}, {0.5f, -0.5f, 0.5f}};
  const auto b = bakeWithNormals(s, at, 16, Estimator::kMis, 0);
  DecodeResult read;
  ASSERT_NO_FATAL_FAILURE(fileWithLights(s, at, b, 256, &read));
  ASSERT_EQ(read.file.shadow_maps.size(), 1u);
  for (int k = 0; k < 64; ++k) {
    const std::array<double, 3> p{-0.02, -0.9 + 0.028 * k, -0.7 + 0.021 * k};
    EXPECT_EQ(shadowMapVisibility(read.file.shadow_maps[0], p), 0.0) << p[1] << " " << p[2];
    const std::array<double, 3> q{0.1, p[1], p[2]};  // in front: lit
    EXPECT_EQ(shadowMapVisibility(read.file.shadow_maps[0], q), 1.0) << q[1] << " " << q[2];
  }
}

TEST(ShOrder, APointLightIsApproachedBandByBandAndGetsBandSix) {
  // E_perp = 1 from +Y, no noise. The worst of the 26 normals is the one at 90 degrees, where
  // the exact E is 0: sum_l A_l (2l+1)/(4pi) P_l(0) = 0.09375 (L2), 0.05859 (+4), 0.04272 (+6).
  // So the automatic choice at 1% keeps bands 4 and 6.
  Scene s;
  PunctualLight l;
  l.position = {0, 1, 0};
  l.intensity = glm::vec3(1.0f);
  s.lights.push_back(l);
  const auto b = bakeWithNormals(s, {{0, 0, 0}}, 16, Estimator::kMis, 0);
  const ShOrderErrors e = shOrderErrors(b[0], evaluationNormals());
  EXPECT_NEAR(e.l2, 0.09375, 1e-5);
  EXPECT_NEAR(e.band4, 0.05859375, 1e-5);
  EXPECT_NEAR(e.band6, 0.04272461, 1e-5);
  EXPECT_EQ(e.noise4, 0.0);
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.01), kShOrder6);
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.1), kShOrderL2);
  EXPECT_EQ(chooseShOrder(b[0], evaluationNormals(), ShOrderMode::kAuto, 0.06), kShOrder4);
  ShHighRgb h = b[0].high;
  truncateHighBands(kShOrder4, &h);
  for (int k = kShBand4Coefficients * 3; k < kShHighFloats; ++k) EXPECT_EQ(h[size_t(k)], 0.0f);
}

struct Evaluated {
  std::unique_ptr<RayTracer> tracer;
  ProbeFile file;
  EndToEndResult result;
};

// A probe file over `probes` baked with `bake`, evaluated at `points`.
Evaluated evaluate(const Scene& scene, const std::vector<glm::vec3>& probes,
                   const std::vector<glm::vec3>& points, const BakeSettings& bake,
                   const EndToEndSettings& e2e) {
  Evaluated ev;
  EXPECT_TRUE(RayTracer::build(scene, &ev.tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> baked;
  EXPECT_TRUE(bakeProbes(scene, *ev.tracer, probes, bake, quiet, &baked, nullptr).isOk());
  std::vector<ShRgb> sh;
  for (const auto& b : baked) sh.push_back(b.radiance_sh);
  EXPECT_TRUE(interpolatableFile(probes, sh, nullptr, &ev.file).isOk());
  const Status s = evaluateEndToEnd(scene, *ev.tracer, ev.file, points, bake, e2e, &ev.result);
  EXPECT_TRUE(s.isOk()) << s.message();
  return ev;
}

TEST(EndToEnd, StandingPointsSit5To50CmAboveAnUpwardFacingSurfaceInFreeAir) {
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  const std::vector<glm::vec3> points = standingPoints(s, *tracer, 64, 3);
  ASSERT_EQ(points.size(), 64u);
  EXPECT_EQ(points, standingPoints(s, *tracer, 64, 3));  // deterministic
  EXPECT_NE(points, standingPoints(s, *tracer, 64, 4));
  for (const glm::vec3& p : points) {
    // Straight down, the surface it stands on: 5 to 50 cm below, facing up.
    Hit hit;
    ASSERT_TRUE(tracer->intersect(p, glm::vec3(0, -1, 0), 0.0f, INFINITY, &hit)) << p.x << "," << p.y << "," << p.z;
    EXPECT_GE(hit.t, kStandingMin * 0.999f);
    EXPECT_LE(hit.t, kStandingMax * 1.001f);
  }
  // The bands apart: free air first, standing from first_standing on.
  size_t first = 0;
  const std::vector<glm::vec3> both = heldOutBands(s, *tracer, 10, 6, 1, &first);
  EXPECT_EQ(first, 10u);
  EXPECT_EQ(both.size(), 16u);
}

TEST(EndToEnd, APointOnAProbeHasOnlyItsRepresentationError) {
  // Probes baked with the evaluation's own seed and count at the evaluation points: the file
  // gives each point its own direct L2, so interpolation and leak are 0 and the total is the
  // representation term exactly.
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  const std::vector<glm::vec3> points = heldOutPoints(s, *tracer, 12, 1);
  ASSERT_EQ(points.size(), 12u);
  EndToEndSettings e2e;
  e2e.samples = 512;
  e2e.seed = 5;
  // The direct bakes' seed (end_to_end.cpp): the evaluation seed xor its constant.
  BakeSettings bake;
  bake.target_error = 0;
  bake.samples = e2e.samples;
  bake.seed = e2e.seed ^ 0x5EE0E7A1ull;
  const Evaluated ev = evaluate(s, points, points, bake, e2e);
  for (const auto& p : ev.result.points) {
    EXPECT_LT(p.interpolation, 1e-5) << p.at.x;
    EXPECT_LT(p.leak, 1e-5);
    EXPECT_NEAR(p.rms, p.representation, 1e-5);
    EXPECT_GT(p.representation, 0.0);  // a box with an emitter is not band-limited
  }
}

TEST(EndToEnd, TheSplitAddsUpAndTheTotalIsFileAgainstExact) {
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  std::vector<glm::vec3> probes;
  for (float x : {-0.8f, 0.8f})
    for (float y : {0.2f, 1.8f})
      for (float z : {-0.8f, 0.8f}) probes.push_back({x, y, z});
  probes.push_back({0, 1, 0});
  EndToEndSettings e2e;
  e2e.samples = 256;
  BakeSettings bake;
  bake.target_error = 0;
  bake.samples = 256;
  const Evaluated ev = evaluate(s, probes, heldOutPoints(s, *tracer, 40, 2), bake, e2e);
  ASSERT_EQ(ev.result.points.size(), 40u);
  double sum_sq = 0;
  for (const auto& p : ev.result.points) {
    // The total is what the file gives against exact, normal by normal.
    double sq = 0, worst = 0;
    for (size_t k = 0; k < p.exact.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        const double d = (p.file[k][c] - p.exact[k][c]) / std::max(p.peak, ev.result.floor);
        sq += d * d;
        worst = std::max(worst, std::abs(d));
      }
    EXPECT_NEAR(p.rms, std::sqrt(sq / double(3 * p.exact.size())), 1e-6);
    EXPECT_NEAR(p.max, worst, 1e-6);
    // total = representation + interpolation + leak: the triangle inequality on the RMS.
    EXPECT_LE(p.rms, p.representation + p.interpolation + p.leak + 1e-6);
    EXPECT_GE(p.rms + p.interpolation + p.leak + 1e-6, p.representation);
    sum_sq += p.rms * p.rms;
    EXPECT_FALSE(p.cause.empty());
  }
  EXPECT_NEAR(ev.result.rms, std::sqrt(sum_sq / 40.0), 1e-6);  // every point has 26 x 3 values
  EXPECT_GT(ev.result.rms, 0.005);  // nine probes in a Cornell box are far from exact
}

TEST(EndToEnd, TheSameForOneAndTwoThreads) {
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  const std::vector<glm::vec3> probes = {{-0.5f, 0.5f, -0.5f}, {0.5f, 0.5f, -0.5f}, {0, 1.5f, -0.5f},
                                         {0, 1, 0.5f}, {0, 0.3f, 0.4f}};
  EndToEndSettings e2e;
  e2e.samples = 128;
  BakeSettings bake;
  bake.target_error = 0;
  bake.samples = 128;
  const auto points = heldOutPoints(s, *tracer, 30, 0);
  EndToEndResult one, two;
  {
    const ThreadLimit limit(1);
    one = evaluate(s, probes, points, bake, e2e).result;
  }
  {
    const ThreadLimit limit(2);
    two = evaluate(s, probes, points, bake, e2e).result;
  }
  EXPECT_EQ(one.rms, two.rms);
  EXPECT_EQ(one.max, two.max);
  for (size_t i = 0; i < one.points.size(); ++i) EXPECT_EQ(one.points[i].exact, two.points[i].exact);
}

TEST(EndToEndTarget, RoundsAddProbesWhereTheTargetIsMissedAndAreDeterministic) {
  const Scene s = testing::cornellLikeBox();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  BakeSettings bake;
  bake.target_error = 0;
  bake.samples = 128;
  bake.irradiance_normals = &evaluationNormals();
  bake.high_bands = true;
  TargetSettings t;
  t.target = 0.02;  // far below what 9 probes give: every round adds
  t.rounds = 3;
  t.points = 24;
  t.samples = 128;
  auto run = [&](ProbeSet* probes, std::vector<TargetRound>* rounds) {
    for (float x : {-0.8f, 0.8f})
      for (float y : {0.2f, 1.8f})
        for (float z : {-0.8f, 0.8f}) probes->positions.push_back({x, y, z});
    probes->positions.push_back({0, 1, 0});
    Reporter quiet(Reporter::Mode::kQuiet);
    ASSERT_TRUE(bakeProbes(s, *tracer, probes->positions, bake, quiet, &probes->baked, nullptr).isOk());
    probes->records.assign(probes->size(), 0);
    Cells cells;
    CellReport report;
    ASSERT_TRUE(buildCells(probes->positions, &cells, &report).isOk());
    const size_t before = cells.vertices.size();
    ASSERT_TRUE(refineToTarget(s, *tracer, bake, t, quiet, probes, &cells, rounds).isOk());
    // The cells end as the final set's: every probe is a vertex of one, added ones too.
    size_t added = 0;
    for (const auto& r : *rounds) added += r.added;
    std::vector<bool> used(probes->size(), false);
    for (const auto& cell : cells.vertices)
      for (uint32_t v : cell) {
        ASSERT_LT(size_t(v), probes->size());
        used[v] = true;
      }
    EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
    if (added == 0) EXPECT_EQ(cells.vertices.size(), before);
  };
  ProbeSet a, b;
  std::vector<TargetRound> ra, rb;
  run(&a, &ra);
  ASSERT_EQ(ra.size(), 3u);
  EXPECT_GT(ra[0].added, 0u);
  EXPECT_EQ(ra[2].added, 0u);  // the last round only measures
  EXPECT_EQ(a.size(), 9 + ra[0].added + ra[1].added);
  EXPECT_LT(ra[2].rms, ra[0].rms);  // the added probes lower the error
  run(&b, &rb);
  EXPECT_EQ(a.positions, b.positions);
  // An unreachable target never loops past its rounds; a met one adds nothing.
  t.target = 0.99;
  ProbeSet c;
  std::vector<TargetRound> rc;
  run(&c, &rc);
  ASSERT_EQ(rc.size(), 1u);
  EXPECT_EQ(rc[0].added, 0u);
  EXPECT_EQ(c.size(), 9u);
}

}  // namespace
}  // namespace probebake
