// SPDX-License-Identifier: AGPL-3.0-or-later
// Environment lighting: loading an equirectangular map and sampling it by importance.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/status.h"
#include "import/scene.h"

namespace probebake {

// Loads `path` (OpenEXR or Radiance .hdr, core/image_io), scales it by `intensity` and records the
// rotation (degrees about +Y).
Status loadEnvironment(const std::string& path, float intensity, float rotation_degrees,
                       Environment* out);

// Piecewise-constant importance sampling of an Environment: texels chosen in proportion to
// luminance x solid angle (marginal over rows, conditional within a row), then a uniform
// point in solid angle inside the texel, so pdf(w) = P(texel) / solid_angle(texel) exactly.
class EnvironmentSampler {
 public:
  explicit EnvironmentSampler(const Environment& env);
  glm::vec3 radiance(const glm::vec3& dir) const;
  // Direction (unit) and its solid-angle pdf from (u1, u2, u3) in [0, 1).
  glm::vec3 sample(float u1, float u2, float u3, float* pdf) const;
  float pdf(const glm::vec3& dir) const;

 private:
  void texelOf(const glm::vec3& dir, int* x, int* y) const;
  const Environment& env_;
  float cos_rot_ = 1, sin_rot_ = 0;
  std::vector<double> row_cdf_;       // height entries
  std::vector<double> column_cdf_;    // width x height, per row
  std::vector<float> texel_pdf_;      // P(texel) / solid angle(texel)
};

}  // namespace probebake
