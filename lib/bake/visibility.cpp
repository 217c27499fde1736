// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/visibility.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/parallel.h"
#include "probebake/interpolation.h"
#include "probebake/octahedral.h"

namespace probebake {

Visibility computeDepthMoments(const RayTracer& tracer, const std::vector<glm::vec3>& positions,
                               uint32_t r, float max_distance) {
  Visibility vis;
  vis.resolution = r;
  vis.moments.assign(positions.size() * r * r * 2, 0.0f);
  constexpr int kSub = 2;  // 2 x 2 rays per texel
  parallelFor(positions.size(), 1, [&](size_t begin, size_t end) {
                      for (size_t p = begin; p != end; ++p) {
                        float* out = vis.moments.data() + p * r * r * 2;
                        for (uint32_t y = 0; y < r; ++y)
                          for (uint32_t x = 0; x < r; ++x) {
                            double sum = 0, sum2 = 0;
                            for (int j = 0; j < kSub; ++j)
                              for (int i = 0; i < kSub; ++i) {
                                const float s = (float(x) + (float(i) + 0.5f) / kSub) / float(r);
                                const float t = (float(y) + (float(j) + 0.5f) / kSub) / float(r);
                                const auto d = octahedralDecode(s, t);
                                Hit hit;
                                float dist = max_distance;
                                if (tracer.intersect(positions[p], {d[0], d[1], d[2]}, 0.0f,
                                                     max_distance, &hit))
                                  dist = hit.t;
                                sum += dist;
                                sum2 += double(dist) * dist;
                              }
                            const size_t k = (size_t(y) * r + x) * 2;
                            out[k] = float(sum / (kSub * kSub));
                            out[k + 1] = float(sum2 / (kSub * kSub));
                          }
                      }
                    });
  return vis;
}

// For each probe, the cells it is a vertex of: (cell << 1) | outer, in compressed rows.
struct Incidence {
  std::vector<uint32_t> begin;  // probes + 1
  std::vector<uint32_t> cells;
};

namespace {

using P3 = std::array<float, 3>;

Incidence incidenceOf(const Cells& cells, size_t probes) {
  Incidence inc;
  inc.begin.assign(probes + 1, 0);
  for (const auto& t : cells.vertices)
    for (uint32_t v : t) ++inc.begin[v + 1];
  for (const auto& f : cells.hull.vertices)
    for (uint32_t v : f) ++inc.begin[v + 1];
  for (size_t i = 0; i < probes; ++i) inc.begin[i + 1] += inc.begin[i];
  inc.cells.resize(inc.begin[probes]);
  std::vector<uint32_t> fill(inc.begin.begin(), inc.begin.end() - 1);
  for (size_t c = 0; c < cells.vertices.size(); ++c)
    for (uint32_t v : cells.vertices[c]) inc.cells[fill[v]++] = uint32_t(c) << 1;
  for (size_t c = 0; c < cells.hull.vertices.size(); ++c)
    for (uint32_t v : cells.hull.vertices[c]) inc.cells[fill[v]++] = uint32_t(c) << 1 | 1u;
  return inc;
}

// The sample points of one cell around probe slot `j` of `corners` (count corners): the
// lattice of step 1/4, where the probe's weight is 1/4, 1/2 or 3/4. Calls f(point, weight).
template <typename F>
void latticeAround(const P3* corners, int count, int j, F&& f) {
  int a[4] = {0, 0, 0, 0};
  for (a[0] = 0; a[0] <= 4; ++a[0])
    for (a[1] = 0; a[1] <= 4 - a[0]; ++a[1])
      for (a[2] = 0; a[2] <= 4 - a[0] - a[1]; ++a[2]) {
        a[3] = 4 - a[0] - a[1] - a[2];
        if (count == 3 && a[3] != 0) continue;
        if (a[j] == 0 || a[j] == 4) continue;
        P3 p{0, 0, 0};
        for (int k = 0; k < count; ++k)
          for (int d = 0; d < 3; ++d) p[size_t(d)] += 0.25f * float(a[k]) * corners[k][size_t(d)];
        f(p, 0.25 * a[j]);
      }
}

float distance(const P3& a, const P3& b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// Whether probe i's map changes its weight at some sample of its cells (compactVisibility).
bool mapMatters(const Visibility& vis, const float* map, size_t i,
                const std::vector<P3>& positions, const Cells& cells, const Incidence& inc) {
  const P3& q = positions[i];
  // The cells' sample points, collected once per probe.
  thread_local std::vector<std::pair<P3, float>> samples;
  samples.clear();
  float reach = 0;
  auto add = [&](const P3& p, double b) {
    samples.push_back({p, float(b)});
    reach = std::max(reach, distance(p, q));
  };
  for (uint32_t k = inc.begin[i]; k < inc.begin[i + 1]; ++k) {
    const uint32_t c = inc.cells[k] >> 1;
    P3 corners[4];
    int j = 0;
    if ((inc.cells[k] & 1u) == 0) {
      for (int s = 0; s < 4; ++s) {
        corners[s] = positions[cells.vertices[c][size_t(s)]];
        if (cells.vertices[c][size_t(s)] == i) j = s;
      }
      latticeAround(corners, 4, j, add);
      continue;
    }
    const auto& f = cells.hull.vertices[c];
    float edge = 0;
    for (int s = 0; s < 3; ++s) {
      edge = std::max(edge, distance(positions[f[size_t(s)]], positions[f[size_t((s + 1) % 3)]]));
      if (f[size_t(s)] == i) j = s;
    }
    for (float t : {0.25f, 0.5f, 1.0f}) {
      for (int s = 0; s < 3; ++s)
        for (int d = 0; d < 3; ++d)
          corners[s][size_t(d)] = positions[f[size_t(s)]][size_t(d)] +
                                  t * edge * cells.hull.normals[f[size_t(s)]][size_t(d)];
      latticeAround(corners, 3, j, add);
    }
  }
  // Nothing nearer than the farthest sample in any direction: visible at every sample.
  float nearest = 1e30f;
  for (size_t t = 0; t < vis.floatsPerMap() / 2; ++t) nearest = std::min(nearest, map[t * 2]);
  if (reach <= nearest) return false;
  for (const auto& [p, b] : samples)
    if (b * (1.0 - depthMapVisibility(vis, map, q, p)) > kVisibilityMapNeed) return true;
  return false;
}

}  // namespace

float largestMean(const float* moments, size_t floats) {
  float far = 0;
  for (size_t t = 0; t < floats; t += 2) far = std::max(far, moments[t]);
  return far;
}

VisibilityCompactor::VisibilityCompactor(uint32_t resolution, float far,
                                         const std::vector<P3>& positions, const Cells& cells)
    : positions_(positions), cells_(cells) {
  vis_.resolution = resolution;
  int e = 0;
  std::frexp(std::max(far, 1e-6f), &e);
  vis_.scale = std::ldexp(1.0f, e);  // a power of two above every mean
  vis_.half = true;
  vis_.map_of.assign(positions.size(), kNoVisibilityMap);
  if (cells.dimension == 3) incidence_ = std::make_unique<Incidence>(incidenceOf(cells, positions.size()));
}

VisibilityCompactor::~VisibilityCompactor() = default;

void VisibilityCompactor::round(std::vector<float>* maps) const {
  const float scale = vis_.scale;
  auto half = [&](double v) { return halfToFloat(floatToHalf(float(v / scale))) * scale; };
  parallelFor(maps->size() / 2, 4096, [&](size_t begin, size_t end) {
    for (size_t t = begin; t != end; ++t) {
      const double mean = (*maps)[t * 2], square = (*maps)[t * 2 + 1];
      (*maps)[t * 2] = half(mean);
      (*maps)[t * 2 + 1] = half(std::sqrt(std::max(0.0, square - mean * mean)));
    }
  });
}

size_t VisibilityCompactor::decide(size_t first, std::vector<float>* maps) {
  const size_t per = vis_.floatsPerMap(), count = maps->size() / per;
  round(maps);
  std::vector<uint8_t> need(count, 1);
  if (incidence_)
    parallelFor(count, 64, [&](size_t begin, size_t end) {
      for (size_t i = begin; i != end; ++i)
        need[i] = mapMatters(vis_, maps->data() + i * per, first + i, positions_, cells_, *incidence_);
    });
  size_t kept = 0;
  for (size_t i = 0; i < count; ++i) {
    if (!need[i]) continue;
    vis_.map_of[first + i] = kept_ + uint32_t(kept);
    if (kept != i)
      std::copy(maps->begin() + std::ptrdiff_t(i * per), maps->begin() + std::ptrdiff_t((i + 1) * per),
                maps->begin() + std::ptrdiff_t(kept * per));
    ++kept;
  }
  kept_ += uint32_t(kept);
  maps->resize(kept * per);
  return kept;
}

void VisibilityCompactor::reserve(size_t maps) {
  incidence_.reset();  // decide() is done
  vis_.moments.reserve(maps * vis_.floatsPerMap());
}

void VisibilityCompactor::keep(size_t first, std::vector<float>* maps) {
  const size_t per = vis_.floatsPerMap(), count = maps->size() / per;
  round(maps);
  for (size_t i = 0; i < count; ++i)
    if (vis_.map_of[first + i] != kNoVisibilityMap)
      vis_.moments.insert(vis_.moments.end(), maps->begin() + std::ptrdiff_t(i * per),
                          maps->begin() + std::ptrdiff_t((i + 1) * per));
}

Visibility VisibilityCompactor::finish() { return std::move(vis_); }

Visibility compactVisibility(Visibility dense, const std::vector<P3>& positions, const Cells& cells) {
  if (dense.resolution == 0 || dense.half) return dense;
  VisibilityCompactor compactor(dense.resolution, largestMean(dense.moments.data(), dense.moments.size()),
                                positions, cells);
  compactor.decide(0, &dense.moments);
  Visibility v = compactor.finish();
  v.moments = std::move(dense.moments);
  v.moments.shrink_to_fit();
  return v;
}

DepthMomentCache::Key DepthMomentCache::keyOf(const glm::vec3& p) {
  Key k;
  std::memcpy(k.data(), &p.x, sizeof(float));
  std::memcpy(k.data() + 1, &p.y, sizeof(float));
  std::memcpy(k.data() + 2, &p.z, sizeof(float));
  return k;
}

void DepthMomentCache::add(const std::vector<glm::vec3>& positions, const float* maps) {
  const size_t n = floatsPerMap();
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!index_.emplace(keyOf(positions[i]), maps_.size() / std::max<size_t>(1, n)).second) continue;
    maps_.insert(maps_.end(), maps + i * n, maps + (i + 1) * n);
  }
}

void DepthMomentCache::add(const std::vector<glm::vec3>& positions, std::vector<float>&& maps) {
  if (!maps_.empty() || maps.size() != positions.size() * floatsPerMap()) {
    add(positions, maps.data());
    return;
  }
  maps_ = std::move(maps);  // map i is position i's; a repeated position keeps its first map
  for (size_t i = 0; i < positions.size(); ++i) index_.emplace(keyOf(positions[i]), i);
}

Visibility DepthMomentCache::of(const std::vector<glm::vec3>& positions) {
  std::vector<glm::vec3> missing;
  for (const auto& p : positions)
    if (!index_.count(keyOf(p))) missing.push_back(p);
  if (!missing.empty()) {
    const Visibility traced = computeDepthMoments(tracer_, missing, resolution_, max_distance_);
    add(missing, traced.moments.data());
  }
  const size_t n = floatsPerMap();
  Visibility vis;
  vis.resolution = resolution_;
  vis.moments.resize(positions.size() * n);
  for (size_t i = 0; i < positions.size(); ++i) {
    const float* map = maps_.data() + index_.at(keyOf(positions[i])) * n;
    std::copy(map, map + n, vis.moments.begin() + std::ptrdiff_t(i * n));
  }
  return vis;
}

}  // namespace probebake
