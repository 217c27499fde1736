// SPDX-License-Identifier: AGPL-3.0-or-later
// Denoising between probes: each probe's Monte Carlo SH shrunk towards what its neighbours
// predict for it, where they agree with it within the noise.
//
// A probe's noise reaches an engine almost unchanged: a point between probes reads a weighted
// mean of four, and more probes do not average it away. Where light is smooth across a probe's
// neighbours, they predict it: the linear fit through its cell neighbours (the minimum-norm
// weights w with sum w_j = 1 and sum w_j (x_j - x_i) = 0, exact for light that varies linearly)
// gives p = sum w_j c_j with variance v = sum w_j^2 s_j^2 per coefficient, from the probes' own
// standard errors s, from the neighbours the probe sees (none through a wall). Then, per probe:
//   - the test: chi^2 = sum_k (c_k - p_k)^2 / (s_k^2 + v_k) over the 27 coefficients must be
//     at most 27, its mean were the fit exact and the errors honest, else the probe is left as
//     baked (a shadow edge, light that bends within the neighbours). The bake's errors
//     overstate its randomized-QMC noise (bake.h), so the test also passes fits that miss by
//     up to a few times the true noise;
//   - the shrink, per coefficient: the inverse-variance mean c' = c - lambda (c - p) with
//     lambda = s^2 / (s^2 + v).
// It is a bias for noise trade that pays only where noise outweighs the fit's own error; the
// pipeline's auto mode keeps it only when held-out points measure it closer to the truth.
// Only the probes' raw values enter: the result does not depend on the order or the thread
// count. Exact punctual light (ProbeBake::lobes) is taken out before and put back after: only
// the estimated part is shrunk. The standard errors become those of c' (neighbours' noise
// taken as independent).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "probebake/probe_file.h"

namespace probebake {

// Whether a bake denoises: auto when the end-to-end target's last round measures the set
// closer to the truth with it than without (RMS and p95 at the round's points), else not; on, off.
enum class DenoiseMode { kAuto, kOn, kOff };
inline constexpr EnumName<DenoiseMode> kDenoiseModes[] = {
    {DenoiseMode::kAuto, "auto"}, {DenoiseMode::kOn, "on"}, {DenoiseMode::kOff, "off"}};

struct DenoiseStats {
  size_t probes = 0;
  size_t shrunk = 0;         // probes that passed the test
  double variance_kept = 1;  // mean over shrunk probes and coefficients of s'^2 / s^2
};

// `keep`: probes with a non-zero entry are left as baked (they are read where they sit, and
// were baked to their own tighter noise target: BakeSettings::authored); they still inform
// their neighbours' fits. Null, or an index past its end: every probe may be shrunk.
void denoiseProbes(const RayTracer& tracer, const std::vector<glm::vec3>& positions, const Cells& cells,
                   std::vector<ProbeBake>* baked, DenoiseStats* stats,
                   const std::vector<uint8_t>* keep = nullptr);

}  // namespace probebake
