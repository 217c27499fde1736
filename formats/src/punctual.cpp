// SPDX-License-Identifier: MIT
#include "probebake/punctual.h"

#include <algorithm>

#include "probebake/sh.h"
#include "probebake/sh_high.h"

namespace probebake {

std::array<double, 3> punctualResidual(const PunctualLobe& lobe, int stored_order, double nx,
                                       double ny, double nz) {
  const double t = nx * lobe.direction[0] + ny * lobe.direction[1] + nz * lobe.direction[2];
  // P_b(t) by the recurrence (b + 1) P_{b+1} = (2b + 1) t P_b - b P_{b-1}, b <= 6.
  double p[7] = {1.0, t};
  for (int b = 1; b < 6; ++b) p[b + 1] = ((2 * b + 1) * t * p[b] - b * p[b - 1]) / (b + 1);
  const double inv4pi = 0.0795774715459476679;
  double band = 0;
  for (int b = 0; b <= std::min(stored_order, 2); ++b) band += kShCosineLobe[b] * (2 * b + 1) * inv4pi * p[b];
  if (stored_order >= kShOrder4) band += kShCosineLobe4 * 9 * inv4pi * p[4];
  if (stored_order >= kShOrder6) band += kShCosineLobe6 * 13 * inv4pi * p[6];
  const double k = std::max(0.0, t) - band;
  return {k * lobe.illuminance[0], k * lobe.illuminance[1], k * lobe.illuminance[2]};
}

std::array<double, 3> punctualResidual(const PunctualLobe* lobes, size_t count, int stored_order,
                                       double nx, double ny, double nz) {
  std::array<double, 3> out{0, 0, 0};
  for (size_t k = 0; k < count; ++k) {
    const auto r = punctualResidual(lobes[k], stored_order, nx, ny, nz);
    for (int c = 0; c < 3; ++c) out[size_t(c)] += r[size_t(c)];
  }
  return out;
}

}  // namespace probebake
