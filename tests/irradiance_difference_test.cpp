// SPDX-License-Identifier: AGPL-3.0-or-later
// The one irradiance-difference measure (formats/include/probebake/irradiance_difference.h),
// against values worked out by hand from the SH closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "probebake/constants.h"
#include "probebake/irradiance_difference.h"

namespace probebake {
namespace {

// A uniform radiance L in every direction: L00 = 2 sqrt(pi) L, so E(n) = pi L for every n.
ShRgb uniform(float r, float g, float b) {
  ShRgb sh{};
  const float k = float(2.0 * std::sqrt(kPi));
  sh[0] = k * r, sh[1] = k * g, sh[2] = k * b;
  return sh;
}

TEST(IrradianceDifference, IsZeroForEqualLightingAndScaledByTheReferencesPeak) {
  EXPECT_EQ(irradianceDifference(uniform(1, 1, 1), uniform(1, 1, 1), 0), 0.0);
  // |pi 1.1 - pi 1| / (pi 1) = 0.1 in red; green and blue agree.
  EXPECT_NEAR(irradianceDifference(uniform(1.1f, 1, 1), uniform(1, 1, 1), 0), 0.1, 1e-6);
  // The reference's peak, not the larger of the two: 1 against 2 is 1.0 of the reference.
  EXPECT_NEAR(irradianceDifference(uniform(2, 2, 2), uniform(1, 1, 1), 0), 1.0, 1e-6);
  EXPECT_NEAR(irradianceDifference(uniform(1, 1, 1), uniform(2, 2, 2), 0), 0.5, 1e-6);
}

TEST(IrradianceDifference, FloorBoundsTheScaleOfANearBlackReference) {
  const ShRgb dim = uniform(0.01f, 0.01f, 0.01f), brighter = uniform(0.02f, 0.02f, 0.02f);
  EXPECT_NEAR(irradianceDifference(brighter, dim, 0), 1.0, 1e-5);
  // With a floor of pi (the peak of a unit sky), the same gap is 0.01 of it.
  EXPECT_NEAR(irradianceDifference(brighter, dim, kPi), 0.01, 1e-6);
  // Light where the reference has none, and no floor: unbounded.
  EXPECT_TRUE(std::isinf(irradianceDifference(dim, ShRgb{}, 0)));
}

TEST(IrradianceDifference, FloorIsFivePercentOfTheMedianPeak) {
  const std::vector<ShRgb> set = {uniform(1, 1, 1), uniform(3, 0, 0), uniform(0, 0, 2)};
  // Peaks pi, 3 pi, 2 pi: the median is 2 pi.
  EXPECT_NEAR(irradianceDifferenceFloor(set), 0.05 * 2 * kPi, 1e-6);
  EXPECT_EQ(irradianceDifferenceFloor(std::vector<ShRgb>{}), 0.0);
  EXPECT_NEAR(peakAxisIrradiance(uniform(0, 0, 2)), 2 * kPi, 1e-5);
}

TEST(Constants, LuminanceWeightsSumToOne) {
  EXPECT_NEAR(luminance(1.0, 1.0, 1.0), 1.0, 1e-12);
  EXPECT_NEAR(luminance(0.0, 1.0, 0.0), 0.7152, 1e-12);
}

// Through a file's full encoding: band 4 of a probe changes its axis irradiance by
// A_4 L_40 Y_40(+-z) = -pi/24 x L_40 x 3/(2 sqrt(pi)) at the poles (Y_40(0,0,1) = 3/(2 sqrt(pi))),
// which the L2 coefficients alone do not show.
TEST(IrradianceDifference, AFilesBandsFourAndSixCount) {
  ProbeFile f;
  f.positions = {{0, 0, 0}};
  f.radiance_sh = {uniform(1, 1, 1)};
  f.sh_order = {kShOrder4};
  f.sh_high = {ShHighRgb{}};
  const size_t l40 = 4;  // m = 0 of band 4
  for (size_t c = 0; c < 3; ++c) f.sh_high[0][l40 * 3 + c] = 1.0f;
  const AxisIrradiance full = axisIrradiance(f, 0), l2 = axisIrradiance(f.radiance_sh[0]);
  const double pole = -kPi / 24 * 3 / (2 * std::sqrt(kPi));
  EXPECT_NEAR(full[4][0] - l2[4][0], pole, 1e-6);  // +Z
  EXPECT_NEAR(full[5][0] - l2[5][0], pole, 1e-6);  // -Z
  EXPECT_GT(irradianceDifference(full, l2, 0), 0.01);
  EXPECT_EQ(irradianceDifference(axisIrradiance(f.radiance_sh[0]), l2, 0), 0.0);
}

}  // namespace
}  // namespace probebake
