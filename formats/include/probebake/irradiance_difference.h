// SPDX-License-Identifier: MIT
// The one measure of how far a probe's lighting is from a reference, used by `probebake
// compare`, by probe priority (leave-one-out pruning, refinement) and by the held-out
// evaluation:
//
//   d(got, want) = max over the 6 axis normals n and 3 channels c of |E_got(n, c) - E_want(n, c)|
//                  / max(floor, max over n, c of E_want(n, c))
//
// a relative irradiance difference (the same in any scene's units), scaled by the
// reference's own peak. `floor` keeps near-black references from dominating a set: use
// irradianceDifferenceFloor of the reference set.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "probebake/probe_file.h"
#include "probebake/sh.h"

namespace probebake {

// E at the 6 axis normals (kAxisNormals), RGB.
using AxisIrradiance = std::array<std::array<float, 3>, 6>;
AxisIrradiance axisIrradiance(const ShRgb& sh);
// Through the probe's full encoding (L2, plus bands 4 and 6 when the file stores them).
AxisIrradiance axisIrradiance(const ProbeFile& file, uint32_t probe);

double irradianceDifference(const AxisIrradiance& got, const AxisIrradiance& want, double floor);
double irradianceDifference(const ShRgb& got, const ShRgb& want, double floor);

// The largest irradiance over the 6 axis normals and 3 channels.
double peakAxisIrradiance(const AxisIrradiance& e);
double peakAxisIrradiance(const ShRgb& sh);

// 5% of the median peakAxisIrradiance over a reference set (0 for an empty set).
double irradianceDifferenceFloor(const std::vector<AxisIrradiance>& reference);
double irradianceDifferenceFloor(const std::vector<ShRgb>& reference);

}  // namespace probebake
