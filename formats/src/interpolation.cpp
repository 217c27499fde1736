// SPDX-License-Identifier: MIT
#include "probebake/interpolation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probebake/octahedral.h"

namespace probebake {
namespace {

using V = std::array<double, 3>;

V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Points within this (relative) tolerance of a facet count as inside, so a point on a shared
// facet is found in either cell with the same weights.
constexpr double kInsideTolerance = 1e-9;

}  // namespace

ProbeInterpolator::ProbeInterpolator(const ProbeFile& file)
    : file_(file), visibility_(file.visibility.resolution > 0) {
  shadow_map_of_.assign(file.punctual_sources.size(), nullptr);
  for (const auto& m : file.shadow_maps)
    if (m.source < shadow_map_of_.size()) shadow_map_of_[m.source] = &m;
  const HullCells& h = file.cells.hull;
  if (file.cells.dimension != 3 || h.vertices.empty()) return;
  outer_of_.assign(file.cells.vertices.size() * 4, -1);
  for (size_t o = 0; o < h.vertices.size(); ++o) {
    const auto& tet = file.cells.vertices[size_t(h.inner[o])];
    for (uint32_t j = 0; j < 4; ++j)
      if (std::find(h.vertices[o].begin(), h.vertices[o].end(), tet[j]) == h.vertices[o].end())
        outer_of_[size_t(h.inner[o]) * 4 + j] = int32_t(o);
  }
}

bool ProbeInterpolator::outerWeights(uint32_t o, const V& p, std::array<double, 3>* b) const {
  const HullCells& h = file_.cells.hull;
  V q[3], n[3];
  for (int j = 0; j < 3; ++j) {
    const auto& pp = file_.positions[h.vertices[o][size_t(j)]];
    const auto& nn = h.normals[h.vertices[o][size_t(j)]];
    q[j] = {pp[0], pp[1], pp[2]};
    n[j] = {nn[0], nn[1], nn[2]};
  }
  auto at = [&](int j, double t) { return V{q[j][0] + t * n[j][0], q[j][1] + t * n[j][1], q[j][2] + t * n[j][2]}; };
  // f(t): signed volume of the swept triangle and p; its first root t >= 0 is where the
  // triangle passes through p (a cubic in t).
  auto f = [&](double t) {
    const V a = at(0, t);
    return dot(cross(sub(at(1, t), a), sub(at(2, t), a)), sub(p, a));
  };
  const V e = sub(p, q[0]);
  const double scale = std::sqrt(dot(e, e)) + std::sqrt(dot(sub(q[1], q[0]), sub(q[1], q[0])));
  double lo = 0, flo = f(0);
  if (!(flo > 0)) return false;  // not on the outer side of this facet
  // Bracket the first sign change on a growing grid, then bisect.
  double hi = -1;
  for (int k = 1; k <= 60; ++k) {
    const double t = scale * 1e-3 * std::pow(1.35, k);
    if (f(t) <= 0) {
      hi = t;
      break;
    }
    lo = t;
  }
  if (hi < 0) return false;
  for (int it = 0; it < 44; ++it) {  // 1.35^-k bracket / 2^44: below float resolution
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  const V a = at(0, t), e1 = sub(at(1, t), a), e2 = sub(at(2, t), a), d = sub(p, a);
  const V nn = cross(e1, e2);
  const double n2 = dot(nn, nn);
  if (!(n2 > 0)) return false;
  const double b1 = dot(cross(d, e2), nn) / n2, b2 = dot(cross(e1, d), nn) / n2;
  *b = {1 - b1 - b2, b1, b2};
  return true;
}

bool ProbeInterpolator::locateOuter(int32_t start, const V& p, bool exhaustive,
                                    CellWeights* w) const {
  const HullCells& h = file_.cells.hull;
  auto accept = [&](uint32_t o, const std::array<double, 3>& b) {
    double sum = 0;
    std::array<double, 3> c{};
    for (int j = 0; j < 3; ++j) sum += c[size_t(j)] = std::max(0.0, b[size_t(j)]);
    w->cell = h.inner[o];
    w->outer = int32_t(o);
    w->count = 3;
    w->inside = false;
    for (int j = 0; j < 3; ++j) {
      w->probes[size_t(j)] = h.vertices[o][size_t(j)];
      w->weights[size_t(j)] = float(c[size_t(j)] / sum);
    }
    w->weights[3] = 0;
    w->probes[3] = 0;
  };
  int32_t o = start;
  std::array<double, 3> b{};
  for (size_t steps = 0; o >= 0 && steps <= h.vertices.size(); ++steps) {
    if (!outerWeights(uint32_t(o), p, &b)) break;
    int worst = 0;
    for (int j = 1; j < 3; ++j)
      if (b[size_t(j)] < b[size_t(worst)]) worst = j;
    if (b[size_t(worst)] >= -kInsideTolerance) {
      accept(uint32_t(o), b);
      return true;
    }
    o = h.neighbours[size_t(o)][size_t(worst)];
  }
  if (!exhaustive) {  // the cell the walk reached, clamped
    if (o >= 0 && outerWeights(uint32_t(o), p, &b)) {
      accept(uint32_t(o), b);
      return true;
    }
    return false;
  }
  // Exhaustive: the outer cell that holds p best.
  double best = -std::numeric_limits<double>::infinity();
  int32_t best_o = -1;
  std::array<double, 3> best_b{};
  for (uint32_t i = 0; i < h.vertices.size(); ++i) {
    if (!outerWeights(i, p, &b)) continue;
    const double lo = std::min({b[0], b[1], b[2]});
    if (lo > best) best = lo, best_o = int32_t(i), best_b = b;
  }
  if (best_o < 0) return false;
  accept(uint32_t(best_o), best_b);
  return true;
}

float depthMapVisibility(const Visibility& vis, const float* m, const std::array<float, 3>& q,
                         const std::array<float, 3>& pf) {
  if (m == nullptr) return 1.0f;
  const uint32_t r = vis.resolution;
  const double dx = pf[0] - q[0], dy = pf[1] - q[1], dz = pf[2] - q[2];
  const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(dist > 0)) return 1.0f;
  const auto st = octahedralEncode(float(dx / dist), float(dy / dist), float(dz / dist));
  // Bilinear over texel centres, clamped at the map's border.
  const double fx = std::clamp(double(st[0]) * r - 0.5, 0.0, double(r - 1));
  const double fy = std::clamp(double(st[1]) * r - 0.5, 0.0, double(r - 1));
  const uint32_t x0 = uint32_t(fx), y0 = uint32_t(fy);
  const uint32_t x1 = std::min(x0 + 1, r - 1), y1 = std::min(y0 + 1, r - 1);
  const double ax = fx - x0, ay = fy - y0;
  auto at = [&](uint32_t x, uint32_t y) { return vis.meanAndSquare(m, size_t(y) * r + x); };
  const auto m00 = at(x0, y0), m10 = at(x1, y0), m01 = at(x0, y1), m11 = at(x1, y1);
  double mv[2];
  for (int k = 0; k < 2; ++k)
    mv[k] = (1 - ay) * ((1 - ax) * m00[size_t(k)] + ax * m10[size_t(k)]) +
            ay * ((1 - ax) * m01[size_t(k)] + ax * m11[size_t(k)]);
  const double mean = mv[0], mean2 = mv[1];
  if (dist <= mean) return 1.0f;
  // A variance floor keeps a perfectly flat wall from turning the test into a step.
  const double var = std::max(mean2 - mean * mean, 1e-4 * mean * mean + 1e-12);
  const double t = dist - mean;
  const double cheb = var / (var + t * t);
  return float(cheb * cheb * cheb);
}

float ProbeInterpolator::visibilityOf(uint32_t probe, const std::array<float, 3>& pf) const {
  return depthMapVisibility(file_.visibility, file_.visibility.mapOf(probe), file_.positions[probe], pf);
}

void ProbeInterpolator::applyVisibility(CellWeights* w, const std::array<double, 3>& p) const {
  const std::array<float, 3> pf = {float(p[0]), float(p[1]), float(p[2])};
  double sum = 0;
  std::array<double, 4> v{};
  for (uint32_t j = 0; j < w->count; ++j) sum += v[j] = w->weights[j] * visibilityOf(w->probes[j], pf);
  if (!(sum > 1e-12)) return;  // every probe hidden: keep the geometric weights
  for (uint32_t j = 0; j < w->count; ++j) w->weights[j] = float(v[j] / sum);
}

std::array<double, 4> ProbeInterpolator::barycentric(uint32_t c, const V& p) const {
  const auto& cell = file_.cells.vertices[c];
  auto pos = [&](uint32_t j) {
    const auto& q = file_.positions[cell[j]];
    return V{q[0], q[1], q[2]};
  };
  std::array<double, 4> b{0, 0, 0, 0};
  switch (file_.cells.dimension) {
    case 0:
      b[0] = 1;
      break;
    case 1: {
      const V a = pos(0), e = sub(pos(1), a);
      const double t = dot(sub(p, a), e) / dot(e, e);
      b = {1 - t, t, 0, 0};
      break;
    }
    case 2: {
      const V a = pos(0), e1 = sub(pos(1), a), e2 = sub(pos(2), a), d = sub(p, a);
      const V n = cross(e1, e2);
      const double nn = dot(n, n);
      const double b1 = dot(cross(d, e2), n) / nn, b2 = dot(cross(e1, d), n) / nn;
      b = {1 - b1 - b2, b1, b2, 0};
      break;
    }
    default: {
      const V a = pos(0), e1 = sub(pos(1), a), e2 = sub(pos(2), a), e3 = sub(pos(3), a);
      const V d = sub(p, a);
      const double vol = dot(e1, cross(e2, e3));
      const double b1 = dot(d, cross(e2, e3)) / vol, b2 = dot(e1, cross(d, e3)) / vol,
                   b3 = dot(e1, cross(e2, d)) / vol;
      b = {1 - b1 - b2 - b3, b1, b2, b3};
    }
  }
  return b;
}

CellWeights ProbeInterpolator::weightsFor(uint32_t c, const std::array<double, 4>& b,
                                          bool inside) const {
  CellWeights w;
  w.cell = int32_t(c);
  w.count = file_.cells.dimension + 1;
  w.inside = inside;
  double sum = 0;
  std::array<double, 4> clamped{};
  for (uint32_t j = 0; j < w.count; ++j) sum += clamped[j] = std::max(0.0, b[j]);
  for (uint32_t j = 0; j < w.count; ++j) {
    w.probes[j] = file_.cells.vertices[c][j];
    w.weights[j] = float(sum > 0 ? clamped[j] / sum : 1.0 / w.count);
  }
  return w;
}

void ProbeInterpolator::buildHintGrid() {
  hint_grid_.clear();
  const auto& pos = file_.positions;
  if (pos.empty() || file_.cells.vertices.empty()) return;
  V lo{pos[0][0], pos[0][1], pos[0][2]}, hi = lo;
  for (const auto& q : pos)
    for (size_t k = 0; k < 3; ++k) lo[k] = std::min(lo[k], double(q[k])), hi[k] = std::max(hi[k], double(q[k]));
  // About four grid cells per probe over the axes the set spans (at most 2^24 cells).
  const double target = std::min<double>(4.0 * double(pos.size()), double(1u << 24));
  double volume = 1;
  int axes = 0;
  for (size_t k = 0; k < 3; ++k)
    if (hi[k] > lo[k]) volume *= hi[k] - lo[k], ++axes;
  const double side = axes ? std::pow(volume / target, 1.0 / axes) : 1.0;  // a grid cell's edge
  size_t total = 1;
  for (size_t k = 0; k < 3; ++k) {
    const double len = hi[k] - lo[k];
    hint_dims_[k] = len > 0 ? uint32_t(std::clamp(std::ceil(len / side), 1.0, 1024.0)) : 1;
    hint_origin_[k] = lo[k];
    hint_scale_[k] = len > 0 ? double(hint_dims_[k]) / len : 0.0;
    total *= hint_dims_[k];
  }
  hint_grid_.assign(total, 0);
  int32_t hint = 0;
  for (uint32_t z = 0; z < hint_dims_[2]; ++z)
    for (uint32_t y = 0; y < hint_dims_[1]; ++y)
      for (uint32_t x = 0; x < hint_dims_[0]; ++x) {
        const uint32_t c[3] = {x, y, z};
        std::array<float, 3> centre{};
        for (int k = 0; k < 3; ++k)
          centre[size_t(k)] = float(hint_scale_[size_t(k)] > 0
                                        ? hint_origin_[size_t(k)] + (c[k] + 0.5) / hint_scale_[size_t(k)]
                                        : hint_origin_[size_t(k)]);
        // Each walk starts from the previous grid cell's answer: a few steps a cell.
        const CellWeights w = locateGeometric(centre, hint, /*exhaustive=*/false);
        hint = w.cell >= 0 ? w.cell : hint;
        hint_grid_[(size_t(z) * hint_dims_[1] + y) * hint_dims_[0] + x] = hint;
      }
}

int32_t ProbeInterpolator::hintFor(const std::array<float, 3>& p) const {
  size_t index = 0;
  for (int k = 2; k >= 0; --k) {
    const double f = (double(p[size_t(k)]) - hint_origin_[size_t(k)]) * hint_scale_[size_t(k)];
    const uint32_t i = f > 0 ? uint32_t(std::min(f, double(hint_dims_[size_t(k)] - 1))) : 0;
    index = index * hint_dims_[size_t(k)] + i;
  }
  return hint_grid_[index];
}

CellWeights ProbeInterpolator::locate(const std::array<float, 3>& pf, int32_t hint,
                                      bool exhaustive) const {
  if (hint < 0 && !hint_grid_.empty()) hint = hintFor(pf);
  CellWeights w = locateGeometric(pf, hint, exhaustive);
  if (visibility_ && w.cell >= 0) applyVisibility(&w, {pf[0], pf[1], pf[2]});
  w.point = pf;
  return w;
}

CellWeights ProbeInterpolator::locateGeometric(const std::array<float, 3>& pf, int32_t hint,
                                               bool exhaustive) const {
  const auto& cells = file_.cells;
  const size_t m = cells.vertices.size();
  if (m == 0) return {};
  const V p{pf[0], pf[1], pf[2]};
  const uint32_t dim = cells.dimension;
  uint32_t c = hint >= 0 && size_t(hint) < m ? uint32_t(hint) : 0;
  // Walk: step across the facet opposite the most negative barycentric coordinate. The walk
  // ends inside a cell, at the hull, or (degenerate cycles) after m steps.
  uint32_t steps = 0;
  for (; steps <= m; ++steps) {
    const auto b = barycentric(c, p);
    uint32_t worst = 0;
    for (uint32_t j = 1; j <= dim; ++j)
      if (b[j] < b[worst]) worst = j;
    if (b[worst] >= -kInsideTolerance) {
      CellWeights w = weightsFor(c, b, true);
      w.steps = steps + 1;
      return w;
    }
    const int32_t next = cells.neighbours[c][worst];
    if (next < 0 && !outer_of_.empty()) {
      // Across a hull facet: extrapolate in the outer cells.
      CellWeights w;
      if (locateOuter(outer_of_[size_t(c) * 4 + worst], p, exhaustive, &w)) {
        w.steps = steps + 1;
        return w;
      }
    }
    if (next < 0) {  // at the hull: the point may be outside, or the walk was blocked
      if (!exhaustive) {
        CellWeights w = weightsFor(c, b, false);
        w.steps = steps + 1;
        return w;
      }
      break;
    }
    c = uint32_t(next);
  }
  // Robust fallback: the cell whose smallest barycentric coordinate is largest (the cell that
  // holds p if any does; otherwise the nearest, whose clamped weights are used).
  double best = -std::numeric_limits<double>::infinity();
  uint32_t best_cell = c;
  std::array<double, 4> best_b{};
  for (uint32_t i = 0; i < m; ++i) {
    const auto b = barycentric(i, p);
    double lo = b[0];
    for (uint32_t j = 1; j <= dim; ++j) lo = std::min(lo, b[j]);
    if (lo > best) best = lo, best_cell = i, best_b = b;
  }
  CellWeights w = weightsFor(best_cell, best_b, best >= -kInsideTolerance);
  w.steps = steps + 1 + uint32_t(m);
  return w;
}

ShRgb ProbeInterpolator::interpolate(const CellWeights& w) const {
  ShRgb out{};
  for (uint32_t j = 0; j < w.count; ++j)
    for (int k = 0; k < kShFloats; ++k)
      out[size_t(k)] += w.weights[j] * file_.radiance_sh[w.probes[j]][size_t(k)];
  return out;
}

std::array<float, 3> probeIrradiance(const ProbeFile& file, uint32_t probe, float nx, float ny,
                                     float nz) {
  auto e = irradianceFromRadianceSh(file.radiance_sh[probe], nx, ny, nz);
  if (file.sh_high.size() == file.radiance_sh.size()) {
    const auto h = irradianceFromHighBands(file.sh_high[probe], nx, ny, nz);
    for (int c = 0; c < 3; ++c) e[size_t(c)] += h[size_t(c)];
  }
  const auto r = punctualResidualOf(file, probe, nx, ny, nz);
  for (int c = 0; c < 3; ++c) e[size_t(c)] = float(double(e[size_t(c)]) + r[size_t(c)]);
  return e;
}

std::array<double, 3> punctualResidualOf(const ProbeFile& file, uint32_t probe, double nx,
                                         double ny, double nz) {
  if (file.lobes.empty()) return {0, 0, 0};
  const int order = file.sh_order.empty() ? kShOrderL2 : std::max<int>(kShOrderL2, file.sh_order[probe]);
  const uint32_t begin = file.lobe_begin[probe];
  return punctualResidual(file.lobes.data() + begin, file.lobe_begin[probe + 1] - begin, order,
                          nx, ny, nz);
}

ShHighRgb ProbeInterpolator::interpolateHigh(const CellWeights& w) const {
  ShHighRgb out{};
  if (file_.sh_high.size() != file_.positions.size()) return out;
  for (uint32_t j = 0; j < w.count; ++j)
    for (int k = 0; k < kShHighFloats; ++k)
      out[size_t(k)] += w.weights[j] * file_.sh_high[w.probes[j]][size_t(k)];
  return out;
}

std::array<float, 3> ProbeInterpolator::irradiance(const CellWeights& w,
                                                   const std::array<float, 3>& n) const {
  auto e = irradianceFromRadianceSh(interpolate(w), n[0], n[1], n[2]);
  if (file_.sh_high.size() == file_.positions.size()) {
    const auto h = irradianceFromHighBands(interpolateHigh(w), n[0], n[1], n[2]);
    for (int c = 0; c < 3; ++c) e[size_t(c)] += h[size_t(c)];
  }
  if (!file_.lobes.empty()) {
    double r[3] = {0, 0, 0};
    for (uint32_t j = 0; j < w.count; ++j) {
      const auto rj = punctualResidualOf(file_, w.probes[j], n[0], n[1], n[2]);
      for (int c = 0; c < 3; ++c) r[c] += double(w.weights[j]) * rj[size_t(c)];
    }
    if (!file_.lobe_source.empty()) {
      // A lobe that names its light: its own clamped cosine out (what the residual added),
      // the light at the point in, times the weights' share of the probes that see it.
      std::vector<double> seen(file_.punctual_sources.size(), 0.0);
      for (uint32_t j = 0; j < w.count; ++j) {
        const uint32_t probe = w.probes[j];
        for (uint32_t k = file_.lobe_begin[probe]; k < file_.lobe_begin[probe + 1]; ++k) {
          const uint32_t source = file_.lobe_source[k];
          if (source == kNoPunctualSource) continue;
          const PunctualLobe& lobe = file_.lobes[k];
          const double t = n[0] * lobe.direction[0] + n[1] * lobe.direction[1] + n[2] * lobe.direction[2];
          for (int c = 0; c < 3; ++c)
            r[c] -= double(w.weights[j]) * std::max(0.0, t) * lobe.illuminance[size_t(c)];
          seen[source] += double(w.weights[j]);
        }
      }
      // A probe outside a spot's cone or a light's range has no lobe without being in shadow:
      // the share counts only the probes the light reaches (all of them seeing it when none does).
      const std::array<double, 3> p{w.point[0], w.point[1], w.point[2]};
      for (size_t s = 0; s < seen.size(); ++s) {
        std::array<double, 3> l;
        const PunctualSource& light = file_.punctual_sources[s];
        const auto el = punctualIlluminanceAt(light, p, &l);
        if (el[0] <= 0 && el[1] <= 0 && el[2] <= 0) continue;
        double share = 1.0;
        if (const ShadowMap* map = shadow_map_of_[s]) {
          share = shadowMapVisibility(*map, p);
        } else {
          double reached = 0;
          for (uint32_t j = 0; j < w.count; ++j) {
            const auto& q = file_.positions[w.probes[j]];
            std::array<double, 3> lq;
            const auto eq = punctualIlluminanceAt(light, {q[0], q[1], q[2]}, &lq);
            if (eq[0] > 0 || eq[1] > 0 || eq[2] > 0) reached += double(w.weights[j]);
          }
          if (reached > 0) share = std::min(1.0, seen[s] / reached);
        }
        const double t = std::max(0.0, n[0] * l[0] + n[1] * l[1] + n[2] * l[2]);
        for (int c = 0; c < 3; ++c) r[c] += share * t * el[size_t(c)];
      }
    }
    for (int c = 0; c < 3; ++c) e[size_t(c)] = float(double(e[size_t(c)]) + r[c]);
  }
  return e;
}

ShRgb ProbeInterpolator::interpolateMany(const std::vector<std::array<float, 3>>& points) const {
  ShRgb out{};
  int32_t hint = -1;
  for (const auto& p : points) {
    const CellWeights w = locate(p, hint);
    hint = w.cell;
    const ShRgb sh = interpolate(w);
    for (int k = 0; k < kShFloats; ++k) out[size_t(k)] += sh[size_t(k)] / float(points.size());
  }
  return out;
}

}  // namespace probebake
