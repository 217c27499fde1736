// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/lights.h"

#include <algorithm>
#include <cmath>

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
    const auto& t = scene.triangles[i];
    const glm::dvec3 a(scene.vertices[t.x]), b(scene.vertices[t.y]), c(scene.vertices[t.z]);
    const double ar = 0.5 * glm::length(glm::cross(b - a, c - a));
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

EmitterTable::Sample EmitterTable::sample(float u0, float u1, float u2) const {
  const uint32_t tri = triangles_[pickFromCdf(cdf_, double(u0))];
  const auto& t = scene_.triangles[tri];
  const float su = std::sqrt(u1);
  const float b0 = 1.0f - su, b1 = u2 * su;
  const glm::vec3 p = b0 * scene_.vertices[t.x] + b1 * scene_.vertices[t.y] +
                      (1.0f - b0 - b1) * scene_.vertices[t.z];
  return {tri, p, pdf_area_[tri], b1, 1.0f - b0 - b1};
}

float EmitterTable::pdfSolidAngle(uint32_t triangle, const glm::vec3& from,
                                  const glm::vec3& point, const glm::vec3& normal) const {
  const float pa = pdf_area_[triangle];
  if (pa == 0.0f) return 0.0f;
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
