// SPDX-License-Identifier: AGPL-3.0-or-later
#include "settings/quality.h"

namespace probebake {

// A probe the user placed is read where it sits, so nothing but its noise and its encoding
// stands between it and the truth: its noise target is the noise share of the end-to-end
// target, a twentieth (0.5% of the peak at the default, 0.3% at final; draft, which has no
// target, 2%). The bake's standard error is the plain Monte Carlo one, which overstates the
// stratified estimator's: at the 0.5% target the shared Cycles points (scripts/
// compare_reference.py --exact, 92 probes) came within 0.46% RMS and 2.0% max of the peak,
// against 1.59% and 9.4% at the grid's 5%. Paths are capped well above the grid's, since a
// noisy furnace (albedo 0.5) still has a 0.95% error at 32768, and the bundled one 0.56% at 65536.
constexpr float kAuthoredNoiseShare = 1.0f / 20;

// Measured on the bundled scenes with `probebake evaluate` (scripts/chart_end_to_end.py):
// at equal bake time, density lowers the end-to-end error far more than samples do, so the
// presets spend on probes and stop each probe's noise well above 1%. The depth maps stay at
// 16 x 16 from the default up: 8 x 8 gave the same error on the bundled scenes but let light
// leak on the shared Bevy Cornell box (leak term 8.6% RMS against 0.5%). The default grid is
// one octree level (scripts/compare_reference.py --end-to-end, 34 Cycles points in seven
// scenes): 24 divisions at one level met RMS <= 2% and max <= 6% of the point's peak on every
// scene (worst max 4.9%), where a uniform 16 missed beside the sunlit object (14.7%), a
// uniform 32 beside its floor (17%), and 20 at one level in the Cornell box (10.9%).
QualityPreset qualityPreset(Quality q) {
  switch (q) {
    case Quality::kDraft: return {8, 0, 0, 0.05f, 64, 2048, 8, 0.0f, 0.02f, 8192};
    case Quality::kDefault: break;
    case Quality::kFinal:
      return {32, 1, 1, 0.03f, 256, 16384, 16, 0.06f, 0.06f * kAuthoredNoiseShare, 262144};
  }
  return {24, 1, 1, 0.05f, 128, 8192, 16, 0.10f, 0.10f * kAuthoredNoiseShare, 131072};
}

}  // namespace probebake
