// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/lights.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include "core/parallel.h"
#include "core/sampling.h"

namespace probebake {

EmitterTable::EmitterTable(const Scene& scene) : scene_(scene) {
  pdf_area_.assign(scene.triangles.size(), 0.0f);
  std::vector<double> power;
  std::vector<double> area;
  for (uint32_t i = 0; i < scene.triangles.size(); ++i) {
    // The factor bounds a textured emitter's radiance: its texels only scale it down, so the
    // table samples every point that can emit (unbiased; texture-weighted power would only
    // lower variance).
    const Material& m = scene.materials[scene.triangle_material[i]];
    const double peak = std::max({m.emission.x, m.emission.y, m.emission.z});
    if (!(peak > 0)) continue;
    const double ar = scene.triangleArea(i);
    // Power ~ mean channel radiance x area x faces: every channel gets its share of samples
    // (luminance would starve saturated blue emitters).
    const double mean = (double(m.emission.x) + m.emission.y + m.emission.z) / 3.0;
    power.push_back(mean * ar * (m.double_sided ? 2.0 : 1.0));
    area.push_back(ar);
    triangles_.push_back(i);
  }
  double total = 0;
  for (double p : power) total += p;
  cdf_.resize(power.size());
  double run = 0;
  for (size_t i = 0; i < power.size(); ++i) {
    run += power[i];
    cdf_[i] = run / total;
    pdf_area_[triangles_[i]] = float(power[i] / total / area[i]);
  }
  if (!cdf_.empty()) cdf_.back() = 1.0;
}

namespace {

// Morton code of a point in [0, 1)^3 at 10 bits an axis.
uint32_t morton(const glm::vec3& q) {
  auto spread = [](uint32_t x) {
    x &= 0x3FF;
    x = (x | (x << 16)) & 0x30000FF;
    x = (x | (x << 8)) & 0x300F00F;
    x = (x | (x << 4)) & 0x30C30C3;
    x = (x | (x << 2)) & 0x9249249;
    return x;
  };
  const glm::uvec3 c = glm::uvec3(glm::clamp(q, glm::vec3(0.0f), glm::vec3(0.999f)) * 1024.0f);
  return spread(c.x) | (spread(c.y) << 1) | (spread(c.z) << 2);
}

// The first index i of [begin, end) with cdf[i] > u (the last one when none is).
size_t pickInRange(const double* cdf, size_t n, double u) {
  const size_t i = size_t(std::upper_bound(cdf, cdf + n, u) - cdf);
  return std::min(i, n - 1);
}

}  // namespace

EmitterTable::EmitterTable(const Scene& scene, const RayTracer& tracer) : EmitterTable(scene) {
  const size_t emitters = triangles_.size();
  if (emitters < kSpatialMinEmitters) return;
  // Powers and centroids again (the global table keeps only the CDF).
  std::vector<double> power(emitters);
  std::vector<glm::vec3> centroid(emitters);
  for (size_t i = 0; i < emitters; ++i) {
    power[i] = cdf_[i] - (i ? cdf_[i - 1] : 0.0);
    const auto& t = scene.triangles[triangles_[i]];
    centroid[i] = (scene.vertices[t.x] + scene.vertices[t.y] + scene.vertices[t.z]) / 3.0f;
  }
  // Clusters: single emitters, or runs of the Morton order when there are more than kMaxClusters.
  const glm::vec3 lo = scene.bounds.min, ext = glm::max(scene.bounds.max - scene.bounds.min, glm::vec3(1e-30f));
  cluster_order_.resize(emitters);
  std::iota(cluster_order_.begin(), cluster_order_.end(), 0u);
  const size_t clusters = std::min(emitters, kMaxClusters);
  if (clusters < emitters) {
    std::vector<uint32_t> code(emitters);
    for (size_t i = 0; i < emitters; ++i) code[i] = morton((centroid[i] - lo) / ext);
    std::stable_sort(cluster_order_.begin(), cluster_order_.end(),
                     [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
  }
  cluster_begin_.resize(clusters + 1);
  for (size_t k = 0; k <= clusters; ++k) cluster_begin_[k] = uint32_t(k * emitters / clusters);
  in_cluster_cdf_.resize(emitters);
  in_cluster_prob_.assign(scene.triangles.size(), 0.0f);
  cluster_of_.assign(scene.triangles.size(), 0);
  std::vector<double> cluster_power(clusters, 0.0);
  std::vector<uint32_t> representative(clusters);  // the cluster's most powerful emitter
  for (size_t k = 0; k < clusters; ++k) {
    double sum = 0, best = -1;
    for (uint32_t j = cluster_begin_[k]; j < cluster_begin_[k + 1]; ++j) sum += power[cluster_order_[j]];
    double run = 0;
    for (uint32_t j = cluster_begin_[k]; j < cluster_begin_[k + 1]; ++j) {
      const uint32_t e = cluster_order_[j];
      run += power[e];
      in_cluster_cdf_[j] = sum > 0 ? run / sum : double(j + 1 - cluster_begin_[k]) /
                                                     double(cluster_begin_[k + 1] - cluster_begin_[k]);
      const uint32_t tri = triangles_[e];
      // pdf_area_ is P(e) / area = power / total / area; P(e | cluster) / area follows.
      in_cluster_prob_[tri] = sum > 0 ? float(double(pdf_area_[tri]) / sum) : 0.0f;
      cluster_of_[tri] = uint32_t(k);
      if (power[e] > best) best = power[e], representative[k] = e;
    }
    in_cluster_cdf_[cluster_begin_[k + 1] - 1] = 1.0;
    cluster_power[k] = sum;
  }
  // The grid.
  const float longest = std::max({ext.x, ext.y, ext.z});
  const float cell = longest / float(kGridCells);
  grid_dims_ = glm::max(glm::ivec3(glm::ceil(ext / cell)), glm::ivec3(1));
  grid_lo_ = lo;
  grid_cell_ = ext / glm::vec3(grid_dims_);
  const size_t voxels = size_t(grid_dims_.x) * grid_dims_.y * grid_dims_.z;
  voxel_cdf_.assign(voxels * clusters, 0.0);
  voxel_prob_.assign(voxels * clusters, 0.0f);
  const float floor_d2 = 0.25f * glm::dot(grid_cell_, grid_cell_);
  static const glm::vec3 kJitter[4] = {{0.25f, 0.25f, 0.25f}, {0.75f, 0.75f, 0.25f},
                                       {0.75f, 0.25f, 0.75f}, {0.25f, 0.75f, 0.75f}};
  std::atomic<uint64_t> rays{0};
  parallelFor(voxels, 1, [&](size_t begin, size_t end) {
    std::vector<double> w(clusters);
    uint64_t local_rays = 0;
    for (size_t v = begin; v != end; ++v) {
      const glm::ivec3 idx(int(v % size_t(grid_dims_.x)), int(v / size_t(grid_dims_.x) % size_t(grid_dims_.y)),
                           int(v / (size_t(grid_dims_.x) * size_t(grid_dims_.y))));
      double total = 0;
      for (size_t k = 0; k < clusters; ++k) {
        const uint32_t e = representative[k];
        const uint32_t tri = triangles_[e];
        const glm::vec3& n = scene.normals[tri];
        const bool two = scene.materials[scene.triangle_material[tri]].double_sided;
        double sum = 0;
        for (const glm::vec3& j : kJitter) {
          const glm::vec3 q = grid_lo_ + (glm::vec3(idx) + j) * grid_cell_;
          const glm::vec3 d = centroid[e] - q;
          const float d2 = glm::dot(d, d);
          if (!(d2 > 0)) continue;
          const float dist = std::sqrt(d2);
          const float cos_e = two ? std::abs(glm::dot(n, d)) / dist : -glm::dot(n, d) / dist;
          if (!(cos_e > 0)) continue;
          ++local_rays;
          if (tracer.occluded(q, d / dist, 0.0f, dist * (1.0f - 1e-4f))) continue;
          sum += cluster_power[k] * cos_e / std::max(d2, floor_d2);
        }
        w[k] = sum;
        total += sum;
      }
      double run = 0;
      for (size_t k = 0; k < clusters; ++k) {
        const double global = cluster_power[k];  // already a share of the total power
        const double p = total > 0 ? 0.8 * w[k] / total + 0.2 * global : global;
        voxel_prob_[v * clusters + k] = float(p);
        run += p;
        voxel_cdf_[v * clusters + k] = run;
      }
      for (size_t k = 0; k < clusters; ++k) voxel_cdf_[v * clusters + k] /= run;
      for (size_t k = 0; k < clusters; ++k) voxel_prob_[v * clusters + k] = float(double(voxel_prob_[v * clusters + k]) / run);
      voxel_cdf_[v * clusters + clusters - 1] = 1.0;
    }
    rays += local_rays;
  });
  build_rays_ = rays.load();
}

size_t EmitterTable::voxelOf(const glm::vec3& p) const {
  const glm::ivec3 i = glm::clamp(glm::ivec3(glm::floor((p - grid_lo_) / grid_cell_)), glm::ivec3(0),
                                  grid_dims_ - 1);
  return (size_t(i.z) * size_t(grid_dims_.y) + size_t(i.y)) * size_t(grid_dims_.x) + size_t(i.x);
}

uint32_t EmitterTable::sampleInCluster(uint32_t cluster, double u) const {
  const uint32_t b = cluster_begin_[cluster], e = cluster_begin_[cluster + 1];
  return cluster_order_[b + pickInRange(in_cluster_cdf_.data() + b, e - b, u)];
}

EmitterTable::Sample EmitterTable::sample(const glm::vec3& from, float u0, float u1, float u2) const {
  uint32_t tri;
  float pdf_area;
  if (spatial()) {
    const size_t clusters = cluster_begin_.size() - 1;
    const size_t v = voxelOf(from);
    const double* cdf = voxel_cdf_.data() + v * clusters;
    const size_t k = pickInRange(cdf, clusters, double(u0));
    // u0 within the cluster's interval, rescaled: the pick inside keeps the stratification.
    const double lo = k ? cdf[k - 1] : 0.0, hi = cdf[k];
    const double w = hi > lo ? std::clamp((double(u0) - lo) / (hi - lo), 0.0, std::nextafter(1.0, 0.0)) : 0.0;
    tri = triangles_[sampleInCluster(uint32_t(k), w)];
    pdf_area = voxel_prob_[v * clusters + k] * in_cluster_prob_[tri];
  } else {
    tri = triangles_[pickFromCdf(cdf_, double(u0))];
    pdf_area = pdf_area_[tri];
  }
  const auto& t = scene_.triangles[tri];
  const float su = std::sqrt(u1);
  const float b0 = 1.0f - su, b1 = u2 * su;
  const glm::vec3 p = b0 * scene_.vertices[t.x] + b1 * scene_.vertices[t.y] +
                      (1.0f - b0 - b1) * scene_.vertices[t.z];
  return {tri, p, pdf_area, b1, 1.0f - b0 - b1};
}

float EmitterTable::pdfSolidAngle(uint32_t triangle, const glm::vec3& from,
                                  const glm::vec3& point, const glm::vec3& normal) const {
  float pa = pdf_area_[triangle];
  if (pa == 0.0f) return 0.0f;
  if (spatial()) {
    const size_t clusters = cluster_begin_.size() - 1;
    pa = voxel_prob_[voxelOf(from) * clusters + cluster_of_[triangle]] * in_cluster_prob_[triangle];
  }
  const glm::vec3 d = point - from;
  const float d2 = glm::dot(d, d);
  const float cos_y = std::abs(glm::dot(normal, d)) / std::sqrt(d2);
  return cos_y > 0 ? pa * d2 / cos_y : 0.0f;
}

glm::vec3 punctualIlluminance(const PunctualLight& light, const glm::vec3& point,
                              glm::vec3* to_light, float* distance) {
  if (light.type == PunctualLight::Type::kDirectional) {
    *to_light = -light.direction;
    *distance = INFINITY;
    return light.intensity;
  }
  const glm::vec3 d = light.position - point;
  const float d2 = glm::dot(d, d);
  if (!(d2 > 0)) {
    *to_light = glm::vec3(0, 1, 0);
    *distance = 0;
    return glm::vec3(0.0f);
  }
  const float dist = std::sqrt(d2);
  *to_light = d / dist;
  *distance = dist;
  float falloff = 1.0f / d2;
  if (light.range > 0) {
    const float r = dist / light.range;
    falloff *= std::clamp(1.0f - r * r * r * r, 0.0f, 1.0f);
  }
  if (light.type == PunctualLight::Type::kSpot) {
    const float cd = glm::dot(light.direction, -*to_light);
    const float scale = 1.0f / std::max(0.001f, light.cos_inner - light.cos_outer);
    const float a = std::clamp((cd - light.cos_outer) * scale, 0.0f, 1.0f);
    falloff *= a * a;
  }
  return light.intensity * falloff;
}

}  // namespace probebake
