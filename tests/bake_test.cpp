// SPDX-License-Identifier: AGPL-3.0-or-later
// The bake against closed forms. Tolerances are multiples of the estimator's own standard
// error (seeds are fixed, so each test is deterministic; 4.5 sigma keeps every one of the
// few hundred comparisons clear of chance while still failing on any real bias).
#include <gtest/gtest.h>

#include <cmath>

#include "bake/bake.h"
#include "bake/lights.h"
#include "core/sampling.h"
#include "core/parallel.h"
#include "import/gltf_import.h"
#include "probebake/constants.h"
#include "scene_builder.h"
#include "test_util.h"

namespace probebake {
namespace {

constexpr double kSigmas = 4.5;

struct Baked {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  std::vector<ProbeBake> probes;
};

Baked bake(Scene scene, const std::vector<glm::vec3>& positions, uint32_t samples,
           uint64_t seed = 7, bool next_event = true) {
  Baked b;
  b.scene = std::move(scene);
  EXPECT_TRUE(RayTracer::build(b.scene, &b.tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  BakeSettings s;
  s.samples = samples;
  s.target_error = 0;  // fixed count: these tests derive tolerances from it
  s.seed = seed;
  s.estimator = next_event ? Estimator::kMis : Estimator::kLowDiscrepancy;
  const Status st = bakeProbes(b.scene, *b.tracer, positions, s, quiet, &b.probes, nullptr);
  EXPECT_TRUE(st.isOk()) << st.message();
  return b;
}

Scene loadScene(const std::string& name) {
  Scene scene;
  Reporter quiet(Reporter::Mode::kQuiet);
  const Status s = importGltf(testing::sourcePath("scenes/" + name), {}, quiet, &scene);
  EXPECT_TRUE(s.isOk()) << s.message();
  return scene;
}

// Expects every coefficient of `p` within kSigmas standard errors of `expected`.
void expectCoefficients(const ProbeBake& p, const ShRgb& expected, const std::string& what) {
  for (int k = 0; k < kShFloats; ++k) {
    const double se = p.radiance_sh_stderr[size_t(k)];
    // A floor of 1e-6 relative covers float rounding where the estimator has no variance.
    const double tol = kSigmas * se + 1e-6 * std::abs(expected[size_t(k)]) + 1e-7;
    EXPECT_NEAR(p.radiance_sh[size_t(k)], expected[size_t(k)], tol)
        << what << ": coefficient " << k / 3 << " channel " << k % 3 << " (stderr " << se << ")";
  }
}

TEST(Bake, FurnaceBoxRadianceIsEmissionOverOneMinusAlbedo) {
  // Closed box, albedo 0.5, emission 1 cd/m^2, double-sided: L = Le / (1 - albedo) = 2
  // everywhere inside, so L00 = 2 sqrt(pi) L and every other coefficient is 0.
  const std::vector<glm::vec3> positions = {{0, 0, 0}, {0.5f, -0.3f, 0.2f}, {-0.9f, 0.9f, -0.9f}};
  const Baked b = bake(loadScene("furnace_box.gltf"), positions, 16384);
  const double radiance = 1.0 / (1.0 - 0.5);
  ShRgb expected{};
  for (int c = 0; c < 3; ++c) expected[size_t(c)] = float(2 * std::sqrt(kPi) * radiance);
  for (size_t i = 0; i < positions.size(); ++i) {
    expectCoefficients(b.probes[i], expected, "probe " + std::to_string(i));
    // The test has teeth: the L00 error bar is well below a 2% bias.
    EXPECT_LT(b.probes[i].radiance_sh_stderr[0], 0.005 * expected[0]);
    const auto e = irradianceFromRadianceSh(b.probes[i].radiance_sh, 0, 1, 0);
    const double e_se = double(b.probes[i].stats.irradiance_error) * kPi * radiance;
    EXPECT_NEAR(e[1], kPi * radiance, kSigmas * e_se + 1e-6);
  }
}

TEST(Bake, UniformSkyGivesL00OfTwoRootPiTimesRadiance) {
  Scene empty;
  empty.sky = glm::vec3(1.0f, 2.0f, 0.25f);
  const Baked b = bake(std::move(empty), {{0, 0, 0}, {10, -3, 2}}, 2048);
  ShRgb expected{};
  for (int c = 0; c < 3; ++c) expected[size_t(c)] = float(2 * std::sqrt(kPi) * b.scene.sky[c]);
  for (const auto& p : b.probes) {
    // Every sample sees the same radiance: L00 is exact up to float rounding.
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(p.radiance_sh[size_t(c)], expected[size_t(c)], 1e-5 * expected[size_t(c)]);
    expectCoefficients(p, expected, "uniform sky");
  }
}

TEST(Bake, GroundPlaneUnderUniformSkyGivesRhoPiLFromBelow) {
  // A large single-sided plane (albedo 0.5) at y = 0 under a uniform sky L = 1: a probe
  // just above it sees the sky above (E_up = pi L) and the plane's radiance rho L below
  // (E_down = rho pi L), up to the sliver of sky beyond the plane's edge.
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.5f), glm::vec3(0.0f)));
  const float h = 1e4f;
  s.addTriangle({-h, 0, -h}, {-h, 0, h}, {h, 0, h}, 0);
  s.addTriangle({-h, 0, -h}, {h, 0, h}, {h, 0, -h}, 0);
  s.sky = glm::vec3(1.0f);
  const Baked b = bake(std::move(s), {{0, 1, 0}}, 8192);
  const auto& p = b.probes[0];
  const auto up = irradianceFromRadianceSh(p.radiance_sh, 0, 1, 0);
  const auto down = irradianceFromRadianceSh(p.radiance_sh, 0, -1, 0);
  // The clamped cosine has no odd bands above 1, so the L2 reconstruction of this
  // hemispherical step is exact: E(+y) = pi L, E(-y) = rho pi L.
  const double e_up = kPi * 1.0, e_down = kPi * 0.5;
  const double se = double(p.stats.irradiance_error) * std::max(e_up, e_down);
  EXPECT_NEAR(up[0], e_up, kSigmas * se);
  EXPECT_NEAR(down[0], e_down, kSigmas * se);
}

TEST(Bake, PointLightIsProjectedExactlyWithInverseSquareFalloff) {
  // 1 cd at 1 m above the probe: E_perp = 1 lux, so L_i = Y_i(+y) exactly (one shadow ray).
  // 4 cd at 2 m gives the same. The L2 reconstruction of a delta overshoots the true clamped
  // cosine: E(+y) = sum_l A_l (2l+1)/(4pi) = 1/4 + 1/2 + 5/16 = 1.0625 lux, not 1.
  for (auto [intensity, height] : {std::pair{1.0f, 1.0f}, std::pair{4.0f, 2.0f}}) {
    Scene s;
    PunctualLight l;
    l.position = {0, height, 0};
    l.intensity = glm::vec3(intensity);
    s.lights.push_back(l);
    const Baked b = bake(std::move(s), {{0, 0, 0}}, 16);
    const auto y = shBasis<double>(0, 1, 0);
    for (int i = 0; i < kShCoefficients; ++i)
      EXPECT_NEAR(b.probes[0].radiance_sh[size_t(i * 3)], y[size_t(i)], 1e-6) << i;
    EXPECT_NEAR(irradianceFromRadianceSh(b.probes[0].radiance_sh, 0, 1, 0)[0], 1.0625, 1e-5);
  }
}

TEST(Bake, DirectionalLightGivesTheExactShOfADelta) {
  Scene s;
  PunctualLight l;
  l.type = PunctualLight::Type::kDirectional;
  l.direction = {0, -1, 0};  // shining down
  l.intensity = {1.0f, 0.5f, 2.0f};  // lux
  s.lights.push_back(l);
  // A blocker between the second probe and the sun.
  s.materials.push_back({});
  s.addTriangle({9, 5, -1}, {9, 5, 1}, {11, 5, 0}, 0);
  const Baked b = bake(std::move(s), {{0, 0, 0}, {10, 0, 0}}, 16);
  const auto y = shBasis<double>(0, 1, 0);
  for (int i = 0; i < kShCoefficients; ++i)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(b.probes[0].radiance_sh[size_t(i * 3 + c)], l.intensity[c] * y[size_t(i)], 1e-6);
      EXPECT_EQ(b.probes[1].radiance_sh[size_t(i * 3 + c)], 0.0f) << "shadowed probe lit";
    }
}

// A floor of albedo 0.5, 2000 x 2000 around the origin, and one light over it.
Scene floorUnder(const PunctualLight& light) {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.5f)));
  const float r = 1000.0f;
  s.addTriangle({-r, 0, -r}, {-r, 0, r}, {r, 0, r}, 0);  // normal +y
  s.addTriangle({-r, 0, -r}, {r, 0, r}, {r, 0, -r}, 0);
  s.lights.push_back(light);
  s.light_bake = {light.bake};
  return s;
}

TEST(Bake, AnIndirectLightIsAllOfItMinusItsExactDirectPart) {
  // For a point light, a spot and a sun over a floor: the same paths (same seed) baked with
  // the light `all` and `indirect` differ by exactly the light's direct lobe at the probe, and
  // the indirect probe holds no lobe. The probe sees the light directly and its floor below.
  PunctualLight point;
  point.position = {0.3f, 1.5f, 0};
  point.intensity = glm::vec3(2.0f);
  PunctualLight spot = point;
  spot.type = PunctualLight::Type::kSpot;
  spot.direction = {0, -1, 0};
  spot.cos_inner = 0.9f;
  spot.cos_outer = 0.5f;
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = glm::normalize(glm::vec3(-0.5f, -1.0f, 0.2f));
  sun.intensity = {3.0f, 2.0f, 1.0f};
  for (const PunctualLight& light : {point, spot, sun}) {
    const glm::vec3 at(0, 0.5f, 0);
    PunctualLight indirect = light;
    indirect.bake = LightBake::kIndirect;
    const Baked all = bake(floorUnder(light), {at}, 256);
    const Baked bounced = bake(floorUnder(indirect), {at}, 256);
    ASSERT_EQ(all.probes[0].lobes.size(), 1u);
    EXPECT_TRUE(bounced.probes[0].lobes.empty());
    glm::vec3 wl;
    float dist;
    const glm::vec3 e = punctualIlluminance(light, at, &wl, &dist);
    ASSERT_GT(e.x, 0.1f);
    const auto y = shBasis<double>(wl.x, wl.y, wl.z);
    for (int i = 0; i < kShCoefficients; ++i)
      for (int c = 0; c < 3; ++c) {
        const size_t k = size_t(i * 3 + c);
        const double lobe = double(e[c]) * y[size_t(i)];
        EXPECT_NEAR(all.probes[0].radiance_sh[k] - bounced.probes[0].radiance_sh[k], lobe,
                    1e-5 * std::max(1.0, std::abs(lobe)) + 2e-6 * std::abs(all.probes[0].radiance_sh[k]))
            << int(light.type) << " coefficient " << i << " channel " << c;
        EXPECT_EQ(all.probes[0].radiance_sh_stderr[k], bounced.probes[0].radiance_sh_stderr[k]);
      }
    EXPECT_GT(irradianceFromRadianceSh(bounced.probes[0].radiance_sh, 0, -1, 0)[0], 0.01)
        << "the floor's bounced light is kept";
  }
}

TEST(Bake, AnIndirectSunOverAFloorIsTheFloorsLightAlone) {
  // Closed form: a sun of E lux at 30 degrees from the zenith over an (effectively infinite)
  // floor of albedo rho gives the floor radiance L = rho E cos30 / pi; a probe above it sees L
  // over its lower hemisphere and nothing above: E(-y) = pi L, E(+-x) = pi L / 2, E(+y) = 0.
  // (A hemisphere of constant radiance has no bands 2, 4, ... and the cosine kernel no odd
  // bands above 1: the L2 reading is exact.)
  PunctualLight sun;
  sun.type = PunctualLight::Type::kDirectional;
  sun.direction = glm::vec3(-0.5f, -std::sqrt(3.0f) / 2, 0);
  sun.intensity = glm::vec3(2.0f);
  sun.bake = LightBake::kIndirect;
  const Baked b = bake(floorUnder(sun), {{0, 0.5f, 0}}, 32768);
  const ProbeBake& p = b.probes[0];
  const double pi_l = 0.5 * 2.0 * std::sqrt(3.0) / 2;
  const double se = double(p.stats.irradiance_error) * pi_l;
  EXPECT_GT(se, 0.0);
  EXPECT_NEAR(irradianceFromRadianceSh(p.radiance_sh, 0, -1, 0)[0], pi_l, kSigmas * se);
  EXPECT_NEAR(irradianceFromRadianceSh(p.radiance_sh, 1, 0, 0)[0], pi_l / 2, kSigmas * se);
  EXPECT_NEAR(irradianceFromRadianceSh(p.radiance_sh, -1, 0, 0)[0], pi_l / 2, kSigmas * se);
  EXPECT_NEAR(irradianceFromRadianceSh(p.radiance_sh, 0, 1, 0)[0], 0.0, kSigmas * se);
  EXPECT_LT(se, 0.01 * pi_l);  // tight enough to tell the sun's 1.73 lux from above apart
}

TEST(Bake, SpotConeFalloffFollowsKhrLightsPunctual) {
  // Spot at the origin shining along -y, inner 10 deg, outer 30 deg. Probes 1 m away at 0,
  // 20 and 40 degrees off axis get 1, ((cos20 - cos30)/(cos10 - cos30))^2 and 0 lux.
  Scene s;
  PunctualLight l;
  l.type = PunctualLight::Type::kSpot;
  l.direction = {0, -1, 0};
  l.intensity = glm::vec3(1.0f);
  l.cos_inner = std::cos(10 * float(kPi) / 180);
  l.cos_outer = std::cos(30 * float(kPi) / 180);
  s.lights.push_back(l);
  std::vector<glm::vec3> at;
  for (float deg : {0.0f, 20.0f, 40.0f}) {
    const float a = deg * float(kPi) / 180;
    at.push_back({std::sin(a), -std::cos(a), 0});
  }
  const Baked b = bake(std::move(s), at, 16);
  const double ramp = (std::cos(20 * kPi / 180) - std::cos(30 * kPi / 180)) /
                      (std::cos(10 * kPi / 180) - std::cos(30 * kPi / 180));
  const double expected[3] = {1.0, ramp * ramp, 0.0};
  for (int p = 0; p < 3; ++p)  // L00 = E_perp Y00
    EXPECT_NEAR(b.probes[size_t(p)].radiance_sh[0], expected[p] * 0.282094791773878, 1e-6) << p;
}

TEST(Bake, EmissiveQuadMatchesSolidAngleAndFormFactorWithAndWithoutLightSampling) {
  // A 0.6 x 0.4 single-sided quad of radiance 3 cd/m^2 facing down, 0.5 m above the probe.
  // L00 = Le Y00 Omega; the +y linear coefficient = Le c1 (pi F).
  const double a = 0.6, bw = 0.4, h = 0.5, le = 3.0;
  auto make = [&] {
    Scene s;
    s.materials.push_back(Material::lambert(glm::vec3(0.0f), glm::vec3(float(le))));
    const float x = float(a / 2), z = float(bw / 2), y = float(h);
    s.addTriangle({-x, y, -z}, {x, y, -z}, {x, y, z}, 0);  // normal -y: faces the probe
    s.addTriangle({-x, y, -z}, {x, y, z}, {-x, y, z}, 0);
    return s;
  };
  const double l00 = le * 0.282094791773878 * testing::rectangleSolidAngle(a, bw, h);
  const double l1y = le * 0.488602511902919921 * testing::rectangleProjectedSolidAngle(a, bw, h);
  for (bool nee : {true, false}) {
    const Baked b = bake(make(), {{0, 0, 0}}, 20000, 11, nee);
    const auto& p = b.probes[0];
    EXPECT_NEAR(p.radiance_sh[0], l00, kSigmas * p.radiance_sh_stderr[0]) << "nee " << nee;
    EXPECT_NEAR(p.radiance_sh[3], l1y, kSigmas * p.radiance_sh_stderr[3]) << "nee " << nee;
    // Error bars small enough that the test has teeth (plain MC hits the quad 6% of the time).
    EXPECT_LT(p.radiance_sh_stderr[0], (nee ? 0.005 : 0.04) * l00) << "nee " << nee;
  }
}

// Many lights: a 4 x 4 grid of closed 2 x 2 x 2 m rooms with black walls, each lit by its own
// 0.5 x 0.5 m ceiling panel of radiance 10 (32 emissive triangles: the spatial light table).
// A probe 1 m under its room's panel sees that panel alone: L00 and the +y coefficient are the
// solid-angle and form-factor closed forms, and the spatial table must get there with error
// bars several times smaller than power alone would (15 of 16 samples wasted on dark rooms).
Scene manyRooms() {
  Scene s;
  s.materials.push_back(Material::lambert(glm::vec3(0.0f)));
  s.materials.push_back(Material::lambert(glm::vec3(0.0f), glm::vec3(10.0f)));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const float x0 = 2.0f * float(i), z0 = 2.0f * float(j);
      testing::addBox(&s, {x0, 0, z0}, {x0 + 2, 2, z0 + 2}, 0, true);
      const float cx = x0 + 1, cz = z0 + 1, y = 1.99f, h = 0.25f;
      s.addTriangle({cx - h, y, cz - h}, {cx + h, y, cz - h}, {cx + h, y, cz + h}, 1);
      s.addTriangle({cx - h, y, cz - h}, {cx + h, y, cz + h}, {cx - h, y, cz + h}, 1);
    }
  return s;
}

TEST(Bake, ManyRoomsEachLitByItsPanelMatchTheClosedForm) {
  const std::vector<glm::vec3> at = {{1, 0.99f, 1}, {5, 0.99f, 3}, {7, 0.99f, 7}};
  const Baked b = bake(manyRooms(), at, 4096, 5);
  EXPECT_TRUE(EmitterTable(b.scene, *b.tracer).spatial());
  const double a = 0.5, h = 1.0, le = 10.0;
  const double l00 = le * 0.282094791773878 * testing::rectangleSolidAngle(a, a, h);
  const double l1y = le * 0.488602511902919921 * testing::rectangleProjectedSolidAngle(a, a, h);
  for (size_t i = 0; i < at.size(); ++i) {
    const auto& p = b.probes[i];
    EXPECT_NEAR(p.radiance_sh[0], l00, kSigmas * p.radiance_sh_stderr[0]) << "probe " << i;
    EXPECT_NEAR(p.radiance_sh[3], l1y, kSigmas * p.radiance_sh_stderr[3]) << "probe " << i;
    // With power alone, 1 light sample in 16 finds the room's panel; with the grid, most do.
    EXPECT_LT(p.radiance_sh_stderr[0], 0.01 * l00) << "probe " << i;
  }
}

TEST(Bake, SpatialLightTableDensityIsTheDensityItSamples) {
  Scene s = manyRooms();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(s, &tracer).isOk());
  const EmitterTable table(s, *tracer);
  ASSERT_TRUE(table.spatial());
  Rng rng = probeStream(3, 0);
  for (int k = 0; k < 2000; ++k) {
    const glm::vec3 from(8 * rng.next(), 0.1f + 1.8f * rng.next(), 8 * rng.next());
    const EmitterTable::Sample e = table.sample(from, rng.next(), rng.next(), rng.next());
    const glm::vec3 d = e.point - from;
    const glm::vec3& n = s.normals[e.triangle];
    const float d2 = glm::dot(d, d), cos_y = std::abs(glm::dot(n, d)) / std::sqrt(d2);
    ASSERT_GT(e.pdf_area, 0.0f);
    EXPECT_NEAR(table.pdfSolidAngle(e.triangle, from, e.point, n), e.pdf_area * d2 / cos_y,
                1e-4f * e.pdf_area * d2 / cos_y);
  }
  // Every emitter keeps a non-zero density from everywhere (the power share's floor).
  for (uint32_t t = 0; t < s.triangles.size(); ++t)
    if (s.materials[s.triangle_material[t]].emission.x > 0)
      EXPECT_GT(table.pdfSolidAngle(t, {1, 1, 1}, s.vertices[s.triangles[t].x] * 0.5f +
                                                     s.vertices[s.triangles[t].y] * 0.5f,
                                    s.normals[t]), 0.0f);
}

TEST(Bake, LightSamplingReducesNoiseOnASmallEmitter) {
  // Same estimand, far fewer paths find a small light by chance: the NEE+MIS error bar must
  // be several times smaller at equal samples (this is what the option is for).
  const Scene cornell = [] {
    Scene s;
    Reporter quiet(Reporter::Mode::kQuiet);
    EXPECT_TRUE(importGltf(testing::sourcePath("scenes/cornell_box.gltf"), {}, quiet, &s).isOk());
    return s;
  }();
  const Baked mis = bake(cornell, {{0, 0.3f, 0.1f}}, 1024, 3, true);
  const Baked plain = bake(cornell, {{0, 0.3f, 0.1f}}, 1024, 3, false);
  EXPECT_LT(mis.probes[0].stats.irradiance_error * 3, plain.probes[0].stats.irradiance_error);
}

TEST(Bake, AdaptiveSamplingStopsEachProbeAtTheTargetError) {
  Scene scene = loadScene("cornell_box.gltf");
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(scene, &tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  BakeSettings s;
  s.target_error = 0.02f;
  s.min_samples = 128;
  s.max_samples = 8192;
  const std::vector<glm::vec3> positions = {{0, 0.5f, 0}, {0, 0.3f, 0.2f}, {0.2f, 0.1f, 0.25f}};
  std::vector<ProbeBake> out;
  ASSERT_TRUE(bakeProbes(scene, *tracer, positions, s, quiet, &out, nullptr).isOk());
  uint32_t fewest = UINT32_MAX, most = 0;
  for (const auto& p : out) {
    EXPECT_GE(p.stats.samples, s.min_samples);
    EXPECT_LE(p.stats.samples, s.max_samples);
    if (p.stats.samples < s.max_samples) EXPECT_LE(p.stats.irradiance_error, s.target_error);
    fewest = std::min(fewest, p.stats.samples);
    most = std::max(most, p.stats.samples);
  }
  EXPECT_LT(fewest, most) << "every probe took the same count: nothing adapted";
  // Deterministic for any thread count, like the fixed-count bake.
  const ThreadLimit one(1);
  std::vector<ProbeBake> again;
  ASSERT_TRUE(bakeProbes(scene, *tracer, positions, s, quiet, &again, nullptr).isOk());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].radiance_sh, again[i].radiance_sh);
    EXPECT_EQ(out[i].stats.samples, again[i].stats.samples);
  }
}

TEST(Bake, TheNoiseTargetBoundsTheAxisIrradianceErrorAgainstALongBake) {
  // The promise (lib/bake/bake.h, BakeSettings): a probe that stops before the cap has, at each of
  // the 6 axis normals, a luminance irradiance standard error of at most the target times its
  // brightest axis, so the RMS error over probes and axes, relative to each probe's brightest
  // axis, is at most the target. Checked against the same probes baked with 65536 paths and
  // another seed (their own error, ~0.3%, is counted in). The estimate is the plain Monte
  // Carlo formula; the probe's directions are randomised quasi-Monte Carlo, whose error is
  // lower, so the rule errs on the safe side (measured against Cycles at the shared points,
  // a 1% target gives 0.46% RMS).
  const Scene scene = loadScene("cornell_box.gltf");
  std::vector<glm::vec3> positions;
  for (int i = 0; i < 16; ++i)
    positions.push_back({-0.2f + 0.4f * float(i % 4) / 3, 0.1f + 0.12f * float(i / 4), 0.21f});  // in front of the blocks
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(scene, &tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  BakeSettings s;
  s.target_error = 0.03f;
  s.min_samples = 128;
  s.max_samples = 65536;
  std::vector<ProbeBake> adaptive;
  ASSERT_TRUE(bakeProbes(scene, *tracer, positions, s, quiet, &adaptive, nullptr).isOk());
  const Baked truth = bake(scene, positions, 65536, /*seed=*/99);
  double sum_sq = 0, truth_sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    ASSERT_LT(adaptive[i].stats.samples, s.max_samples) << "probe " << i << " reached the cap";
    double e[6], t[6], peak = 0;
    for (int a = 0; a < 6; ++a) {
      const auto& d = kAxisNormals[a];
      const auto ea = irradianceFromRadianceSh(adaptive[i].radiance_sh, d[0], d[1], d[2]);
      const auto ta = irradianceFromRadianceSh(truth.probes[i].radiance_sh, d[0], d[1], d[2]);
      e[a] = luminance<double>(ea[0], ea[1], ea[2]);
      t[a] = luminance<double>(ta[0], ta[1], ta[2]);
      peak = std::max(peak, t[a]);
    }
    for (int a = 0; a < 6; ++a, ++n) sum_sq += (e[a] - t[a]) * (e[a] - t[a]) / (peak * peak);
    const double truth_se = truth.probes[i].stats.irradiance_error;
    truth_sq += 6 * truth_se * truth_se;
  }
  const double rms = std::sqrt(sum_sq / double(n)), truth_rms = std::sqrt(truth_sq / double(n));
  std::printf("noise target %.3f: RMS axis error %.4f against the long bake (its own ~%.4f)\n",
              double(s.target_error), rms, truth_rms);
  EXPECT_LE(rms, std::hypot(double(s.target_error), truth_rms));
  // And the test has teeth: the error is not zero (the probes did stop early).
  EXPECT_GT(rms, 0.02 * double(s.target_error));
}

TEST(Bake, ResultIsIdenticalForOneAndTwoThreads) {
  const Scene scene = loadScene("cornell_box.gltf");
  std::vector<glm::vec3> positions;
  for (int i = 0; i < 12; ++i) positions.push_back({-0.2f + 0.035f * float(i), 0.3f, 0.05f});
  std::vector<ProbeBake> results[2];
  for (int threads : {1, 2}) {
    const ThreadLimit limit(threads);
    const Baked b = bake(scene, positions, 256);
    results[threads - 1] = b.probes;
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    EXPECT_EQ(results[0][i].radiance_sh, results[1][i].radiance_sh) << "probe " << i;
    EXPECT_EQ(results[0][i].stats.irradiance_error, results[1][i].stats.irradiance_error);
  }
}

TEST(Bake, DifferentSeedsGiveDifferentEstimates) {
  // Guards against a stream derivation that ignores the seed.
  const Scene scene = loadScene("cornell_box.gltf");
  const Baked a = bake(scene, {{0, 0.3f, 0}}, 64, 1);
  const Baked b = bake(scene, {{0, 0.3f, 0}}, 64, 2);
  EXPECT_NE(a.probes[0].radiance_sh, b.probes[0].radiance_sh);
}

TEST(Bake, NonFiniteProbeIsRefusedBeforeAnyRayIsTraced) {
  Scene empty;
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(empty, &tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> out;
  const Status s = bakeProbes(empty, *tracer, {{0, NAN, 0}}, BakeSettings{}, quiet, &out, nullptr);
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
}

// The MIS weight of an emitter seen edge-on from a million units away (a light density of
// 1e19, whose square is beyond float): the weights stay in [0, 1] and sum to 1, so a probe
// far outside a scene bakes finite SH (they were NaN, and the file was refused as if the
// scene's lights were too bright).
TEST(Bake, ThePowerHeuristicHoldsWhereTheSquaresLeaveFloat) {
  for (const float big : {1e19f, 1e30f, INFINITY}) {
    const float light = powerHeuristic(big, 0.0796f), sphere = powerHeuristic(0.0796f, big);
    EXPECT_TRUE(std::isfinite(light) && std::isfinite(sphere)) << big;
    EXPECT_NEAR(light, 1.0f, 1e-6f) << big;
    EXPECT_NEAR(light + sphere, 1.0f, 1e-6f) << big;
  }
  EXPECT_NEAR(powerHeuristic(3e19f, 3e19f), 0.5f, 1e-6f);
  EXPECT_EQ(powerHeuristic(2.0f, 1.0f), 4.0f / 5.0f);  // in range: the plain form, bit for bit
  EXPECT_EQ(powerHeuristic(0.0f, 0.0f), 0.0f);
}

}  // namespace
}  // namespace probebake
