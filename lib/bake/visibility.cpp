// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/visibility.h"

#include <algorithm>
#include <cstring>

#include "core/parallel.h"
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
