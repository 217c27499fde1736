// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bake/radiance_cache.h"
#include "core/progress.h"
#include "core/status.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// `--dry-run`: what a bake of these settings would take, from the placement alone plus a
// short calibration bake of a few of its probes on this machine. Writes nothing.
struct DryRun {
  std::string placement;
  size_t candidates = 0, probes = 0, triangles = 0;
  uint64_t memory_estimate = 0, memory_available = 0;  // bytes (available: UINT64_MAX unknown)
  // The peak of each stage, estimated (the largest is memory_estimate).
  std::vector<std::pair<std::string, uint64_t>> memory_stages;
  uint32_t paths_min = 0, paths_max = 0;  // per probe: the noise target's range, or --samples
  uint64_t extra_paths = 0;               // the end-to-end target's measurement rounds, at most
  uint64_t visibility_rays = 0;           // depth maps: resolution^2 x 4 a probe
  size_t calibration_probes = 0;
  uint32_t calibration_paths = 0;         // per calibration probe
  double rays_per_path = 0, seconds_per_path = 0, rays_per_second = 0;
  uint64_t rays_min = 0, rays_max = 0;
  double seconds_min = 0, seconds_max = 0;
  RadianceCacheMode radiance_cache = RadianceCacheMode::kOff;  // what the bake would use
  uint64_t cache_rays = 0;                                     // its expected rays (in rays_*)
};
Status dryRun(const PipelineSettings& settings, Reporter& reporter, DryRun* out);

}  // namespace probebake
