// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/probe_denoise.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace probebake {
namespace {

// Cells by vertex, as offsets into one list.
struct Incidence {
  std::vector<size_t> first;  // per probe, then one past the end
  std::vector<uint32_t> cells;
};

Incidence incidenceOf(const Cells& cells, size_t probes) {
  Incidence in;
  in.first.assign(probes + 1, 0);
  for (const auto& c : cells.vertices)
    for (uint32_t v : c)
      if (v != kNoIndex && v < probes) ++in.first[v + 1];
  for (size_t i = 0; i < probes; ++i) in.first[i + 1] += in.first[i];
  in.cells.resize(in.first[probes]);
  std::vector<size_t> at(in.first.begin(), in.first.end() - 1);
  for (uint32_t c = 0; c < cells.vertices.size(); ++c)
    for (uint32_t v : cells.vertices[c])
      if (v != kNoIndex && v < probes) in.cells[at[v]++] = c;
  return in;
}

// Minimum-norm weights predicting probe i linearly from `nb` (sum 1, zero first moment about
// x_i); false when the neighbours do not span space (then no fit).
bool linearWeights(const std::vector<glm::vec3>& positions, size_t i, const std::vector<uint32_t>& nb,
                   std::vector<double>* w) {
  const glm::dvec3 xi(positions[i]);
  double h = 0;
  for (uint32_t j : nb) h += glm::dot(glm::dvec3(positions[j]) - xi, glm::dvec3(positions[j]) - xi);
  h = std::sqrt(h / double(nb.size()));
  if (!(h > 0)) return false;
  glm::dmat4 m(0.0);
  for (uint32_t j : nb) {
    const glm::dvec4 u(1.0, (glm::dvec3(positions[j]) - xi) / h);
    m += glm::outerProduct(u, u);
  }
  if (!(std::abs(glm::determinant(m)) > 1e-9 * std::pow(double(nb.size()), 4))) return false;
  const glm::dvec4 z = glm::inverse(m) * glm::dvec4(1, 0, 0, 0);
  w->resize(nb.size());
  for (size_t k = 0; k < nb.size(); ++k)
    (*w)[k] = glm::dot(glm::dvec4(1.0, (glm::dvec3(positions[nb[k]]) - xi) / h), z);
  return true;
}

}  // namespace

void denoiseProbes(const RayTracer& tracer, const std::vector<glm::vec3>& positions, const Cells& cells,
                   std::vector<ProbeBake>* baked, DenoiseStats* stats,
                   const std::vector<uint8_t>* keep) {
  const size_t n = baked->size();
  *stats = DenoiseStats{};
  stats->probes = n;
  if (n < 5 || positions.size() != n) return;
  const Incidence in = incidenceOf(cells, n);
  // Every probe's estimated part and its errors, as baked: the fits read only these, so the
  // result does not depend on which probes were shrunk first.
  std::vector<ShRgb> raw(n), raw_s(n);
  for (size_t i = 0; i < n; ++i) {
    raw_s[i] = (*baked)[i].radiance_sh_stderr;
    const ShRgb exact = punctualSh((*baked)[i]);
    for (int k = 0; k < kShFloats; ++k) raw[i][size_t(k)] = (*baked)[i].radiance_sh[size_t(k)] - exact[size_t(k)];
  }
  std::vector<double> kept(n, -1.0);  // per shrunk probe: its mean s'^2 / s^2; -1: left
  parallelFor(n, 256, [&](size_t begin, size_t end) {
    std::vector<uint32_t> nb;
    std::vector<double> w;
    for (size_t i = begin; i != end; ++i) {
      if (keep && i < keep->size() && (*keep)[i]) continue;
      nb.clear();
      for (size_t c = in.first[i]; c < in.first[i + 1]; ++c)
        for (uint32_t v : cells.vertices[in.cells[c]])
          if (v != kNoIndex && v != i) nb.push_back(v);
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      // Only neighbours the probe sees: light behind a wall says nothing about its own.
      nb.erase(std::remove_if(nb.begin(), nb.end(),
                              [&](uint32_t j) {
                                const glm::vec3 d = positions[j] - positions[i];
                                const float len = glm::length(d);
                                return !(len > 0) || tracer.occluded(positions[i], d / len, 0.0f, len);
                              }),
               nb.end());
      if (nb.size() < 4 || !linearWeights(positions, i, nb, &w)) continue;
      const ShRgb& s = raw_s[i];
      double p[kShFloats], v[kShFloats], chi2 = 0;
      int dof = 0;
      for (int k = 0; k < kShFloats; ++k) {
        double pk = 0, vk = 0;
        for (size_t j = 0; j < nb.size(); ++j) {
          pk += w[j] * double(raw[nb[j]][size_t(k)]);
          const double sj = double(raw_s[nb[j]][size_t(k)]);
          vk += w[j] * w[j] * sj * sj;
        }
        p[k] = pk;
        v[k] = vk;
        const double var = double(s[size_t(k)]) * double(s[size_t(k)]) + vk;
        const double d = double(raw[i][size_t(k)]) - pk;
        if (var > 0) {
          chi2 += d * d / var;
          ++dof;
        } else if (d != 0) {
          chi2 = INFINITY;  // an exact value the fit misses
        }
      }
      if (dof == 0 || !(chi2 <= double(dof))) continue;
      ProbeBake& b = (*baked)[i];
      double ratio = 0;
      for (int k = 0; k < kShFloats; ++k) {
        const double sk2 = double(s[size_t(k)]) * double(s[size_t(k)]);
        if (!(sk2 > 0)) continue;
        const double d = double(raw[i][size_t(k)]) - p[k];
        const double lambda = sk2 / (sk2 + v[k]);
        b.radiance_sh[size_t(k)] -= float(lambda * d);
        const double var = (1 - lambda) * (1 - lambda) * sk2 + lambda * lambda * v[k];
        b.radiance_sh_stderr[size_t(k)] = float(std::sqrt(var));
        ratio += var / sk2;
      }
      kept[i] = ratio / double(dof);
    }
  });
  double sum = 0;
  for (size_t i = 0; i < n; ++i)
    if (kept[i] >= 0) {
      ++stats->shrunk;
      sum += kept[i];
    }
  if (stats->shrunk > 0) stats->variance_kept = sum / double(stats->shrunk);
}

}  // namespace probebake
