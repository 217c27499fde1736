// SPDX-License-Identifier: AGPL-3.0-or-later
// The probes' values fitted to what the reader interpolates (bake/probe_fit.h): direct
// estimates at points between the probes, where objects go (the held-out points' two bands,
// at points of their own), each a short bake through the bake's own radiance cache, then one
// least-squares solve over the file's cells and weights.
//
// What the fit moves is the part the SH estimate: with lobes stored (PNC0), each probe's and
// each estimate's exact punctual part is taken out before and put back after, since the reader
// adds the exact light itself. Bands 4 and 6 stay as baked. A probe the user placed keeps its
// value (it is read where it sits) and constrains its neighbours' fit. A probe whose fitted
// irradiance goes negative in a direction where its own did not keeps its own value.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/bake.h"
#include "bake/probe_fit.h"
#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "core/status.h"
#include "import/scene.h"
#include "probebake/probe_file.h"

namespace probebake {

// Whether a bake fits its probe values: auto when the end-to-end target's last round measures
// the fitted set closer to the truth than the set as it stands (RMS and p95 at the round's
// points), on, off.
enum class FitMode { kAuto, kOn, kOff };
inline constexpr EnumName<FitMode> kFitModes[] = {
    {FitMode::kAuto, "auto"}, {FitMode::kOn, "on"}, {FitMode::kOff, "off"}};

struct FitSettings {
  double points_per_probe = 2;      // estimates, two thirds in free air, a third where objects stand
  size_t max_points = size_t(1) << 21;
  uint32_t samples = 64;            // paths per estimate
  bool visibility = true;           // the reader's weights: probebake's (false: plain barycentric)
};

struct FitResult {
  FitStats stats;
  size_t points = 0;        // estimates made
  size_t kept = 0;          // probes the user placed, left as baked
  size_t non_negative = 0;  // probes left as baked where the fit would make E(n) negative
  uint64_t rays = 0;
  // auto: the target's last round's measurement of the set as it stood and fitted (-1: none).
  double rms_before = -1, rms_after = -1, p95_before = -1, p95_after = -1;
};

// Fits the radiance SH of `baked` (one per probe of `file`, which holds the set's cells and,
// with visibility, its depth maps) in place. `keep`: probes with a non-zero entry keep their
// value. `bake` is the probes' own bake settings (its radiance cache included).
Status fitToSamples(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                    const ProbeFile& file, const FitSettings& settings,
                    const std::vector<uint8_t>* keep, std::vector<ProbeBake>* baked, FitResult* result);

}  // namespace probebake
