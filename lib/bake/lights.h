// SPDX-License-Identifier: AGPL-3.0-or-later
// Light sampling for next-event estimation: emissive triangles chosen in proportion to their
// power (a CDF with binary search: deterministic, O(log n)), areas sampled uniformly; and the
// KHR_lights_punctual falloff laws.
//
// Many lights (docs/scale.md "Scale"): in a scene of many rooms each lit by its own panel, a point
// sees one panel of dozens, and power alone picks an occluded one nearly every time (72% of a
// 64-room interior's probes ran to the path cap). With a tracer and at least
// kSpatialMinEmitters emissive triangles, the table also keeps a voxel grid over the scene:
// per voxel, each emitter cluster's share is 0.8 x its estimated contribution there (power x
// cosine / distance^2, times the visibility of a few fixed rays from the voxel) plus 0.2 x its
// share of power, so every emitter keeps a non-zero probability everywhere (unbiased) while
// the lit room's panel gets most samples. The density a sample had is the density of the
// voxel of the point it was drawn from, so MIS weights stay exact.
#pragma once

#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "bake/ray_tracer.h"
#include "import/scene.h"

namespace probebake {

class EmitterTable {
 public:
  explicit EmitterTable(const Scene& scene);
  // With the spatial grid when the scene has kSpatialMinEmitters emissive triangles or more.
  EmitterTable(const Scene& scene, const RayTracer& tracer);
  bool empty() const { return triangles_.empty(); }
  bool spatial() const { return !voxel_cdf_.empty(); }
  uint64_t buildRays() const { return build_rays_; }
  static constexpr size_t kSpatialMinEmitters = 16;
  static constexpr size_t kMaxClusters = 256;
  static constexpr uint32_t kGridCells = 32;  // voxels along the scene's longest extent

  struct Sample {
    uint32_t triangle;
    glm::vec3 point;
    float pdf_area;  // selection probability / area, per m^2 (scene units^2)
    float u, v;      // barycentrics of `point` (Hit's convention)
  };
  // Picks an emitter with u0 and a uniform point on it with (u1, u2), all in [0, 1), for a
  // point at `from`.
  Sample sample(const glm::vec3& from, float u0, float u1, float u2) const;
  // Density in solid angle, seen from `from`, of sampling `point` on `triangle` whose unit
  // normal is `normal`; 0 when the triangle is not an emitter.
  float pdfSolidAngle(uint32_t triangle, const glm::vec3& from, const glm::vec3& point,
                      const glm::vec3& normal) const;

 private:
  const Scene& scene_;
  std::vector<uint32_t> triangles_;  // emissive triangle ids
  std::vector<double> cdf_;          // cumulative power, normalised to 1
  std::vector<float> pdf_area_;      // per scene triangle: P(select) / area, 0 if not emissive
  // The spatial grid (empty: power alone). Emitters are grouped in clusters (contiguous in
  // cluster_order_); a voxel holds a CDF over clusters, a cluster one over its emitters.
  size_t voxelOf(const glm::vec3& p) const;
  uint32_t sampleInCluster(uint32_t cluster, double u) const;
  std::vector<uint32_t> cluster_order_;     // emitter indices, cluster by cluster
  std::vector<uint32_t> cluster_begin_;     // clusters + 1 offsets into cluster_order_
  std::vector<double> in_cluster_cdf_;      // along cluster_order_, per cluster to 1
  std::vector<float> in_cluster_prob_;      // per scene triangle: P(triangle | its cluster) / area
  std::vector<uint32_t> cluster_of_;        // per scene triangle (emitters only)
  std::vector<double> voxel_cdf_;           // voxels x clusters
  std::vector<float> voxel_prob_;           // voxels x clusters
  glm::vec3 grid_lo_{0.0f}, grid_cell_{1.0f};
  glm::ivec3 grid_dims_{0};
  uint64_t build_rays_ = 0;
};

// Illuminance at normal incidence (lux per channel) that `light` delivers to `point`, and the
// unit direction from the point towards the light with the distance to it (infinite for
// directional lights). Visibility is the caller's. Falloff as KHR_lights_punctual defines:
// inverse square, the range window clamp(1 - (d/range)^4, 0, 1), and for spot lights the
// squared linear ramp between cos(outer) and cos(inner).
glm::vec3 punctualIlluminance(const PunctualLight& light, const glm::vec3& point,
                              glm::vec3* to_light, float* distance);

// Power heuristic with beta = 2 (Veach 1997). Where the squares leave float range (an emitter
// seen edge-on from a million units away has a density of 1e19), the same weight from the
// ratio of the densities, which cannot overflow.
inline float powerHeuristic(float pdf_a, float pdf_b) {
  const float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
  if (std::isfinite(a + b)) return a + b > 0 ? a / (a + b) : 0.0f;
  if (!(pdf_a >= 0.0f && pdf_b >= 0.0f)) return 0.0f;
  if (std::isinf(pdf_a) && std::isinf(pdf_b)) return 0.5f;
  if (pdf_a >= pdf_b) {
    const float r = pdf_b / pdf_a;
    return 1.0f / (1.0f + r * r);
  }
  const float r = pdf_a / pdf_b;
  return r * r / (1.0f + r * r);
}

}  // namespace probebake
