#include "debug_images.h"

#include <cmath>

#include "probebake/sh.h"

namespace probebake {

Image sphereAtlas(const ProbeFile& probes, int cell, std::vector<std::pair<std::string, std::string>> attributes) {
  const int n = int(probes.positions.size());
  const int columns = std::max(1, int(std::ceil(std::sqrt(double(n)))));
  const int rows = std::max(1, (n + columns - 1) / columns);
  Image img;
  img.width = columns * cell;
  img.height = rows * cell;
  img.channels = {"R", "G", "B", "probe_id"};
  img.half = {true, true, true, false};
  img.pixels.assign(size_t(img.width) * size_t(img.height) * 4, 0.0f);
  img.attributes = std::move(attributes);
  img.attributes.emplace_back("probebake:layout",
                              "probe i at cell (i % columns, i / columns); sphere viewed from +Z, "
                              "+Y up; RGB = irradiance / pi (cd/m^2); probe_id = index or -1");
  img.attributes.emplace_back("probebake:probe_count", std::to_string(n));
  img.attributes.emplace_back("probebake:columns", std::to_string(columns));
  constexpr float kInvPi = 0.318309886183790672f;
  const float radius = 0.5f * float(cell) - 1.0f;  // one pixel of background between spheres
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float* px = &img.pixels[(size_t(y) * size_t(img.width) + size_t(x)) * 4];
      px[3] = -1.0f;
      const int probe = (y / cell) * columns + x / cell;
      if (probe >= n) continue;
      const float sx = (float(x % cell) + 0.5f - 0.5f * float(cell)) / radius;
      const float sy = -(float(y % cell) + 0.5f - 0.5f * float(cell)) / radius;
      const float r2 = sx * sx + sy * sy;
      if (r2 > 1.0f) continue;
      const float sz = std::sqrt(1.0f - r2);
      const auto e = irradianceFromRadianceSh(probes.radiance_sh[size_t(probe)], sx, sy, sz);
      for (int c = 0; c < 3; ++c) px[c] = e[size_t(c)] * kInvPi;
      px[3] = float(probe);
    }
  return img;
}

}  // namespace probebake
