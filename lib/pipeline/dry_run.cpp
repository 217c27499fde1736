// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/dry_run.h"

#include <algorithm>
#include <vector>

#include "bake/bake.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "evaluate/refine_to_target.h"
#include "pipeline/memory_model.h"
#include "pipeline/stages.h"
#include "pipeline/validate_settings.h"

namespace probebake {

namespace {

// Calibration: up to 16 of the probes, spread over the set, at a fixed path count.
Status calibrate(const Scene& scene, const RayTracer& tracer, const ProbeSet& probes, BakeSettings b,
                 DryRun* out) {
  const size_t k = std::min<size_t>(16, probes.size());
  std::vector<glm::vec3> sample;
  for (size_t i = 0; i < k; ++i) sample.push_back(probes.positions[i * probes.size() / k]);
  b.target_error = 0;
  b.samples = std::min<uint32_t>(256, std::max<uint32_t>(1, out->paths_max));
  b.irradiance_normals = nullptr;
  std::vector<ProbeBake> baked;
  uint64_t rays = 0;
  Reporter quiet(Reporter::Mode::kQuiet);
  const auto start = Clock::now();
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, sample, b, quiet, &baked, &rays));
  const double seconds = std::max(1e-9, secondsSince(start));
  const double paths = double(k) * b.samples;
  out->calibration_probes = k;
  out->calibration_paths = b.samples;
  out->rays_per_path = paths > 0 ? double(rays) / paths : 0;
  out->seconds_per_path = paths > 0 ? seconds / paths : 0;
  out->rays_per_second = double(rays) / seconds;
  return Status::ok();
}

}  // namespace

Status dryRun(const PipelineSettings& settings, Reporter& reporter, DryRun* out) {
  *out = DryRun{};
  PB_RETURN_IF_ERROR(validateSettings(settings));
  const ThreadLimit limit(settings.threads);
  PipelineResult result;
  Placed placed;
  PB_RETURN_IF_ERROR(placeScene(settings, reporter, &result, &placed));
  const Scene& scene = placed.scene;
  const RayTracer& tracer = *placed.tracer;
  const ProbeSet& probes = placed.probes;
  out->placement = result.placement;
  out->candidates = result.candidates;
  out->probes = probes.size();
  out->triangles = scene.triangles.size();
  out->memory_estimate = estimatedBakeBytes(settings, probes.size(), scene.triangles.size());
  out->memory_available = availableMemoryBytes();
  out->memory_stages = stageMemoryEstimates(settings, probes.size(), scene.triangles.size());
  BakeSettings b = probeBakeSettings(settings);
  out->paths_min = b.target_error > 0 ? b.min_samples : b.samples;
  out->paths_max = b.target_error > 0 ? b.max_samples : b.samples;
  if (settings.endToEndTarget() > 0)
    out->extra_paths = uint64_t(settings.end_to_end_rounds) * (TargetSettings{}.points + TargetSettings{}.standing) *
                       TargetSettings{}.samples;
  out->visibility_rays = uint64_t(probes.size()) * settings.visibilityTexels() * 4;
  PB_RETURN_IF_ERROR(calibrate(scene, tracer, probes, b, out));
  const auto estimate = [&](uint32_t per_probe, uint64_t* r, double* t) {
    const double all = double(probes.size()) * per_probe + double(out->extra_paths);
    *r = uint64_t(all * out->rays_per_path) + out->visibility_rays;
    *t = all * out->seconds_per_path + double(out->visibility_rays) / std::max(1.0, out->rays_per_second);
  };
  estimate(out->paths_min, &out->rays_min, &out->seconds_min);
  estimate(out->paths_max, &out->rays_max, &out->seconds_max);
  // A radiance cache adds its own rays; the paths are calibrated in full (an overestimate
  // when they will end in the cache).
  uint64_t expected_paths = 0;
  out->radiance_cache = resolveCacheMode(settings, scene, probes.size(), probeBakeSettings(settings),
                                         &out->cache_rays, &expected_paths);
  if (out->radiance_cache == RadianceCacheMode::kOff) out->cache_rays = 0;
  const double cache_seconds = double(out->cache_rays) / std::max(1.0, out->rays_per_second);
  for (uint64_t* r : {&out->rays_min, &out->rays_max}) *r += out->cache_rays;
  for (double* t : {&out->seconds_min, &out->seconds_max}) *t += cache_seconds;
  return Status::ok();
}

}  // namespace probebake
