// Debug images built from a probe file, for artists and golden tests.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "image_io.h"
#include "probebake/probe_file.h"

namespace probebake {

// Sphere atlas: probe i is drawn in grid cell (i % columns, i / columns), columns =
// ceil(sqrt(N)), as a sphere seen orthographically from +Z (view direction -Z, +Y up on the
// image). Channels R, G, B hold E(n) / pi: the radiance a white Lambertian sphere would
// reflect, in cd/m^2 (half float). Channel probe_id (float) holds the probe's index, -1 off
// the spheres, so a pixel leads to its probe. Negative irradiance from SH ringing is kept
// (not clamped) so it can be seen.
Image sphereAtlas(const ProbeFile& probes, int cell_pixels,
                  std::vector<std::pair<std::string, std::string>> attributes);

}  // namespace probebake
