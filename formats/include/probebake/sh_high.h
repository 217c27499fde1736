// SPDX-License-Identifier: MIT
// Higher even SH bands for probes whose lighting L2 cannot hold (near small emitters and
// punctual lights, at shadow edges): bands 4 and 6, in the same convention as sh.h
// (orthonormal, no Condon–Shortley phase, index m = -l..l within a band, glTF axes, Y_l0
// along +Z). The clamped cosine has A_l = 0 for odd l > 1, so bands 3 and 5 carry no
// irradiance and are never stored. An L2 reader ignores these bands (chunk SHX0, optional):
// bands 0-2 are the probe's L2 projection in any case.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "probebake/sh.h"

namespace probebake {

// Per probe the bands it needs: 0 or 1 (bands 0, or 0-1, hold its irradiance within the
// bake's SH-order target: an engine that stores fewer bands may drop the rest; SHR0 still holds
// the L2 fit), 2 (L2), 4 (bands 0-2 and 4 stored) or 6 (0-2, 4 and 6 stored).
constexpr uint8_t kShOrderL0 = 0, kShOrderL1 = 1, kShOrderL2 = 2, kShOrder4 = 4, kShOrder6 = 6;
constexpr bool isShOrder(uint8_t o) { return o <= kShOrderL2 || o == kShOrder4 || o == kShOrder6; }

// Probes per order 0, 1, 2, 4, 6 of a ProbeFile's sh_order (empty: all `probes` are L2).
inline std::array<size_t, 5> shOrderCounts(const std::vector<uint8_t>& orders, size_t probes) {
  std::array<size_t, 5> n{};
  if (orders.empty()) n[kShOrderL2] = probes;
  for (uint8_t o : orders) ++n[o <= kShOrderL2 ? o : o / 2 + 1];
  return n;
}
constexpr int kShBand4Coefficients = 9, kShBand6Coefficients = 13;
constexpr int kShHighCoefficients = kShBand4Coefficients + kShBand6Coefficients;  // 22
constexpr int kShHighFloats = kShHighCoefficients * kShChannels;                  // 66

// Coefficients per channel of bands 4 and 6 that a probe of SH order `order` stores: 0, 9, 22.
constexpr int shHighCoefficientsOf(uint8_t order) {
  return order >= kShOrder6 ? kShHighCoefficients : order >= kShOrder4 ? kShBand4Coefficients : 0;
}

// Bands 4 (coefficients 0-8, m = -4..4) then 6 (9-21, m = -6..6), [k * 3 + channel]. A band
// above the probe's order is zero.
using ShHighRgb = std::array<float, kShHighFloats>;

// Y_lm(x, y, z) for m = -l..l into out[0 .. 2l], for any l >= 0; (x, y, z) a unit vector.
// Y_lm = sqrt(2) K_lm P_l^m(z) Re((x + iy)^m) / sin^m for m > 0, Im(...) for m < 0, K_l0 P_l(z)
// for m = 0, K_lm = sqrt((2l+1)/(4pi) (l-|m|)!/(l+|m|)!), P_l^m without the (-1)^m phase.
// For l <= 2 it equals shBasis. l <= 16.
void shBasisBand(int l, double x, double y, double z, double* out);

// The bands 4 and 6 basis: out[k] for k as in ShHighRgb.
std::array<double, kShHighCoefficients> shHighBasis(double x, double y, double z);

// Clamped-cosine convolution of the even bands: A_4 = -pi/24, A_6 = pi/64
// (A_l = 2pi (-1)^(l/2-1) / ((l+2)(l-1)) l! / (2^l ((l/2)!)^2)).
constexpr double kShCosineLobe4 = -0.130899693899574718;
constexpr double kShCosineLobe6 = 0.0490873852123405174;

// Irradiance at normal n from bands 4 and 6 alone (add it to irradianceFromRadianceSh).
std::array<float, 3> irradianceFromHighBands(const ShHighRgb& high, float nx, float ny, float nz);

}  // namespace probebake
