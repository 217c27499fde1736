// SPDX-License-Identifier: AGPL-3.0-or-later
// The radiance cache against closed forms, and the probes' bake with it. Tolerances come from
// standard errors: the probes' own (kSigmas), and for the cache's cells the spread of their
// values, which measures their noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bake/bake.h"
#include "bake/cache_check.h"
#include "bake/radiance_cache.h"
#include "core/parallel.h"
#include "probebake/constants.h"
#include "scene_builder.h"

namespace probebake {
namespace {

constexpr double kSigmas = 4.5;

// A closed 2 m box, double-sided, albedo rho, emission le: L = le / (1 - rho) everywhere inside.
Scene furnace(float rho, float le) {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(rho), glm::vec3(le)));
  s.materials.back().double_sided = true;
  testing::addBox(&s, {-1, -1, -1}, {1, 1, 1}, 0, true);
  return s;
}

struct Cached {
  std::unique_ptr<RayTracer> tracer;
  std::unique_ptr<RadianceCache> cache;
};

Cached buildCache(const Scene& s, RadianceCacheSettings settings = {}) {
  Cached c;
  EXPECT_TRUE(RayTracer::build(s, &c.tracer).isOk());
  const Status st = RadianceCache::build(s, *c.tracer, BakeSettings{}, settings, &c.cache);
  EXPECT_TRUE(st.isOk()) << st.message();
  return c;
}

// Mean and standard error of the mean of one channel over the cells whose side faces in.
struct CellMean {
  double mean = 0, se = 0;
  size_t cells = 0;
};
CellMean innerMean(const std::vector<glm::vec3>& v, const std::vector<glm::vec3>& direct) {
  CellMean m;
  double sum = 0, sq = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(direct[i].x > 0)) continue;  // outer sides see no light at all
    sum += v[i].x;
    sq += double(v[i].x) * v[i].x;
    ++m.cells;
  }
  m.mean = sum / double(m.cells);
  m.se = std::sqrt(std::max(0.0, sq / double(m.cells) - m.mean * m.mean) / double(m.cells));
  return m;
}

TEST(RadianceCache, AFurnaceCachesPiLeDirectAndPiRhoLTheRest) {
  // Inside: the direct irradiance is pi le (every wall emits), the rest pi rho L with
  // L = le / (1 - rho). The direct light's cells are independent: their spread gives the
  // mean's standard error. The rest's are not: every pass reads its neighbours, so a common
  // error survives, amplified up to 1 / (1 - rho) = 5 here, on top of the truncated bounces
  // (at most `tail` = 1e-3). Measured: -0.2% to -0.35% over settings and seeds at 32 cells,
  // -0.03% to -0.07% at 64; through a bounce a probe sees under 0.1% of it (next test, and
  // docs/performance.md "Radiance cache"). The bound is 0.5%.
  const float rho = 0.8f, le = 0.2f;
  const Scene s = furnace(rho, le);
  const Cached c = buildCache(s);
  const RadianceCacheStats& st = c.cache->stats();
  EXPECT_GT(st.cells, 1000u);
  EXPECT_GT(st.passes, 20u);  // rho = 0.8 needs many bounces
  // Every gather inside hits a wall the cache has cells for (the pipeline's auto mode drops a
  // cache that loses more than 2% of its reads).
  EXPECT_LT(st.lost_reads, 1e-3f);
  const CellMean d = innerMean(c.cache->direct(), c.cache->direct());
  const CellMean r = innerMean(c.cache->rest(), c.cache->direct());
  const double l = le / (1 - rho);
  EXPECT_NEAR(d.mean, kPi * le, kSigmas * d.se + 1e-4 * kPi * le);
  EXPECT_NEAR(r.mean, kPi * rho * l, 5e-3 * kPi * rho * l);
  EXPECT_LT(r.se, 0.001 * kPi * rho * l);  // the test has teeth
  // A lookup on the inside of a wall reads such a cell; outside there is none of that light.
  glm::vec3 direct, rest;
  ASSERT_TRUE(c.cache->lookup({0.2f, -1.0f, 0.3f}, {0, 1, 0}, &direct, &rest));
  EXPECT_NEAR(direct.x + rest.x, kPi * l, 0.1 * kPi * l);
  ASSERT_TRUE(c.cache->lookup({0.2f, -1.0f, 0.3f}, {0, -1, 0}, &direct, &rest));
  EXPECT_EQ(direct.x + rest.x, 0.0f);
  EXPECT_FALSE(c.cache->lookup({5, 5, 5}, {0, 1, 0}, &direct, &rest));
}

TEST(RadianceCache, ANearlyWhiteFurnaceGetsItsHundredsOfBounces) {
  // rho = 0.95: the k-th bounce carries 0.95^k, so 64 passes (the cap before it was 1024)
  // left 3.7% of the rest out. The warm-up now runs until the missing tail, measured from the
  // passes' own decay, is below 0.1%, at one ray a pass.
  const float rho = 0.95f, le = 0.05f;
  const Scene s = furnace(rho, le);
  RadianceCacheSettings settings;
  settings.resolution = 16;
  const Cached c = buildCache(s, settings);
  const RadianceCacheStats& st = c.cache->stats();
  EXPECT_GT(st.passes, 100u);
  EXPECT_LT(st.tail_estimate, settings.tail);
  const CellMean r = innerMean(c.cache->rest(), c.cache->direct());
  const double l = le / (1 - rho);
  EXPECT_NEAR(r.mean, kPi * rho * l, 5e-3 * kPi * rho * l + kSigmas * r.se);
}

// Totals of a warm-up whose increments fall by r a pass, with Gaussian noise of sigma in each
// pass's total (and in the halves' split, which carries the same noise and no trend).
std::vector<WarmupPass> geometricPasses(double r, double sigma, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<WarmupPass> out;
  for (size_t j = 0; j < n; ++j) {
    const double total = 1000.0 * (1 - std::pow(r, double(j + 1))) + sigma * noise(rng);
    out.push_back({total, sigma * noise(rng)});
  }
  return out;
}

TEST(RadianceCache, TheWarmupTailIsAnUpperEstimateOfTheMissingBounces) {
  // Limit 1000: after n passes c r^n is missing. Over ratios and noise levels, the estimate
  // never falls below the truth by more than noise allows, nor rises far above it where the
  // decay stands above the noise.
  for (double r : {0.5, 0.8, 0.95, 0.99}) {
    for (double sigma : {0.0, 0.5, 5.0}) {
      for (uint32_t seed = 1; seed <= 5; ++seed) {
        std::vector<WarmupPass> all = geometricPasses(r, sigma, 256, seed);
        WarmupTail t;
        for (size_t n = 1; n <= all.size(); ++n) {
          t = warmupTail(std::vector<WarmupPass>(all.begin(), all.begin() + n), t);
          if (n < 12) continue;
          const double truth = std::pow(r, double(n));
          SCOPED_TRACE(::testing::Message() << "r " << r << " sigma " << sigma << " seed " << seed
                                            << " pass " << n << " estimate " << t.missing);
          // Stopping at 0.1% must mean at most 0.1% (plus the noise's own share).
          if (t.missing <= 1e-3) EXPECT_LE(truth, 1e-3 + 4 * sigma / 1000.0);
          if (sigma == 0 && n >= 24 && truth > 1e-6) EXPECT_LT(t.missing, 1.2 * truth + 1e-9);
          if (sigma == 0 && n >= 24 && truth > 1e-6) EXPECT_GT(t.missing, 0.8 * truth);
        }
      }
    }
  }
  // Nothing bounces: flat totals are done at once.
  const std::vector<WarmupPass> flat(12, WarmupPass{500.0, 0.0});
  EXPECT_EQ(warmupTail(flat, WarmupTail{}).missing, 0.0);
}

TEST(RadianceCache, AClutteredFurnaceLosesNoLightWhereReadsFail) {
  // The furnace filled with a lattice of small cubes (each a closed furnace of its own), far
  // smaller than a cell: many gathers hit a cube face whose cell's representative sits on
  // another cube behind it, so the read fails its visibility test. Those reads go on for
  // further bounces instead of bringing no light; the closed form still holds. Without the
  // continuation 24.7% of its reads were lost and the rest came out 0.56 of pi rho L.
  const float rho = 0.8f, le = 0.2f;
  Scene s = furnace(rho, le);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k) {
        const glm::vec3 lo = glm::vec3(-0.85f) + 0.3f * glm::vec3(i, j, k);
        testing::addBox(&s, lo, lo + glm::vec3(0.06f), 0, false);
      }
  RadianceCacheSettings coarse;
  coarse.resolution = 8;  // cells of 0.25 m: several cubes each
  const Cached c = buildCache(s, coarse);
  const RadianceCacheStats& st = c.cache->stats();
  EXPECT_GT(st.continued_reads, 0.02f);  // the test has teeth: reads do fail
  EXPECT_LT(st.lost_reads, 1e-3f);
  const CellMean r = innerMean(c.cache->rest(), c.cache->direct());
  const double l = le / (1 - rho);
  EXPECT_NEAR(r.mean, kPi * rho * l, 5e-3 * kPi * rho * l + kSigmas * r.se);
}

TEST(RadianceCache, IsTheSameBytesForAnyThreadCount) {
  const Scene s = testing::cornellLikeBox();
  std::vector<glm::vec3> direct[2], rest[2];
  RadianceCacheSettings coarse;
  coarse.resolution = 24;
  for (int t = 1; t <= 2; ++t) {
    const ThreadLimit limit(t);
    const Cached c = buildCache(s, coarse);
    direct[t - 1] = c.cache->direct();
    rest[t - 1] = c.cache->rest();
  }
  ASSERT_EQ(direct[0].size(), direct[1].size());
  EXPECT_TRUE(direct[0] == direct[1]);
  EXPECT_TRUE(rest[0] == rest[1]);
}

// Probes baked with the cache (`depth` 1: after one bounce; 0: at the first hit).
std::vector<ProbeBake> bakeWithCache(const Scene& s, const std::vector<glm::vec3>& at,
                                     uint32_t samples, uint32_t depth) {
  const Cached c = buildCache(s);
  BakeSettings b;
  b.samples = samples;
  b.target_error = 0;
  b.seed = 3;
  b.cache = c.cache.get();
  b.cache_depth = depth;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> out;
  EXPECT_TRUE(bakeProbes(s, *c.tracer, at, b, quiet, &out, nullptr).isOk());
  return out;
}

TEST(RadianceCache, AFurnaceProbeSeesLeOverOneMinusRho) {
  // L00 = 2 sqrt(pi) L, within the probe's standard error plus the cache's bias bound: rho x
  // (the cache's truncation 1e-3 + its cell noise, averaged over the cells a probe's bounces
  // reach: well under 0.1%).
  const float rho = 0.5f, le = 1.0f;
  const double l = le / (1 - rho), l00 = 2 * std::sqrt(kPi) * l;
  for (uint32_t depth : {0u, 1u}) {
    const auto probes =
        bakeWithCache(furnace(rho, le), {{0, 0, 0}, {0.5f, -0.3f, 0.2f}, {-0.9f, 0.9f, -0.9f}}, 16384, depth);
    for (const auto& p : probes) {
      EXPECT_NEAR(p.radiance_sh[0], l00, kSigmas * p.radiance_sh_stderr[0] + 2e-3 * l00) << depth;
      EXPECT_LT(p.radiance_sh_stderr[0], 0.002 * l00);
    }
  }
}

// The bias check (bake/cache_check.h) in a furnace, where full paths converge to
// L = le / (1 - rho): a cache cut off after one pass and one averaged pass holds a few bounces
// and reads ~30% dark, which it must find far beyond its noise; a converged cache must pass,
// and its paired standard error resolves 0.5%.
TEST(RadianceCache, TheBiasCheckFindsACacheCutShortAndPassesAConvergedOne) {
  const Scene s = furnace(0.8f, 1.0f);
  const std::vector<glm::vec3> positions = {{0, 0, 0}, {0.5f, -0.3f, 0.2f}, {-0.9f, 0.9f, -0.9f}, {0.7f, 0.7f, -0.6f}};
  RadianceCacheSettings short_settings;
  short_settings.max_passes = 1;
  short_settings.accumulate = 1;
  for (const bool cut_short : {true, false}) {
    Cached c = buildCache(s, cut_short ? short_settings : RadianceCacheSettings{});
    BakeSettings b;
    b.cache = c.cache.get();
    b.cache_depth = 1;
    CacheCheck check;
    ASSERT_TRUE(checkCacheBias(s, *c.tracer, positions, b, 4, 4096, &check).isOk());
    EXPECT_EQ(check.probes, 4u);
    EXPECT_EQ(check.paths, 4096u);
    if (cut_short) {
      EXPECT_TRUE(check.biased());
      EXPECT_LT(check.difference, -0.2);
      EXPECT_GT(std::abs(check.difference), 10 * check.standard_error);
    } else {
      EXPECT_FALSE(check.biased()) << check.difference << " +- " << check.standard_error;
      EXPECT_LT(check.standard_error, 0.01);
    }
    std::printf("bias check, cache %s: %.3f%% +- %.3f%%\n", cut_short ? "cut short" : "converged",
                100 * check.difference, 100 * check.standard_error);
  }
}

TEST(RadianceCache, AUniformSkyIsExactAndAGroundPlaneReflectsRhoPiL) {
  // No surface: nothing to cache, the sky comes straight in.
  Scene sky;
  sky.sky = glm::vec3(1.0f, 2.0f, 0.25f);
  for (const auto& p : bakeWithCache(sky, {{0, 0, 0}}, 256, 1))
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(p.radiance_sh[size_t(ch)], 2 * std::sqrt(kPi) * sky.sky[ch], 1e-5 * 2 * std::sqrt(kPi) * sky.sky[ch]);
  // A wide plane under the sky: seen from above it reflects rho L, which the cache holds as
  // "rest" (a constant sky is not sampled as a light).
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.5f)));
  const float h = 1e3f;
  s.addTriangle({-h, 0, -h}, {-h, 0, h}, {h, 0, h}, 0);
  s.addTriangle({-h, 0, -h}, {h, 0, h}, {h, 0, -h}, 0);
  s.sky = glm::vec3(1.0f);
  for (uint32_t depth : {0u, 1u}) {
    const auto p = bakeWithCache(s, {{0, 1, 0}}, 8192, depth)[0];
    const auto down = irradianceFromRadianceSh(p.radiance_sh, 0, -1, 0);
    const double se = double(p.stats.irradiance_error) * kPi;
    EXPECT_NEAR(down[0], 0.5 * kPi, kSigmas * se + 2e-3 * kPi) << depth;
  }
}

TEST(RadianceCache, NoLightComesThroughAThinWall) {
  // Two closed 2 m rooms split by a 2 cm solid wall at x = 0 (as scenes/two_rooms.gltf), a
  // ceiling light in the left one only. The floor's and ceiling's cells straddle the wall, and
  // the wall's inside shares cells and normal bins with its outer faces: before the cache split
  // cells by what sees what, the dark room's probes read ~0.1 (its light leaked), against
  // exactly 0. Both depths, probes from the wall to the far side.
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.7f)));
  s.materials.push_back(Material::lambert(glm::vec3(0.7f), glm::vec3(10.0f)));
  testing::addBox(&s, {-2, 0, -1}, {2, 2, 1}, 0, true);
  testing::addBox(&s, {-0.01f, 0, -1}, {0.01f, 2, 1}, 0, false);
  s.addTriangle({-1.3f, 1.99f, -0.3f}, {-0.7f, 1.99f, 0.3f}, {-0.7f, 1.99f, -0.3f}, 1);
  s.addTriangle({-1.3f, 1.99f, -0.3f}, {-1.3f, 1.99f, 0.3f}, {-0.7f, 1.99f, 0.3f}, 1);
  const std::vector<glm::vec3> dark = {{0.05f, 1.0f, 0.0f}, {0.2f, 0.1f, 0.9f}, {0.25f, 1.9f, -0.9f},
                                       {1.0f, 1.0f, 0.0f}};
  for (uint32_t depth : {0u, 1u})
    for (const auto& p : bakeWithCache(s, dark, 1024, depth))
      EXPECT_EQ(p.radiance_sh[0], 0.0f) << "depth " << depth;
  // The lit room is lit through the cache as without it (a sanity check that it is used).
  const auto lit = bakeWithCache(s, {{-1.0f, 1.0f, 0.0f}}, 1024, 1)[0];
  EXPECT_GT(lit.radiance_sh[0], 0.1f);
}

TEST(RadianceCache, ASlopeUnderACeilingDoesNotReadTheCeilingsDarkSide) {
  // A white furnace under a sky of 1, every face white on both sides: L = 1 wherever the sky
  // is seen through any number of bounces, so every cell a lit point reads holds E = pi. Above
  // the ceiling lies a closed void (its inside is exactly dark), and under it a slope 14
  // degrees off horizontal rises to touch it: the slope's top face shares the normal bin and
  // the cells of the void's floor (+y). Before lookups checked their plane against the
  // representative's normal and at 0.2% of a cell, within 5% of a cell along the slope's own
  // normal, the slope read the void (shared zdm2: probes under such a ceiling up to 7% dark).
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(1.0f)));
  s.materials.back().double_sided = true;
  s.sky = glm::vec3(1.0f);
  testing::addBox(&s, {-2, 2, -2}, {2, 2.2f, 2}, 0, false);  // the void, closed
  const float y0 = 2.0f - 1.6f * std::tan(float(kPi) * 14 / 180), y1 = 1.9995f;
  s.addTriangle({-0.8f, y0, -1}, {-0.8f, y0, 1}, {0.8f, y1, 1}, 0);
  s.addTriangle({-0.8f, y0, -1}, {0.8f, y1, 1}, {0.8f, y1, -1}, 0);
  RadianceCacheSettings settings;
  settings.resolution = 4;  // cells of 1 m: the slope's top shares the void floor's cells
  const Cached c = buildCache(s, settings);
  const glm::vec3 n = glm::normalize(glm::cross(glm::vec3(0, 0, 1), glm::vec3(1.6f, y1 - y0, 0)));
  ASSERT_GT(n.y, 0.95f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  size_t reads = 0;
  for (int i = 0; i < 4000; ++i) {
    // Not the last 1%, within the visibility rays' lift (1 mm) of the void's floor.
    const float t = 0.99f * u(rng), z = 2 * u(rng) - 1;
    const glm::vec3 x(-0.8f + 1.6f * t, y0 + (y1 - y0) * t, z);
    glm::vec3 direct, rest;
    if (!c.cache->lookup(x, n, &direct, &rest)) continue;  // the path goes on: no bias
    ++reads;
    EXPECT_GT(direct.y + rest.y, 0.5 * kPi) << "at " << x.x << " " << x.y << " " << x.z;
  }
  EXPECT_GT(reads, 100u);  // the slope's own cells are read
}

TEST(RadianceCache, AnEmissiveQuadIsSeenExactlyAsWithoutIt) {
  // A 1 x 1 emitter of radiance 2 at 1 m above the probe, nothing else: E(+y) = 2 x its
  // projected solid angle; the cache holds nothing (no surface reflects).
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.0f), glm::vec3(2.0f)));
  s.addTriangle({-0.5f, 1, -0.5f}, {0.5f, 1, 0.5f}, {0.5f, 1, -0.5f}, 0);
  s.addTriangle({-0.5f, 1, -0.5f}, {-0.5f, 1, 0.5f}, {0.5f, 1, 0.5f}, 0);
  const double exact = 2 * testing::rectangleProjectedSolidAngle(1, 1, 1);
  for (uint32_t depth : {0u, 1u}) {
    const auto p = bakeWithCache(s, {{0, 0, 0}}, 4096, depth)[0];
    const auto up = irradianceFromRadianceSh(p.radiance_sh, 0, 1, 0);
    // L2 of a small quad overhead: the band limit is part of the expectation; compare with
    // the bake without the cache instead, at its standard error.
    BakeSettings b;
    b.samples = 4096;
    b.target_error = 0;
    b.seed = 3;
    std::unique_ptr<RayTracer> tracer;
    ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
    Reporter quiet(Reporter::Mode::kQuiet);
    std::vector<ProbeBake> plain;
    ASSERT_TRUE(bakeProbes(s, *tracer, {{0, 0, 0}}, b, quiet, &plain, nullptr).isOk());
    const auto up_plain = irradianceFromRadianceSh(plain[0].radiance_sh, 0, 1, 0);
    EXPECT_NEAR(up[0], up_plain[0], 1e-5 * exact) << depth;
    EXPECT_GT(exact, 0);
  }
}

// A closed 2 x 2 x 2 m box (albedo 0.7, sky black) with a 0.5 m square hole in its ceiling and
// a sun through it: the only light in the box is a sunlit floor patch with hard edges, about 40
// times brighter than the floor beside it.
Scene sunThroughAHole() {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.7f)));
  testing::addBox(&s, {-1, 0, -1}, {1, 2, 1}, 0, true);
  // The ceiling (y = 2, the box's +y face) again without the hole: remove the two triangles
  // addBox made for it and add four quads around [-0.25, 0.25]^2, facing down.
  Scene holed;
  holed.materials = s.materials;
  auto quad = [&](float x0, float x1, float z0, float z1) {
    holed.addTriangle({x0, 2, z0}, {x1, 2, z1}, {x1, 2, z0}, 0);
    holed.addTriangle({x0, 2, z0}, {x0, 2, z1}, {x1, 2, z1}, 0);
  };
  const float h = 0.25f;
  quad(-1, 1, -1, -h);
  quad(-1, 1, h, 1);
  quad(-1, -h, -h, h);
  quad(h, 1, -h, h);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3& tri = s.triangles[t];
    const glm::vec3 a = s.vertices[tri.x], b = s.vertices[tri.y], c = s.vertices[tri.z];
    if (a.y == 2 && b.y == 2 && c.y == 2) continue;  // the old ceiling
    holed.addTriangle(a, b, c, 0);
  }
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = glm::normalize(glm::vec3(0.15f, -1.0f, 0.1f));
  sun.intensity = glm::vec3(10.0f);
  holed.lights.push_back(sun);
  return holed;
}

// The cache beside and far from a sunlit patch, at the default cell size: probes baked through
// caches of 4 seeds and with full paths, at equal paths. A cache's error is shared by every
// probe that reads it, so one seed's error is not a bias but the cache's own noise, which no
// number of probe paths averages away. Two checks: the mean over the seeds is within 3
// standard errors of full paths at every axis of every point (its error: the seeds' spread and
// the full bake's); and the seeds' spread, averaged over the points and axes, is at most 1% of
// each point's peak. With the punctual lights in the cells (before they were read at each read
// point) that spread was 1.97%, and single seeds were up to 9% of the peak off.
TEST(RadianceCache, ASunlitPatchThroughAHoleHasNoBiasBesideItOrFarFromIt) {
  const Scene s = sunThroughAHole();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  // The patch is about [-0.05, 0.55] x [-0.05, 0.45] on the floor.
  const std::vector<glm::vec3> at = {{0.25f, 0.15f, 0.2f},   {-0.2f, 0.15f, 0.2f},   {0.25f, 0.15f, -0.3f},
                                     {0.8f, 0.15f, 0.8f},    {-0.85f, 0.15f, -0.85f}, {-0.85f, 1.85f, 0.85f},
                                     {0.0f, 1.0f, -0.85f},   {0.25f, 1.0f, 0.2f}};
  const std::vector<glm::vec3> axes = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  BakeSettings b;
  b.samples = 65536;
  b.target_error = 0;
  b.seed = 5;
  b.irradiance_normals = &axes;
  b.cache_depth = 1;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> full;
  ASSERT_TRUE(bakeProbes(s, *tracer, at, b, quiet, &full, nullptr).isOk());
  // 8 caches: one cache's noise is mostly a shift of the whole box's rest, one draw a cache,
  // so fewer would not measure it (4 gave 0.56% where 16 give 0.93%, before the settled start).
  constexpr int kSeeds = 8;
  std::vector<std::vector<ProbeBake>> cached(kSeeds);
  for (int seed = 0; seed < kSeeds; ++seed) {
    RadianceCacheSettings cs;
    cs.seed = uint64_t(seed + 1);
    std::unique_ptr<RadianceCache> cache;
    ASSERT_TRUE(RadianceCache::build(s, *tracer, BakeSettings{}, cs, &cache).isOk());
    BakeSettings bc = b;
    bc.cache = cache.get();
    ASSERT_TRUE(bakeProbes(s, *tracer, at, bc, quiet, &cached[size_t(seed)], nullptr).isOk());
  }
  double worst = 0, worst_z = 0, spread_sum = 0;
  int spread_n = 0;
  for (size_t i = 0; i < at.size(); ++i) {
    float peak = 0;
    for (const glm::vec3& e : full[i].irradiance) peak = std::max(peak, e.x);
    ASSERT_GT(peak, 0);
    for (size_t k = 0; k < axes.size(); ++k) {
      double sum = 0, sq = 0;
      for (const auto& c : cached) {
        sum += c[i].irradiance[k].x;
        sq += double(c[i].irradiance[k].x) * c[i].irradiance[k].x;
      }
      const double mean = sum / kSeeds;
      const double spread2 = std::max(0.0, (sq - kSeeds * mean * mean) / (kSeeds - 1)) / kSeeds;
      const double se = std::sqrt(spread2 + double(full[i].irradiance_stderr[k].x) * full[i].irradiance_stderr[k].x);
      const double d = mean - full[i].irradiance[k].x;
      worst = std::max(worst, std::abs(d) / peak);
      worst_z = std::max(worst_z, std::abs(d) / se);
      EXPECT_LE(std::abs(d), 3 * se) << "point " << i << " axis " << k << ": cached (mean of " << kSeeds
                                      << " caches) " << mean << ", full " << full[i].irradiance[k].x << " ("
                                      << 100 * d / peak << "% of the peak)";
      spread_sum += std::sqrt(spread2 * kSeeds) / peak;
      ++spread_n;
    }
  }
  const double spread = spread_sum / spread_n;
  // 0.92% with 8 passes from the warm-up's last pass, 0.52% now.
  EXPECT_LE(spread, 0.007) << "the caches' own noise, shared by every probe that reads them";
  std::printf("sunlit patch: the caches' mean at most %.2f%% of the peak from full paths (%.2f standard "
              "errors); one cache's noise %.2f%% of the peak on average\n",
              100 * worst, worst_z, 100 * spread);
}

}  // namespace
}  // namespace probebake
