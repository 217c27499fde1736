#include "debug_images.h"

#include <algorithm>
#include <cmath>

#include "probebake/interpolation.h"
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

Image probeSlice(const ProbeFile& probes, int axis, float offset, int long_side,
                 std::vector<std::pair<std::string, std::string>> attributes) {
  const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
  std::array<float, 3> lo = probes.positions[0], hi = probes.positions[0];
  for (const auto& p : probes.positions)
    for (int k = 0; k < 3; ++k) lo[size_t(k)] = std::min(lo[size_t(k)], p[size_t(k)]), hi[size_t(k)] = std::max(hi[size_t(k)], p[size_t(k)]);
  float extent[3];
  for (int k = 0; k < 3; ++k) {
    const float e = std::max(hi[size_t(k)] - lo[size_t(k)], 1e-3f * (1.0f + std::abs(hi[size_t(k)])));
    lo[size_t(k)] -= 0.1f * e;
    hi[size_t(k)] += 0.1f * e;
    extent[k] = hi[size_t(k)] - lo[size_t(k)];
  }
  const float longest = std::max(extent[u_axis], extent[v_axis]);
  Image img;
  img.width = std::max(1, int(std::round(float(long_side) * extent[u_axis] / longest)));
  img.height = std::max(1, int(std::round(float(long_side) * extent[v_axis] / longest)));
  img.channels = {"R", "G", "B", "cell", "outside"};
  img.half = {true, true, true, false, true};
  img.pixels.assign(size_t(img.width) * size_t(img.height) * 5, 0.0f);
  img.attributes = std::move(attributes);
  const char* names = "xyz";
  img.attributes.emplace_back("probebake:slice",
                              std::string(1, names[axis]) + " = " + std::to_string(offset) +
                                  "; image x along " + names[u_axis] + ", rows along " +
                                  names[v_axis] + " (top = far end)");
  img.attributes.emplace_back("probebake:layout",
                              "RGB = E(+Y) / pi (cd/m^2); cell = cell id; outside = 0 inside the "
                              "hull, 1 extrapolated, 2 clamped");
  const ProbeInterpolator interp(probes);
  constexpr float kInvPi = 0.318309886183790672f;
  int32_t hint = -1;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      std::array<float, 3> q{};
      q[size_t(axis)] = offset;
      q[size_t(u_axis)] = lo[size_t(u_axis)] + (float(x) + 0.5f) / float(img.width) * extent[u_axis];
      q[size_t(v_axis)] = hi[size_t(v_axis)] - (float(y) + 0.5f) / float(img.height) * extent[v_axis];
      const CellWeights w = interp.locate(q, hint);
      hint = w.cell;
      const auto e = irradianceFromRadianceSh(interp.interpolate(w), 0, 1, 0);
      float* px = &img.pixels[(size_t(y) * size_t(img.width) + size_t(x)) * 5];
      for (int c = 0; c < 3; ++c) px[c] = e[size_t(c)] * kInvPi;
      px[3] = float(w.cell);
      px[4] = w.inside ? 0.0f : (w.outer >= 0 ? 1.0f : 2.0f);
    }
  return img;
}

}  // namespace probebake
