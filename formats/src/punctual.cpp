// SPDX-License-Identifier: MIT
#include "probebake/punctual.h"

#include <algorithm>
#include <cmath>

#include "probebake/sh.h"
#include "probebake/sh_high.h"

namespace probebake {

double storedCosineBands(int stored_order, double t) {
  // P_b(t) by the recurrence (b + 1) P_{b+1} = (2b + 1) t P_b - b P_{b-1}, b <= 6.
  double p[7] = {1.0, t};
  for (int b = 1; b < 6; ++b) p[b + 1] = ((2 * b + 1) * t * p[b] - b * p[b - 1]) / (b + 1);
  const double inv4pi = 0.0795774715459476679;
  double band = 0;
  for (int b = 0; b <= std::min(stored_order, 2); ++b) band += kShCosineLobe[b] * (2 * b + 1) * inv4pi * p[b];
  if (stored_order >= kShOrder4) band += kShCosineLobe4 * 9 * inv4pi * p[4];
  if (stored_order >= kShOrder6) band += kShCosineLobe6 * 13 * inv4pi * p[6];
  return band;
}

std::array<double, 3> punctualResidual(const PunctualLobe& lobe, int stored_order, double nx,
                                       double ny, double nz) {
  const double t = nx * lobe.direction[0] + ny * lobe.direction[1] + nz * lobe.direction[2];
  const double k = std::max(0.0, t) - storedCosineBands(stored_order, t);
  return {k * lobe.illuminance[0], k * lobe.illuminance[1], k * lobe.illuminance[2]};
}

double shadowMapVisibility(const ShadowMap& map, const std::array<double, 3>& p) {
  if (map.width == 0 || map.height == 0 || map.depth.size() != size_t(map.width) * map.height) return 1.0;
  double r[3], uu = 0, vv = 0, pu = 0, pv = 0, z = 0;
  for (int a = 0; a < 3; ++a) {
    r[a] = p[size_t(a)] - map.origin[size_t(a)];
    uu += double(map.u[size_t(a)]) * map.u[size_t(a)];
    vv += double(map.v[size_t(a)]) * map.v[size_t(a)];
    pu += r[a] * map.u[size_t(a)];
    pv += r[a] * map.v[size_t(a)];
    z += r[a] * map.direction[size_t(a)];
  }
  if (!(uu > 0) || !(vv > 0)) return 1.0;
  const double s = pu / uu, t = pv / vv;  // 0..1 across the map
  if (s < 0 || s > 1 || t < 0 || t > 1) return 1.0;
  const double bias = 2.0 * std::sqrt(uu / (double(map.width) * map.width) + vv / (double(map.height) * map.height));
  const double x = std::clamp(s * map.width - 0.5, 0.0, double(map.width - 1));
  const double y = std::clamp(t * map.height - 0.5, 0.0, double(map.height - 1));
  const uint32_t x0 = uint32_t(x), y0 = uint32_t(y);
  const uint32_t x1 = std::min(x0 + 1, map.width - 1), y1 = std::min(y0 + 1, map.height - 1);
  const double fx = x - x0, fy = y - y0;
  auto lit = [&](uint32_t i, uint32_t j) {
    return z <= double(map.depth[size_t(j) * map.width + i]) + bias ? 1.0 : 0.0;
  };
  return (1 - fy) * ((1 - fx) * lit(x0, y0) + fx * lit(x1, y0)) + fy * ((1 - fx) * lit(x0, y1) + fx * lit(x1, y1));
}

std::array<double, 3> punctualIlluminanceAt(const PunctualSource& light,
                                            const std::array<double, 3>& p,
                                            std::array<double, 3>* to_light) {
  if (light.type == 2) {
    for (int a = 0; a < 3; ++a) (*to_light)[size_t(a)] = -double(light.direction[size_t(a)]);
    return {light.intensity[0], light.intensity[1], light.intensity[2]};
  }
  double d[3], d2 = 0;
  for (int a = 0; a < 3; ++a) d[a] = double(light.position[size_t(a)]) - p[size_t(a)], d2 += d[a] * d[a];
  if (!(d2 > 0)) {
    *to_light = {0, 1, 0};
    return {0, 0, 0};
  }
  const double dist = std::sqrt(d2);
  for (int a = 0; a < 3; ++a) (*to_light)[size_t(a)] = d[a] / dist;
  double falloff = 1.0 / d2;
  if (light.range > 0) {
    const double r = dist / light.range;
    falloff *= std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
  }
  if (light.type == 1) {
    const double cd = -(light.direction[0] * (*to_light)[0] + light.direction[1] * (*to_light)[1] +
                        light.direction[2] * (*to_light)[2]);
    const double scale = 1.0 / std::max(0.001, double(light.cos_inner) - light.cos_outer);
    const double a = std::clamp((cd - light.cos_outer) * scale, 0.0, 1.0);
    falloff *= a * a;
  }
  return {light.intensity[0] * falloff, light.intensity[1] * falloff, light.intensity[2] * falloff};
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
