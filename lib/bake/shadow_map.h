// SPDX-License-Identifier: AGPL-3.0-or-later
// Shadow maps of the scene's directional lights, stored in the probe file (chunk PSM0,
// probebake/punctual.h) so that a reader takes a sun's shadow at the point from them instead of
// interpolating it between probes: at a shadow edge that interpolation blurs the sun over a
// probe cell (the bundled sunlit object: 51% of the peak at a point 10 cm into the light).
#pragma once

#include <cstdint>

#include "bake/ray_tracer.h"
#include "import/scene.h"
#include "probebake/probe_file.h"

namespace probebake {

// One orthographic depth map per directional source of file->punctual_sources, over the
// scene's space (Scene::space) seen along the light: `resolution` texels along the map's longer
// side. Deterministic (one ray per texel, in parallel). Nothing for 0 or without such lights.
void shadowMapsOf(const Scene& scene, const RayTracer& tracer, uint32_t resolution, ProbeFile* file);

}  // namespace probebake
