// SPDX-License-Identifier: AGPL-3.0-or-later
// Deringing: non-negative irradiance with the smallest per-probe window.
#include <gtest/gtest.h>

#include <cmath>

#include "bake/dering.h"

namespace probebake {
namespace {

ShRgb deltaLight(float x, float y, float z, float e = 1.0f) {
  const auto b = shBasis<float>(x, y, z);
  ShRgb sh{};
  for (int i = 0; i < kShCoefficients; ++i)
    for (int c = 0; c < 3; ++c) sh[size_t(i * 3 + c)] = e * b[size_t(i)];
  return sh;
}

TEST(Dering, SingleSunRingsNegativeAndTheWindowRemovesIt) {
  ShRgb sh = deltaLight(0, 1, 0);
  const double before = minimumIrradiance(sh, 0);
  // L2 of a delta: E(-n) = 1/4 - 1/2 + 5/16 = 1/16 = +0.0625 straight behind, but the minimum
  // lies off-axis and is negative (docs/DESIGN.md: about -4% of the peak 1.0625).
  EXPECT_LT(before, -0.02);
  EXPECT_GT(before, -0.08);
  const float s = deringToNonNegative(&sh);
  EXPECT_GT(s, 0.0f);
  for (int c = 0; c < 3; ++c) EXPECT_GE(minimumIrradiance(sh, c), -1e-6);
  // The peak survives: the window is the smallest that works, not "remove everything".
  EXPECT_GT(irradianceFromRadianceSh(sh, 0, 1, 0)[0], 0.8f);
}

TEST(Dering, SmallerWindowStillRings) {
  const ShRgb original = deltaLight(0.6f, 0.0f, 0.8f, 3.0f);
  ShRgb sh = original;
  const float s = deringToNonNegative(&sh);
  ShRgb weaker = original;
  const double w1 = std::exp(-2.0 * 0.97 * s), w2 = std::exp(-6.0 * 0.97 * s);
  for (int i = 1; i < kShCoefficients; ++i)
    for (int c = 0; c < 3; ++c) weaker[size_t(i * 3 + c)] = float(original[size_t(i * 3 + c)] * (i < 4 ? w1 : w2));
  EXPECT_LT(minimumIrradiance(weaker, 0), 0.0);
}

TEST(Dering, FixedHannWindowMakesASingleSunsNegativeLobeWorse) {
  // Why the window is per probe and searched: Hann for L = 2 (w1 = 0.75, w2 = 0.25) deepens
  // the negative lobe of a lone directional light instead of removing it.
  const ShRgb sh = deltaLight(0, 1, 0);
  ShRgb hann = sh;
  for (int i = 1; i < kShCoefficients; ++i)
    for (int c = 0; c < 3; ++c) hann[size_t(i * 3 + c)] *= i < 4 ? 0.75f : 0.25f;
  EXPECT_LT(minimumIrradiance(hann, 0), minimumIrradiance(sh, 0));
}

TEST(Dering, NonNegativeProbesAreLeftUntouched) {
  ShRgb sh{};
  for (int c = 0; c < 3; ++c) sh[size_t(c)] = 2.0f;  // uniform
  sh[2 * 3] = 0.3f;                                   // a mild gradient
  const ShRgb copy = sh;
  EXPECT_EQ(deringToNonNegative(&sh), 0.0f);
  EXPECT_EQ(sh, copy);
}

// A delta's bands 4 and 6: L_lm = Y_lm(l). Through band 6 a sun's irradiance still rings
// below zero behind it; one window over all bands removes it from both readings, the L2 part
// alone and the full encoding, and keeps the peak.
TEST(Dering, TheHigherBandsAreWindowedWithTheL2PartAndBothReadingsAreNonNegative) {
  const float d[3] = {0.36f, 0.48f, 0.8f};
  ShRgb sh = deltaLight(d[0], d[1], d[2]);
  ShHighRgb high{};
  const auto y = shHighBasis(d[0], d[1], d[2]);
  for (int k = 0; k < kShHighCoefficients; ++k)
    for (int c = 0; c < 3; ++c) high[size_t(k * 3 + c)] = float(y[size_t(k)]);
  const double before = minimumIrradiance(sh, 0, &high);
  EXPECT_LT(before, -0.005) << "band 6 of a delta rings";
  const double peak_before = irradianceFromRadianceSh(sh, d[0], d[1], d[2])[0] +
                             irradianceFromHighBands(high, d[0], d[1], d[2])[0];
  EXPECT_NEAR(peak_before, 1.0, 0.05);  // max(0, cos 0) = 1, approached by band 6
  const float s = deringToNonNegative(&sh, &high);
  EXPECT_GT(s, 0.0f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(minimumIrradiance(sh, c), -1e-6);
    EXPECT_GE(minimumIrradiance(sh, c, &high), -1e-6);
  }
  // Band 6 is windowed by exp(-42 s), band 4 by exp(-20 s): the same s as bands 1 and 2.
  EXPECT_NEAR(high[size_t(kShBand4Coefficients * 3)], y[size_t(kShBand4Coefficients)] * std::exp(-42.0 * s), 1e-6);
  EXPECT_NEAR(high[0], y[0] * std::exp(-20.0 * s), 1e-6);
  EXPECT_GT(irradianceFromRadianceSh(sh, d[0], d[1], d[2])[0] +
                irradianceFromHighBands(high, d[0], d[1], d[2])[0], 0.8f);
}

}  // namespace
}  // namespace probebake
