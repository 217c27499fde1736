// Candidate probe positions. First version: a regular light grid over the scene bounds.
#pragma once

#include <vector>

#include "scene.h"
#include "status.h"

namespace probebake {

struct GridSettings {
  float spacing = 0.0f;         // scene units; <= 0 picks extent / 8 on the longest axis
  uint64_t max_probes = 200000;  // refuse grids larger than this
};

// Probes at the centres of cells of size ~spacing tiling the bounds, at least 2 per axis so
// the set is never coplanar or collinear (the interpolation needs volume). Points are in
// x-fastest, then y, then z order; probe ids follow that order.
Status placeGrid(const Bounds& bounds, const GridSettings& settings, std::vector<glm::vec3>* out,
                 float* spacing_used);

}  // namespace probebake
