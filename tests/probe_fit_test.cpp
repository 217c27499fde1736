// SPDX-License-Identifier: AGPL-3.0-or-later
// Least-squares probe values: a linear field is reproduced exactly, a bent one is read closer
// to the truth between probes than the probes' own values give, probes no observation reads
// keep their bits, and the result is the same for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bake/probe_fit.h"
#include "cells/tetrahedralize.h"
#include "core/parallel.h"
#include "probebake/interpolation.h"

namespace probebake {
namespace {

constexpr int kSide = 6;  // probes per axis, 1 apart (jittered)

ProbeFile gridFile(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  std::vector<glm::vec3> p;
  for (int k = 0; k < kSide; ++k)
    for (int j = 0; j < kSide; ++j)
      for (int i = 0; i < kSide; ++i) p.push_back({float(i) + jitter(rng), float(j) + jitter(rng), float(k) + jitter(rng)});
  ProbeFile f;
  CellReport report;
  EXPECT_TRUE(buildCells(p, &f.cells, &report).isOk());
  for (const auto& q : p) {
    f.positions.push_back({q.x, q.y, q.z});
    f.radiance_sh.push_back({});
    f.stats.push_back({});
  }
  return f;
}

// Every coefficient k of the field at x.
using Field = double (*)(const glm::vec3& x, int k);
double linear(const glm::vec3& x, int k) { return 1.0 + 0.1 * k * x.x - 0.3 * x.y + 0.2 * x.z; }
double bent(const glm::vec3& x, int k) { return 1.0 + 0.05 * k + std::exp(-0.5 * glm::dot(x - 2.5f, x - 2.5f)); }

ShRgb fieldAt(Field f, const glm::vec3& x) {
  ShRgb sh{};
  for (int k = 0; k < kShFloats; ++k) sh[size_t(k)] = float(f(x, k));
  return sh;
}

// n points uniform over the inner box [0.5, kSide - 1.5]^3, with the reader's weights there.
std::vector<glm::vec3> innerPoints(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.5f, float(kSide) - 1.5f);
  std::vector<glm::vec3> out;
  for (size_t i = 0; i < n; ++i) out.push_back({u(rng), u(rng), u(rng)});
  return out;
}

std::vector<FitObservation> observe(const ProbeFile& file, Field f, const std::vector<glm::vec3>& at,
                                    double confidence) {
  ProbeInterpolator reader(file);
  std::vector<FitObservation> obs;
  for (const glm::vec3& x : at) {
    const CellWeights w = reader.locate({x.x, x.y, x.z});
    FitObservation o;
    o.count = w.count;
    for (uint32_t a = 0; a < w.count; ++a) {
      o.probes[a] = w.probes[a];
      o.weights[a] = w.weights[a];
    }
    o.sh = fieldAt(f, x);
    o.confidence = confidence;
    obs.push_back(o);
  }
  return obs;
}

std::vector<ShRgb> ownValues(const ProbeFile& file, Field f) {
  std::vector<ShRgb> own;
  for (const auto& p : file.positions) own.push_back(fieldAt(f, {p[0], p[1], p[2]}));
  return own;
}

// RMS over points and coefficients of what the reader shows with `values` against the field.
double readError(ProbeFile file, const std::vector<ShRgb>& values, Field f, const std::vector<glm::vec3>& at) {
  file.radiance_sh = values;
  ProbeInterpolator reader(file);
  double sq = 0;
  for (const glm::vec3& x : at) {
    const ShRgb got = reader.interpolate(reader.locate({x.x, x.y, x.z}));
    for (int k = 0; k < kShFloats; ++k) {
      const double d = double(got[size_t(k)]) - f(x, k);
      sq += d * d;
    }
  }
  return std::sqrt(sq / double(at.size() * kShFloats));
}

TEST(ProbeFit, ReproducesALinearFieldExactly) {
  const ProbeFile file = gridFile(1);
  const std::vector<ShRgb> own = ownValues(file, linear);
  const std::vector<FitObservation> obs = observe(file, linear, innerPoints(2000, 2), 1.0);
  std::vector<ShRgb> out;
  FitStats st;
  fitProbeValues(own, std::vector<double>(own.size(), 1.0), obs, &out, &st);
  EXPECT_GT(st.moved, own.size() / 2);
  for (size_t i = 0; i < own.size(); ++i)
    for (int k = 0; k < kShFloats; ++k) EXPECT_NEAR(out[i][size_t(k)], own[i][size_t(k)], 2e-5) << i;
  EXPECT_LT(st.misfit_after, 1e-8);
}

TEST(ProbeFit, RecoversALinearFieldFromNoisyProbeValues) {
  const ProbeFile file = gridFile(3);
  std::vector<ShRgb> own = ownValues(file, linear);
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0.0f, 0.1f);
  for (ShRgb& sh : own)
    for (float& v : sh) v += noise(rng);
  const std::vector<glm::vec3> at = innerPoints(4000, 5);
  // Each probe's own value as noisy as an observation: the fit averages them.
  const std::vector<FitObservation> obs = observe(file, linear, at, 1.0 / (0.1 * 0.1));
  std::vector<ShRgb> out;
  FitStats st;
  fitProbeValues(own, std::vector<double>(own.size(), 1.0 / (0.1 * 0.1)), obs, &out, &st);
  const std::vector<glm::vec3> fresh = innerPoints(1000, 6);
  const double before = readError(file, own, linear, fresh), after = readError(file, out, linear, fresh);
  EXPECT_GT(before, 0.04);
  EXPECT_LT(after, 0.25 * before);
}

TEST(ProbeFit, ABentFieldReadsCloserBetweenProbesThanPointValues) {
  // The piecewise-linear reader cannot show a Gaussian bump exactly; values fitted over the
  // cells miss it by less, at points none of the fit used.
  const ProbeFile file = gridFile(7);
  const std::vector<ShRgb> own = ownValues(file, bent);
  const std::vector<FitObservation> obs = observe(file, bent, innerPoints(6000, 8), 1.0);
  std::vector<ShRgb> out;
  FitStats st;
  fitProbeValues(own, std::vector<double>(own.size(), 1.0), obs, &out, &st);
  const std::vector<glm::vec3> fresh = innerPoints(2000, 9);
  const double before = readError(file, own, bent, fresh), after = readError(file, out, bent, fresh);
  EXPECT_LT(after, 0.7 * before) << before << " " << after;
  EXPECT_LT(st.misfit_after, st.misfit_before);
}

TEST(ProbeFit, NoObservationLeavesEveryValueBitForBit) {
  const ProbeFile file = gridFile(10);
  const std::vector<ShRgb> own = ownValues(file, bent);
  std::vector<ShRgb> out;
  FitStats st;
  fitProbeValues(own, std::vector<double>(own.size(), 1.0), {}, &out, &st);
  EXPECT_EQ(out, own);
  EXPECT_EQ(st.moved, 0u);
  // Observations in one corner only: every probe they do not read keeps its bits.
  std::vector<glm::vec3> corner;
  for (const glm::vec3& x : innerPoints(200, 11)) corner.push_back(0.3f * x + glm::vec3(0.6f));
  const std::vector<FitObservation> obs = observe(file, bent, corner, 1.0);
  fitProbeValues(own, std::vector<double>(own.size(), 1.0), obs, &out, &st);
  std::vector<uint8_t> read(own.size(), 0);
  for (const FitObservation& o : obs)
    for (uint32_t a = 0; a < o.count; ++a) read[o.probes[a]] = 1;
  size_t untouched = 0;
  for (size_t i = 0; i < own.size(); ++i)
    if (!read[i]) {
      ++untouched;
      EXPECT_EQ(out[i], own[i]) << i;
    }
  EXPECT_GT(untouched, own.size() / 2);
}

TEST(ProbeFit, SameValuesForOneAndTwoThreads) {
  const ProbeFile file = gridFile(12);
  const std::vector<ShRgb> own = ownValues(file, bent);
  const std::vector<FitObservation> obs = observe(file, bent, innerPoints(3000, 13), 1.0);
  std::vector<ShRgb> out[2];
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    FitStats st;
    fitProbeValues(own, std::vector<double>(own.size(), 1.0), obs, &out[threads - 1], &st);
  }
  EXPECT_EQ(out[0], out[1]);
}

}  // namespace
}  // namespace probebake
