// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/sh_order.h"

#include <algorithm>
#include <cmath>

#include "probebake/punctual.h"

namespace probebake {

void truncateHighBands(uint8_t order, ShHighRgb* high) {
  for (int k = shHighCoefficientsOf(order); k < kShHighCoefficients; ++k)
    for (int c = 0; c < 3; ++c) (*high)[size_t(k * 3 + c)] = 0.0f;
}

void appendShOrders(const std::vector<ProbeBake>& baked, const std::vector<glm::vec3>& normals,
                    ShOrderMode mode, double target, bool with_lobes, std::vector<uint8_t>* orders,
                    std::vector<ShHighRgb>* high) {
  for (const ProbeBake& b : baked) {
    orders->push_back(chooseShOrder(b, normals, mode, target, with_lobes));
    high->push_back(b.high);
    truncateHighBands(orders->back(), &high->back());
  }
}

void endShOrders(std::vector<uint8_t>* orders, std::vector<ShHighRgb>* high) {
  if (std::all_of(orders->begin(), orders->end(), [](uint8_t o) { return o == kShOrderL2; })) {
    std::vector<uint8_t>().swap(*orders);
    std::vector<ShHighRgb>().swap(*high);
  }
}

void shOrdersOf(const std::vector<ProbeBake>& baked, const std::vector<glm::vec3>& normals,
                ShOrderMode mode, double target, bool with_lobes, std::vector<uint8_t>* orders,
                std::vector<ShHighRgb>* high) {
  orders->clear();
  high->clear();
  appendShOrders(baked, normals, mode, target, with_lobes, orders, high);
  endShOrders(orders, high);
}

void startPunctualLobes(const std::vector<PunctualLight>& lights, ProbeFile* file) {
  file->lobe_begin.assign(1, 0);
  file->lobes.clear();
  file->lobe_source.clear();
  file->punctual_sources.clear();
  // The sources are the scene's lights baked `all`, in order: a lobe's light index is its
  // source (bake.cpp). The others' direct light is not in the file.
  for (const PunctualLight& l : lights) {
    if (l.bake != LightBake::kAll) continue;
    PunctualSource s;
    s.type = l.type == PunctualLight::Type::kDirectional ? 2u : l.type == PunctualLight::Type::kSpot ? 1u : 0u;
    s.position = {l.position.x, l.position.y, l.position.z};
    s.intensity = {l.intensity.x, l.intensity.y, l.intensity.z};
    s.direction = {l.direction.x, l.direction.y, l.direction.z};
    s.cos_inner = l.cos_inner;
    s.cos_outer = l.cos_outer;
    s.range = l.range;
    file->punctual_sources.push_back(s);
  }
}

void appendPunctualLobes(const std::vector<ProbeBake>& baked, ProbeFile* file) {
  for (const ProbeBake& b : baked) {
    file->lobes.insert(file->lobes.end(), b.lobes.begin(), b.lobes.end());
    file->lobe_begin.push_back(uint32_t(file->lobes.size()));
    file->lobe_source.insert(file->lobe_source.end(), b.lobe_lights.begin(), b.lobe_lights.end());
  }
}

void endPunctualLobes(ProbeFile* file) {
  if (file->lobes.empty()) file->lobe_begin.clear();
  if (file->lobes.empty() || file->lobe_source.size() != file->lobes.size()) {
    file->lobe_source.clear();
    file->punctual_sources.clear();
  }
}

void punctualLobesOf(const std::vector<PunctualLight>& lights, const std::vector<ProbeBake>& baked,
                     ProbeFile* file) {
  startPunctualLobes(lights, file);
  appendPunctualLobes(baked, file);
  endPunctualLobes(file);
}

double peakIrradiance(const std::vector<glm::vec3>& irradiance) {
  double peak = 0;
  for (const auto& v : irradiance) peak = std::max<double>(peak, std::max({v.x, v.y, v.z}));
  return peak;
}

ShOrderErrors shOrderErrors(const ProbeBake& b, const std::vector<glm::vec3>& normals, bool with_lobes) {
  ShOrderErrors e;
  if (b.irradiance.size() != normals.size() || normals.empty()) return e;
  const double peak = peakIrradiance(b.irradiance);
  if (!(peak > 0)) return e;
  for (size_t k = 0; k < normals.size(); ++k) {
    const glm::vec3& n = normals[k];
    // With exact punctual lobes, each order's reading adds what its bands miss of them.
    auto lobes = [&](int order) {
      return punctualResidual(b.lobes.data(), with_lobes ? b.lobes.size() : 0, order, n.x, n.y, n.z);
    };
    auto plus = [](std::array<float, 3> v, const std::array<double, 3>& r) {
      for (int c = 0; c < 3; ++c) v[size_t(c)] = float(double(v[size_t(c)]) + r[size_t(c)]);
      return v;
    };
    const auto r2 = lobes(kShOrderL2), r4 = lobes(kShOrder4), r6 = lobes(kShOrder6);
    const auto l2 = plus(irradianceFromRadianceSh(b.radiance_sh, n.x, n.y, n.z), r2);
    ShRgb low = b.radiance_sh;
    for (int i = 3; i < kShFloats; ++i) low[size_t(i)] = 0;  // band 0
    const auto l0 = plus(irradianceFromRadianceSh(low, n.x, n.y, n.z), lobes(kShOrderL0));
    for (int i = 3; i < 12; ++i) low[size_t(i)] = b.radiance_sh[size_t(i)];  // + band 1
    const auto l1 = plus(irradianceFromRadianceSh(low, n.x, n.y, n.z), lobes(kShOrderL1));
    const auto y = shHighBasis(n.x, n.y, n.z);
    double band4[3] = {}, band6[3] = {}, var4[3] = {}, var6[3] = {};
    for (int i = 0; i < kShHighCoefficients; ++i) {
      const bool four = i < kShBand4Coefficients;
      const double w = (four ? kShCosineLobe4 : kShCosineLobe6) * y[size_t(i)];
      for (int c = 0; c < 3; ++c) {
        const double v = w * b.high[size_t(i * 3 + c)], se = w * b.high_stderr[size_t(i * 3 + c)];
        (four ? band4 : band6)[c] += v;
        (four ? var4 : var6)[c] += se * se;
      }
    }
    for (int c = 0; c < 3; ++c) {
      const double exact = b.irradiance[k][c];
      e.l0 = std::max(e.l0, std::abs(l0[size_t(c)] - l2[size_t(c)]) / peak);
      e.l1 = std::max(e.l1, std::abs(l1[size_t(c)] - l2[size_t(c)]) / peak);
      e.l2 = std::max(e.l2, std::abs(l2[size_t(c)] - exact) / peak);
      const double l2_bare = l2[size_t(c)] - r2[size_t(c)];
      e.band4 = std::max(e.band4, std::abs(l2_bare + band4[c] + r4[size_t(c)] - exact) / peak);
      e.band6 = std::max(e.band6, std::abs(l2_bare + band4[c] + band6[c] + r6[size_t(c)] - exact) / peak);
      e.noise4 = std::max(e.noise4, std::sqrt(var4[c]) / peak);
      e.noise6 = std::max(e.noise6, std::sqrt(var6[c]) / peak);
    }
  }
  return e;
}

uint8_t chooseShOrder(const ProbeBake& b, const std::vector<glm::vec3>& normals, ShOrderMode mode,
                      double target, bool with_lobes) {
  switch (mode) {
    case ShOrderMode::kL2: return kShOrderL2;
    case ShOrderMode::kBand4: return kShOrder4;
    case ShOrderMode::kBand6: return kShOrder6;
    case ShOrderMode::kAuto: break;
  }
  const ShOrderErrors e = shOrderErrors(b, normals, with_lobes);
  // Where L2 is the choice, the bands it can drop: those that change its irradiance by less
  // than the target. Judged against L2, not the exact estimate, whose noise would otherwise
  // count against every lower order (a noisy band 2 changes more than the target: it stays).
  auto lowest = [&] {
    return e.l0 <= target ? kShOrderL0 : e.l1 <= target ? kShOrderL1 : kShOrderL2;
  };
  if (e.l2 <= target) return lowest();
  if (!(e.band4 < e.l2 - 2 * e.noise4)) return lowest();  // band 4 does not pay for its noise
  if (e.band4 <= target) return kShOrder4;
  return e.band6 < e.band4 - 2 * e.noise6 ? kShOrder6 : kShOrder4;
}

}  // namespace probebake
