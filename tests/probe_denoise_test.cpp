// SPDX-License-Identifier: AGPL-3.0-or-later
// Denoising between probes: noise shrinks where light is linear, a step and a wall are kept,
// and the result is the same for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bake/probe_denoise.h"
#include "bake/ray_tracer.h"
#include "cells/tetrahedralize.h"
#include "core/parallel.h"
#include "scene_builder.h"

namespace probebake {
namespace {

constexpr int kSide = 7;          // probes per axis, 0.1 m apart
constexpr float kSigma = 0.05f;   // each coefficient's noise (its stderr)

struct Grid {
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  std::vector<glm::vec3> positions;
  Cells cells;
};

// Probes on a jittered grid in a big room; `wall`: a solid slab at x = 0.3 between them.
Grid grid(bool wall) {
  Grid g;
  g.scene.materials.push_back(Material::lambert(glm::vec3(0.5f)));
  testing::addBox(&g.scene, {-2, -2, -2}, {3, 3, 3}, 0, true);
  if (wall) testing::addBox(&g.scene, {0.29f, -1, -1}, {0.31f, 2, 2}, 0, false);
  EXPECT_TRUE(RayTracer::build(g.scene, &g.tracer).isOk());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.02f, 0.02f);
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k)
        g.positions.push_back(glm::vec3(0.1f * i + jitter(rng), 0.1f * j + jitter(rng), 0.1f * k + jitter(rng)));
  CellReport report;
  EXPECT_TRUE(buildCells(g.positions, &g.cells, &report).isOk());
  return g;
}

// Every coefficient: truth(x) plus Gaussian noise of stderr kSigma.
std::vector<ProbeBake> noisy(const Grid& g, double (*truth)(const glm::vec3&, int), uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, kSigma);
  std::vector<ProbeBake> baked(g.positions.size());
  for (size_t i = 0; i < baked.size(); ++i)
    for (int k = 0; k < kShFloats; ++k) {
      baked[i].radiance_sh[size_t(k)] = float(truth(g.positions[i], k)) + noise(rng);
      baked[i].radiance_sh_stderr[size_t(k)] = kSigma;
    }
  return baked;
}

double linear(const glm::vec3& x, int k) { return 1.0 + 0.5 * k * x.x - 0.3 * x.y + 0.2 * x.z; }
double step(const glm::vec3& x, int k) { return x.x < 0.3f ? 0.0 : 2.0 + 0.01 * k; }

// RMS over probes and coefficients of the values against the truth.
double rmsError(const Grid& g, const std::vector<ProbeBake>& b, double (*truth)(const glm::vec3&, int),
                bool (*keep)(const glm::vec3&)) {
  double sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    if (keep && !keep(g.positions[i])) continue;
    for (int k = 0; k < kShFloats; ++k) {
      const double d = double(b[i].radiance_sh[size_t(k)]) - truth(g.positions[i], k);
      sq += d * d;
      ++n;
    }
  }
  return std::sqrt(sq / double(n));
}

TEST(ProbeDenoise, ShrinksTheNoiseOfALinearFieldAndItsStandardErrors) {
  const Grid g = grid(false);
  std::vector<ProbeBake> b = noisy(g, linear, 1);
  const double before = rmsError(g, b, linear, nullptr);
  DenoiseStats st;
  denoiseProbes(*g.tracer, g.positions, g.cells, &b, &st);
  const double after = rmsError(g, b, linear, nullptr);
  // Under the null the test (chi^2 <= n, n = 27) passes about half the probes (170 of 343);
  // each passed one is pulled towards the fit of its neighbours, whose variance is a fraction
  // of its own (more for the hull's, whose fit extrapolates).
  EXPECT_GT(st.shrunk, g.positions.size() / 4);
  EXPECT_NEAR(before, kSigma, 0.1 * kSigma);
  EXPECT_LT(after, 0.9 * before);  // 0.80 measured: a third of the grid is on its hull
  EXPECT_LT(st.variance_kept, 0.2);  // 0.11 measured
  // The standard errors follow: a shrunk probe's stderr is below its noise before.
  size_t lowered = 0;
  for (const auto& p : b) lowered += p.radiance_sh_stderr[0] < kSigma;
  EXPECT_EQ(lowered, st.shrunk);
}

TEST(ProbeDenoise, KeepsAStepAndDoesNotReadThroughAWall) {
  // A step of 40 sigma at x = 0.3: probes next to it see neighbours that disagree far beyond
  // their noise and are left alone; with the wall there, they do not even see them.
  for (bool wall : {false, true}) {
    const Grid g = grid(wall);
    std::vector<ProbeBake> b = noisy(g, step, 2);
    const auto near = [](const glm::vec3& x) { return std::abs(x.x - 0.3f) < 0.12f; };
    const double before = rmsError(g, b, step, near);
    DenoiseStats st;
    denoiseProbes(*g.tracer, g.positions, g.cells, &b, &st);
    EXPECT_LT(rmsError(g, b, step, near), 1.05 * before) << "wall " << wall;
    EXPECT_LT(rmsError(g, b, step, nullptr), rmsError(g, noisy(g, step, 2), step, nullptr)) << "wall " << wall;
  }
}

TEST(ProbeDenoise, LeavesExactPunctualLightExact) {
  // A point light's exact part (the lobes) is not shrunk: with no noise, nothing changes.
  const Grid g = grid(false);
  std::vector<ProbeBake> b(g.positions.size());
  for (size_t i = 0; i < b.size(); ++i) {
    const glm::vec3 to = glm::vec3(2.0f, 2.5f, 1.0f) - g.positions[i];
    const glm::vec3 l = glm::normalize(to);
    const float e = 10.0f / glm::dot(to, to);
    b[i].lobes.push_back({{l.x, l.y, l.z}, {e, e, e}});
    const auto y = shBasis<float>(l.x, l.y, l.z);
    for (int c = 0; c < kShCoefficients; ++c)
      for (int ch = 0; ch < 3; ++ch) b[i].radiance_sh[size_t(c * 3 + ch)] = 0.5f + e * y[size_t(c)];
    b[i].radiance_sh_stderr.fill(kSigma);
  }
  const std::vector<ProbeBake> original = b;
  DenoiseStats st;
  denoiseProbes(*g.tracer, g.positions, g.cells, &b, &st);
  for (size_t i = 0; i < b.size(); ++i)
    for (int k = 0; k < kShFloats; ++k)
      EXPECT_NEAR(b[i].radiance_sh[size_t(k)], original[i].radiance_sh[size_t(k)], 1e-5f);
}

TEST(ProbeDenoise, IsTheSameBytesForAnyThreadCount) {
  const Grid g = grid(true);
  std::vector<ProbeBake> one = noisy(g, linear, 3), two = one;
  DenoiseStats st;
  {
    ThreadLimit limit(1);
    denoiseProbes(*g.tracer, g.positions, g.cells, &one, &st);
  }
  {
    ThreadLimit limit(2);
    denoiseProbes(*g.tracer, g.positions, g.cells, &two, &st);
  }
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].radiance_sh, two[i].radiance_sh);
    EXPECT_EQ(one[i].radiance_sh_stderr, two[i].radiance_sh_stderr);
  }
}

}  // namespace
}  // namespace probebake
