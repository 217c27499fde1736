// SPDX-License-Identifier: MIT
// Punctual lights stored exactly (chunk PNC0, optional, v1.2). A point, spot or directional
// light seen from a probe is a delta in its radiance: its irradiance E_perp max(0, n . l) needs
// many SH bands (band 6 still misses by 4.3% of E_perp at 90 degrees from l). The probe keeps
// each such light's direction l and illuminance E_perp; a reader adds, per light, what the
// stored bands miss of it:
//
//   residual(n) = E_perp [ max(0, n . l) - sum over stored bands b of A_b (2b + 1) / (4 pi) P_b(n . l) ]
//
// (the addition theorem: sum_m Y_bm(l) Y_bm(n) = (2b + 1) / (4 pi) P_b(n . l)). The stored
// bands are 0-2 (SHR0/SHH0, whatever SHX0's order) plus 4 and 6 where SHX0 stores them. So the
// SH stay the full projection (an L2 reader reads what it always read) and a reader of this
// chunk reads the punctual part exactly. Interpolation weights the residual like the SH.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace probebake {

struct PunctualLobe {
  std::array<float, 3> direction;    // unit, from the probe towards the light
  std::array<float, 3> illuminance;  // E_perp, lux, RGB, >= 0
};

// residual(n) above for one lobe, given the highest stored band (2, 4 or 6; a file always
// stores 0-2). 0 and 1 (bands 0, or 0-1, alone) serve a reader that keeps fewer bands.
std::array<double, 3> punctualResidual(const PunctualLobe& lobe, int stored_order, double nx,
                                       double ny, double nz);
// The sum over `count` lobes (one probe's).
std::array<double, 3> punctualResidual(const PunctualLobe* lobes, size_t count, int stored_order,
                                       double nx, double ny, double nz);

}  // namespace probebake
