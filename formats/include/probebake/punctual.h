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
#include <vector>

namespace probebake {

struct PunctualLobe {
  std::array<float, 3> direction;    // unit, from the probe towards the light
  std::array<float, 3> illuminance;  // E_perp, lux, RGB, >= 0
};

// Point and spot lights at the point (chunk PNL0, optional, v1.3). A lobe holds its light's
// direction and E_perp at the probe; interpolating them between probes misses a light close
// by badly (1/r^2 and a direction that turns). With PNL0 the file also names each lobe's
// light, and a reader evaluates that light at the point itself: per light, E_perp(p) max(0,
// n . l(p)) times the light's visibility there, the weights' share of the probes that see it
// (SPEC §6.6). Only the shadow is then interpolated. A sun's lobe is the same at every probe
// and names no light.
inline constexpr uint32_t kNoPunctualSource = 0xFFFFFFFFu;
struct PunctualSource {
  uint32_t type = 0;  // 0 point, 1 spot, 2 directional (intensity in lux, position unused)
  std::array<float, 3> position{};
  std::array<float, 3> intensity{};  // cd, RGB (colour x intensity), >= 0
  std::array<float, 3> direction{0.0f, 0.0f, -1.0f};  // spot: unit, the way light travels
  float cos_inner = 1.0f, cos_outer = 0.70710678f;  // spot cone, cos_outer < cos_inner
  float range = 0.0f;  // 0: infinite; else KHR_lights_punctual's window (1 - (d/range)^4)
};

// A light's shadow over the probes' space, for reading it at the point (chunk PSM0, optional,
// v1.3; directional lights). An orthographic depth map: texel (i, j) of width x height has its
// centre at origin + (i + 0.5) / width u + (j + 0.5) / height v, on a plane across the light's
// direction d (the way it travels), and holds the distance along d from there to the first
// surface (FLT_MAX: none). Point p is lit by a texel when (p - origin) . d <= depth + bias,
// bias two texel diagonals; the map's visibility at p is the bilinear weighting of the four
// texels around p's projection (percentage-closer filtering), 1 off the map (SPEC §6.6).
struct ShadowMap {
  uint32_t source = 0;  // index into punctual_sources
  uint32_t width = 0, height = 0;
  std::array<float, 3> origin{}, u{}, v{}, direction{0.0f, -1.0f, 0.0f};
  std::vector<float> depth;  // row-major, width x height
};
double shadowMapVisibility(const ShadowMap& map, const std::array<double, 3>& p);

// E_perp (lux, RGB) of a point or spot light at p, and the unit direction from p to it
// (KHR_lights_punctual: inverse square, the range window, the spot's smooth cone squared).
// Zero at the light's own position.
std::array<double, 3> punctualIlluminanceAt(const PunctualSource& light,
                                            const std::array<double, 3>& p,
                                            std::array<double, 3>* to_light);

// What the stored bands hold of a unit delta's clamped cosine at t = n . l:
// sum over stored bands b of A_b (2b + 1) / (4 pi) P_b(t). residual = E_perp (max(0, t) - this).
double storedCosineBands(int stored_order, double t);

// residual(n) above for one lobe, given the highest stored band (2, 4 or 6; a file always
// stores 0-2). 0 and 1 (bands 0, or 0-1, alone) serve a reader that keeps fewer bands.
std::array<double, 3> punctualResidual(const PunctualLobe& lobe, int stored_order, double nx,
                                       double ny, double nz);
// The sum over `count` lobes (one probe's).
std::array<double, 3> punctualResidual(const PunctualLobe* lobes, size_t count, int stored_order,
                                       double nx, double ny, double nz);

}  // namespace probebake
