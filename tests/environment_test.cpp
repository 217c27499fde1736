// SPDX-License-Identifier: AGPL-3.0-or-later
// Environment maps: loading, the mapping convention, rotation, and importance sampling.
#include <gtest/gtest.h>

#include <cmath>

#include "bake/bake.h"
#include "core/image_io.h"
#include "import/environment.h"
#include "probebake/constants.h"
#include "test_util.h"

namespace probebake {
namespace {


// Writes a W x H equirectangular EXR whose texel (x, y) has radiance f(x, y).
template <typename F>
std::string writeEnv(const testing::TempDir& dir, const std::string& name, int w, int h, F f) {
  Image img;
  img.width = w;
  img.height = h;
  img.channels = {"R", "G", "B"};
  img.half = {false, false, false};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec3 v = f(x, y);
      img.pixels.insert(img.pixels.end(), {v.x, v.y, v.z});
    }
  const std::string path = dir.file(name);
  EXPECT_TRUE(writeExrTemporary(img, path, path).isOk());
  return path;
}

std::vector<ProbeBake> bakeEnv(const Environment& env, uint32_t samples, bool nee) {
  Scene s;
  s.environment = env;
  std::unique_ptr<RayTracer> tracer;
  EXPECT_TRUE(RayTracer::build(s, &tracer).isOk());
  Reporter quiet(Reporter::Mode::kQuiet);
  BakeSettings b;
  b.samples = samples;
  b.target_error = 0;
  b.estimator = nee ? Estimator::kMis : Estimator::kLowDiscrepancy;
  std::vector<ProbeBake> out;
  EXPECT_TRUE(bakeProbes(s, *tracer, {{0, 0, 0}}, b, quiet, &out, nullptr).isOk());
  return out;
}

// A bright 2 x 2 texel patch in a dim 32 x 16 map, centred on u = 0.5 (towards -Z) and just
// above the horizon.
glm::vec3 patch(int x, int y) {
  return (x == 15 || x == 16) && (y == 6 || y == 7) ? glm::vec3(200.0f, 100.0f, 50.0f)
                                                   : glm::vec3(0.1f);
}

TEST(Environment, UniformMapIsAUniformSky) {
  testing::TempDir dir;
  Environment env;
  ASSERT_TRUE(loadEnvironment(writeEnv(dir, "u.exr", 16, 8, [](int, int) { return glm::vec3(1.5f); }),
                              1.0f, 0.0f, &env).isOk());
  const auto p = bakeEnv(env, 1024, true)[0];
  EXPECT_NEAR(p.radiance_sh[0], 2 * std::sqrt(kPi) * 1.5, 1e-4);
  EXPECT_NEAR(irradianceFromRadianceSh(p.radiance_sh, 0, 1, 0)[0], kPi * 1.5, 4.5 * p.stats.irradiance_error * kPi * 1.5 + 1e-4);
}

TEST(Environment, ProjectionMatchesQuadratureOfTheMapWithAndWithoutImportanceSampling) {
  testing::TempDir dir;
  Environment env;
  ASSERT_TRUE(loadEnvironment(writeEnv(dir, "p.exr", 32, 16, patch), 1.0f, 0.0f, &env).isOk());
  // Reference: each texel's radiance times the integral of Y_i over the texel (16 x 16
  // sub-points with the exact solid-angle measure), using the documented mapping.
  ShRgb expected{};
  const int w = 32, h = 16, sub = 16;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int j = 0; j < sub; ++j)
        for (int i = 0; i < sub; ++i) {
          const double c0 = std::cos(kPi * (y + double(j) / sub) / h), c1 = std::cos(kPi * (y + (j + 1.0) / sub) / h);
          const double cos_t = 0.5 * (c0 + c1), sin_t = std::sqrt(1 - cos_t * cos_t);
          const double phi = ((x + (i + 0.5) / sub) / w - 0.5) * 2 * kPi;
          const double omega = (2 * kPi / w / sub) * (c0 - c1);
          const auto b = shBasis<double>(sin_t * std::sin(phi), cos_t, -sin_t * std::cos(phi));
          const glm::vec3 l = patch(x, y);
          for (int k = 0; k < kShCoefficients; ++k)
            for (int c = 0; c < 3; ++c) expected[size_t(k * 3 + c)] += float(l[c] * b[size_t(k)] * omega);
        }
  const auto sampled = bakeEnv(env, 8192, true)[0], plain = bakeEnv(env, 8192, false)[0];
  for (int k = 0; k < kShFloats; ++k) {
    EXPECT_NEAR(sampled.radiance_sh[size_t(k)], expected[size_t(k)],
                4.5 * sampled.radiance_sh_stderr[size_t(k)] + 2e-3 * std::abs(expected[0]))
        << "importance sampled, coefficient " << k;
    EXPECT_NEAR(plain.radiance_sh[size_t(k)], expected[size_t(k)],
                4.5 * plain.radiance_sh_stderr[size_t(k)] + 2e-3 * std::abs(expected[0]))
        << "sphere sampling, coefficient " << k;
  }
  // The patch is ~0.4% of the sphere: importance sampling must cut the error bar sharply.
  EXPECT_LT(sampled.radiance_sh_stderr[0] * 5, plain.radiance_sh_stderr[0]);
  // Convention: the patch sits towards -Z, above the horizon.
  EXPECT_GT(irradianceFromRadianceSh(sampled.radiance_sh, 0, 0, -1)[0],
            4 * irradianceFromRadianceSh(sampled.radiance_sh, 0, 0, 1)[0]);
}

TEST(Environment, RotationTurnsTheMapAboutPlusY) {
  testing::TempDir dir;
  Environment env;
  const std::string path = writeEnv(dir, "r.exr", 32, 16, patch);
  ASSERT_TRUE(loadEnvironment(path, 1.0f, 90.0f, &env).isOk());
  const auto p = bakeEnv(env, 4096, true)[0];
  // -Z rotated by +90 degrees about +Y is -X.
  const float e_mx = irradianceFromRadianceSh(p.radiance_sh, -1, 0, 0)[0];
  EXPECT_GT(e_mx, 4 * irradianceFromRadianceSh(p.radiance_sh, 0, 0, -1)[0]);
  EXPECT_GT(e_mx, 4 * irradianceFromRadianceSh(p.radiance_sh, 1, 0, 0)[0]);
  // Sampled directions and pdf agree with the lookup.
  const EnvironmentSampler sampler(env);
  float pdf;
  const glm::vec3 d = sampler.sample(0.3f, 0.7f, 0.2f, &pdf);
  EXPECT_NEAR(pdf, sampler.pdf(d), 1e-3f * pdf);
}

TEST(Environment, BadMapsAreRefused) {
  testing::TempDir dir;
  Environment env;
  EXPECT_EQ(loadEnvironment(dir.write("x.exr", "not an image"), 1.0f, 0.0f, &env).code(), ErrorCode::kBadInput);
  EXPECT_EQ(loadEnvironment(dir.file("missing.exr"), 1.0f, 0.0f, &env).code(), ErrorCode::kIo);
  const std::string neg = writeEnv(dir, "n.exr", 4, 2, [](int x, int) { return glm::vec3(x == 1 ? -1.0f : 1.0f); });
  EXPECT_EQ(loadEnvironment(neg, 1.0f, 0.0f, &env).code(), ErrorCode::kBadInput);
}

}  // namespace
}  // namespace probebake
