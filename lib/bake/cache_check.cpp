// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/cache_check.h"

#include <algorithm>
#include <cmath>

#include "core/progress.h"
#include "probebake/constants.h"

namespace probebake {
namespace {

constexpr uint64_t kCacheCheckStreams = uint64_t(1) << 62;

// Of coefficient i's three channels (probebake/constants.h's weights).
double luminanceOf(const ShRgb& sh, int i) {
  return luminance<double>(sh[size_t(3 * i)], sh[size_t(3 * i + 1)], sh[size_t(3 * i + 2)]);
}

}  // namespace

std::vector<uint32_t> cacheCheckProbes(size_t probes, uint32_t count) {
  std::vector<uint32_t> out;
  const size_t k = std::min<size_t>(count, probes);
  for (size_t i = 0; i < k; ++i) out.push_back(uint32_t((2 * i + 1) * probes / (2 * k)));
  return out;
}

Status checkCacheBias(const Scene& scene, const RayTracer& tracer, const std::vector<glm::vec3>& positions,
                      const BakeSettings& cached, uint32_t count, uint32_t paths, CacheCheck* out) {
  *out = CacheCheck{};
  const std::vector<uint32_t> chosen = cacheCheckProbes(positions.size(), count);
  if (chosen.empty() || !cached.cache) return Status::ok();
  std::vector<glm::vec3> at;
  for (uint32_t i : chosen) at.push_back(positions[i]);
  BakeSettings with = cached;
  with.target_error = 0;
  with.samples = paths;
  with.authored = nullptr;
  with.irradiance_normals = nullptr;  // only the SH are compared
  with.high_bands = false;
  BakeSettings without = with;
  without.cache = nullptr;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> a, b;
  // Each checked probe draws the same stream in both bakes (streams of their own, past any
  // the set's probes or the target rounds' draw), so the two see the same directions.
  with.first_probe_id = without.first_probe_id = kCacheCheckStreams;
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, with, quiet, &a, nullptr));
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, without, quiet, &b, nullptr));
  double sum = 0, var = 0;
  uint32_t used = 0;
  for (size_t k = 0; k < at.size(); ++k) {
    const double full = luminanceOf(b[k].radiance_sh, 0);
    if (!(full > 0)) continue;  // a probe in the dark says nothing
    const double se_a = luminanceOf(a[k].radiance_sh_stderr, 0), se_b = luminanceOf(b[k].radiance_sh_stderr, 0);
    sum += (luminanceOf(a[k].radiance_sh, 0) - full) / full;
    var += (se_a * se_a + se_b * se_b) / (full * full);
    ++used;
  }
  out->probes = used;
  out->paths = paths;
  if (used > 0) {
    out->difference = sum / used;
    out->standard_error = std::sqrt(var) / used;
  }
  return Status::ok();
}

}  // namespace probebake
