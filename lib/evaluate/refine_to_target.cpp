// SPDX-License-Identifier: AGPL-3.0-or-later
#include "evaluate/refine_to_target.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "bake/visibility.h"
#include "cells/tetrahedralize.h"
#include "placement/evaluation.h"

namespace probebake {
namespace {

constexpr uint64_t kRoundSeed = 0x7A26E7ull;  // apart from the final evaluation's points

}  // namespace

Status measurableFile(const Scene& scene, const RayTracer& tracer, const ProbeSet& probes,
                      const TargetSettings& settings, ProbeFile* file) {
  Visibility moments;
  if (settings.visibility_resolution > 0 && settings.moment_cache)
    moments = settings.moment_cache->of(probes.positions);
  else if (settings.visibility_resolution > 0)
    moments = computeDepthMoments(tracer, probes.positions, settings.visibility_resolution,
                                  visibilityDistance(scene));
  PB_RETURN_IF_ERROR(interpolatableFile(probes.positions, probes.radianceSh(),
                                        settings.visibility_resolution > 0 ? &moments : nullptr, file));
  for (const auto& b : probes.baked) file->stats.push_back(b.stats);
  shOrdersOf(probes.baked, evaluationNormals(), settings.sh_order, settings.sh_order_error,
             settings.punctual_lobes, &file->sh_order, &file->sh_high);
  if (settings.punctual_lobes) punctualLobesOf(probes.baked, file);
  return Status::ok();
}

Status refineToTarget(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                      const TargetSettings& settings, Reporter& reporter, ProbeSet* probes,
                      Cells* cells, std::vector<TargetRound>* rounds) {
  rounds->clear();
  if (!(settings.target > 0)) return Status::ok();
  EndToEndSettings e2e;
  e2e.points = settings.points;
  e2e.samples = settings.samples;
  bool added_any = false;
  for (uint32_t round = 0; round < settings.rounds; ++round) {
    ProbeFile file;
    PB_RETURN_IF_ERROR(measurableFile(scene, tracer, *probes, settings, &file));
    e2e.seed = kRoundSeed + round;
    const std::vector<glm::vec3> points = heldOutPoints(scene, tracer, settings.points, e2e.seed);
    if (points.empty()) break;
    EndToEndResult measured;
    PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, tracer, file, points, bake, e2e, &measured));
    TargetRound r;
    r.probes = probes->size();
    r.p95 = measured.point_max.p95;
    r.rms = measured.rms;
    // Worst first: every point that misses the target becomes a probe (the last round only
    // measures).
    std::vector<size_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return measured.points[a].max > measured.points[b].max;
    });
    const bool last = round + 1 == settings.rounds || r.p95 <= settings.target;
    for (size_t i : order) {
      if (last || measured.points[i].max <= settings.target) break;
      probes->append(points[i], measured.direct[i], -1);
      ++r.added;
    }
    added_any = added_any || r.added > 0;
    rounds->push_back(r);
    char line[160];
    std::snprintf(line, sizeof line,
                  "target: round %u, %zu probes: p95 %.3g%%, RMS %.3g%% (target %.3g%%); %zu probes added",
                  round + 1, r.probes, 100 * r.p95, 100 * r.rms, 100 * settings.target, r.added);
    reporter.stage(line);
    if (last) break;
  }
  if (!added_any) return Status::ok();
  CellReport report;
  return buildCells(probes->positions, cells, &report);
}

}  // namespace probebake
