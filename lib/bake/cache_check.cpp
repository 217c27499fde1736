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
  // Each checked probe kCacheCheckBatches times in a row: a batch is an entry of its own, so
  // it draws a stream of its own.
  std::vector<glm::vec3> at;
  for (uint32_t i : chosen) at.insert(at.end(), kCacheCheckBatches, positions[i]);
  BakeSettings with = cached;
  with.target_error = 0;
  with.samples = std::max<uint32_t>(1, paths / kCacheCheckBatches);
  with.authored = nullptr;
  with.irradiance_normals = nullptr;  // only the SH are compared
  with.high_bands = false;
  BakeSettings without = with;
  without.cache = nullptr;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> a, b;
  // Both bakes draw the same streams (their own, past any the set's probes or the target
  // rounds' draw), entry by entry.
  with.first_probe_id = without.first_probe_id = kCacheCheckStreams;
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, with, quiet, &a, nullptr));
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, without, quiet, &b, nullptr));
  // r = (through the cache - full) / the probe's full mean, per batch; their mean and its
  // standard error from their spread (probes and batches alike, so the probes' own
  // differences count as noise too: the check asks about the set, not these 8 probes).
  double sum = 0, sq = 0;
  uint32_t used = 0, values = 0;
  for (size_t k = 0; k < chosen.size(); ++k) {
    const size_t first = k * kCacheCheckBatches;
    double full = 0;
    for (size_t j = 0; j < kCacheCheckBatches; ++j) full += luminanceOf(b[first + j].radiance_sh, 0);
    full /= kCacheCheckBatches;
    if (!(full > 0)) continue;  // a probe in the dark says nothing
    for (size_t j = 0; j < kCacheCheckBatches; ++j) {
      const double r = (luminanceOf(a[first + j].radiance_sh, 0) - luminanceOf(b[first + j].radiance_sh, 0)) / full;
      sum += r;
      sq += r * r;
      ++values;
    }
    ++used;
  }
  out->probes = used;
  out->paths = with.samples * kCacheCheckBatches;
  if (values > 1) {
    const double mean = sum / values;
    out->difference = mean;
    out->standard_error = std::sqrt(std::max(0.0, (sq - values * mean * mean) / (values - 1)) / values);
  }
  return Status::ok();
}

}  // namespace probebake
