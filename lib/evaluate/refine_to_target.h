// SPDX-License-Identifier: AGPL-3.0-or-later
// One end-to-end target driving the bake: measure the probe set as an engine reads it
// (evaluate/end_to_end.h) at fresh held-out points, and while the p95 of the per-point max
// error is above the target, add probes where it is: each point that misses the target
// becomes a probe with a cube of probes around it (a local grid of half the spacing there),
// baked as the other probes are. Each round uses points of its own, so a point is never
// measured after it became a probe.
#pragma once

#include <vector>

#include "bake/bake.h"
#include "bake/probe_denoise.h"
#include "bake/ray_tracer.h"
#include "bake/sh_order.h"
#include "bake/visibility.h"
#include "core/progress.h"
#include "core/status.h"
#include "evaluate/end_to_end.h"
#include "import/scene.h"
#include "placement/probe_file_builder.h"
#include "placement/probe_set.h"

namespace probebake {

struct TargetSettings {
  double target = 0;        // p95 of the per-point max end-to-end error; 0: off
  uint32_t rounds = 4;      // measurement rounds at most
  size_t points = 128;      // held-out points per round in free air
  size_t standing = 64;     // and where objects stand (standingPoints)
  uint32_t samples = 2048;  // paths per point (a noisier truth errs towards more probes)
  // What the file stores per probe; the measured file keeps its depth maps dense (float32).
  ProbeFileLayout layout;
  DepthMomentCache* moment_cache = nullptr;  // the maps, traced once over the rounds (or null)
  // Probes the denoised set leaves as baked (denoiseProbes' `keep`), or null.
  const std::vector<uint8_t>* authored = nullptr;
};

struct TargetRound {
  size_t probes = 0;  // measured
  double p95 = 0, rms = 0;
  size_t added = 0;
  double denoised_p95 = -1, denoised_rms = -1;  // the same set denoised (DenoisedSet), or -1
};

// The final set denoised (bake/probe_denoise.h), which the last round measures beside it at
// the same points and truth, for the caller to keep whichever is closer.
struct DenoisedSet {
  std::vector<ProbeBake> baked;  // one per probe of the final set
  DenoiseStats stats;
};

// The last round's points and their truth, for a later stage to measure a changed set at
// (measureEndToEnd): the fit of the probe values.
struct RoundTruth {
  std::vector<glm::vec3> points;
  std::vector<ProbeBake> direct;
};

// The probes' file as the run time will read it: cells (`cells` when given: the set's own,
// else built), depth maps, SH orders and bands.
Status measurableFile(const Scene& scene, const RayTracer& tracer, const ProbeSet& probes,
                      const TargetSettings& settings, const Cells* cells, ProbeFile* file);

// Rounds until the target is met or the rounds are used up; `cells` (the set's on entry) end
// as the final set's. With `denoised`, the last round also denoises the final set into it and
// measures that too. With `truth`, the last round's points and truth are kept in it.
Status refineToTarget(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                      const TargetSettings& settings, Reporter& reporter, ProbeSet* probes,
                      Cells* cells, std::vector<TargetRound>* rounds,
                      DenoisedSet* denoised = nullptr, RoundTruth* truth = nullptr);

}  // namespace probebake
