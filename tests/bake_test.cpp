// The bake against closed forms. Tolerances are multiples of the estimator's own standard
// error (seeds are fixed, so each test is deterministic; 4.5 sigma keeps every one of the
// few hundred comparisons clear of chance while still failing on any real bias).
#include <gtest/gtest.h>

#include <cmath>
#include <tbb/global_control.h>

#include "bake.h"
#include "gltf_import.h"
#include "test_util.h"

namespace probebake {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSigmas = 4.5;

struct Baked {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  std::vector<ProbeBake> probes;
};

Baked bake(Scene scene, const std::vector<glm::vec3>& positions, uint32_t samples,
           uint64_t seed = 7) {
  Baked b;
  b.scene = std::move(scene);
  EXPECT_TRUE(RayTracer::build(b.scene, &b.tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  BakeSettings s;
  s.samples = samples;
  s.seed = seed;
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
  s.materials.push_back(Material{glm::vec3(0.5f), glm::vec3(0.0f), false});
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

TEST(Bake, ResultIsIdenticalForOneAndTwoThreads) {
  const Scene scene = loadScene("cornell_box.gltf");
  std::vector<glm::vec3> positions;
  for (int i = 0; i < 12; ++i) positions.push_back({-0.2f + 0.035f * float(i), 0.3f, 0.05f});
  std::vector<ProbeBake> results[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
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

}  // namespace
}  // namespace probebake
