#include "placement.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace probebake {

Status placeGrid(const Bounds& bounds, const GridSettings& settings, std::vector<glm::vec3>* out,
                 float* spacing_used) {
  out->clear();
  if (bounds.empty)
    return {ErrorCode::kBadInput,
            "the scene has no geometry to place a grid over; give probe positions with "
            "--positions"};
  const glm::vec3 extent = bounds.extent();
  const float longest = std::max({extent.x, extent.y, extent.z});
  float spacing = settings.spacing > 0 ? settings.spacing : longest / 8.0f;
  if (!(spacing > 0) || !std::isfinite(spacing)) spacing = 1.0f;
  uint64_t count[3], total = 1;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil(double(extent[a]) / double(spacing));
    count[a] = uint64_t(std::max(2.0, std::min(cells, 1e7)));
    total *= count[a];
    if (total > settings.max_probes)
      return {ErrorCode::kUsage, "a grid at spacing " + std::to_string(spacing) +
                                     " would exceed " + std::to_string(settings.max_probes) +
                                     " probes; raise --spacing"};
  }
  out->reserve(size_t(total));
  const float flat_step = longest > 0 ? std::min(spacing, longest) : spacing;
  for (uint64_t k = 0; k < count[2]; ++k)
    for (uint64_t j = 0; j < count[1]; ++j)
      for (uint64_t i = 0; i < count[0]; ++i) {
        const double f[3] = {(double(i) + 0.5) / double(count[0]),
                             (double(j) + 0.5) / double(count[1]),
                             (double(k) + 0.5) / double(count[2])};
        glm::vec3 p;
        for (int a = 0; a < 3; ++a) p[a] = float(double(bounds.min[a]) + f[a] * double(extent[a]));
        // A flat scene (zero extent on an axis) still gets two layers, one layer step apart.
        for (int a = 0; a < 3; ++a)
          if (extent[a] == 0.0f) p[a] = bounds.min[a] + flat_step * float(f[a] - 0.5) * 2.0f;
        out->push_back(p);
      }
  if (spacing_used) *spacing_used = spacing;
  return Status::ok();
}

}  // namespace probebake
