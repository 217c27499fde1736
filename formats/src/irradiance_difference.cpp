// SPDX-License-Identifier: MIT
#include "probebake/irradiance_difference.h"

#include <algorithm>
#include <cmath>

#include "probebake/interpolation.h"

namespace probebake {

AxisIrradiance axisIrradiance(const ShRgb& sh) {
  AxisIrradiance e;
  for (size_t k = 0; k < 6; ++k) {
    const auto& n = kAxisNormals[k];
    e[k] = irradianceFromRadianceSh(sh, n[0], n[1], n[2]);
  }
  return e;
}

AxisIrradiance axisIrradiance(const ProbeFile& file, uint32_t probe) {
  AxisIrradiance e;
  for (size_t k = 0; k < 6; ++k) {
    const auto& n = kAxisNormals[k];
    e[k] = probeIrradiance(file, probe, n[0], n[1], n[2]);
  }
  return e;
}

double irradianceDifference(const AxisIrradiance& got, const AxisIrradiance& want, double floor) {
  double worst = 0, scale = floor;
  for (size_t k = 0; k < 6; ++k)
    for (size_t c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(got[k][c]) - double(want[k][c])));
      scale = std::max(scale, double(want[k][c]));
    }
  if (worst == 0) return 0;
  return scale > 0 ? worst / scale : INFINITY;
}

double irradianceDifference(const ShRgb& got, const ShRgb& want, double floor) {
  return irradianceDifference(axisIrradiance(got), axisIrradiance(want), floor);
}

double peakAxisIrradiance(const AxisIrradiance& e) {
  double p = 0;
  for (const auto& axis : e)
    for (float v : axis) p = std::max(p, double(v));
  return p;
}

double peakAxisIrradiance(const ShRgb& sh) { return peakAxisIrradiance(axisIrradiance(sh)); }

double irradianceDifferenceFloor(const std::vector<AxisIrradiance>& reference) {
  if (reference.empty()) return 0;
  std::vector<double> peaks;
  peaks.reserve(reference.size());
  for (const auto& e : reference) peaks.push_back(peakAxisIrradiance(e));
  std::nth_element(peaks.begin(), peaks.begin() + long(peaks.size() / 2), peaks.end());
  return 0.05 * peaks[peaks.size() / 2];
}

double irradianceDifferenceFloor(const std::vector<ShRgb>& reference) {
  std::vector<AxisIrradiance> e;
  e.reserve(reference.size());
  for (const auto& s : reference) e.push_back(axisIrradiance(s));
  return irradianceDifferenceFloor(e);
}

}  // namespace probebake
