// SPDX-License-Identifier: AGPL-3.0-or-later
#include "evaluate/refine_to_target.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "bake/shadow_map.h"
#include "bake/visibility.h"
#include "cells/tetrahedralize.h"
#include "placement/evaluation.h"
#include "placement/validity.h"

namespace probebake {
namespace {

constexpr uint64_t kRoundSeed = 0x7A26E7ull;  // apart from the final evaluation's points
constexpr uint64_t kRoundProbeStreams = uint64_t(1) << 40;  // past any probe set's own streams

// Where a point misses the target, the probes around it are too far apart for what the light
// does there (a small emitter, a shadow edge): one probe at the point mends only the point.
// So the point gets a cube of probes around it as well, half the distance to its nearest
// probe from it on each axis: locally a grid of half the spacing, which the next round splits
// again where it still misses, as an octree would. A probe goes in when it is inside the
// probes' box (the grid's outer layer: one outside it would make the hull fan from it to the
// layer's far corners; a point outside is clamped onto it), in free air (validity's back-face
// test), seen from the point (not through a wall) and not on a probe.
std::vector<glm::vec3> refineAround(const Scene& scene, const RayTracer& tracer, const Bounds& box,
                                    const std::vector<glm::vec3>& probes, const glm::vec3& p) {
  std::vector<glm::vec3> out;
  float nearest2 = INFINITY;
  for (const glm::vec3& q : probes) nearest2 = std::min(nearest2, glm::dot(q - p, q - p));
  // A point on a probe reads that probe alone: one more there would coincide with it.
  if (!(nearest2 > 0)) return out;
  const float a = std::isfinite(nearest2) ? 0.5f * std::sqrt(nearest2) : 0.0f;
  // Nor beside one: the point clamped onto the box can land on a probe of its outer layer.
  const float apart2 = 0.01f * a * a;
  auto add = [&](const glm::vec3& q) {
    if (glm::any(glm::lessThan(q, box.min)) || glm::any(glm::greaterThan(q, box.max))) return;
    for (const glm::vec3& o : probes)
      if (glm::dot(o - q, o - q) < apart2) return;
    const glm::vec3 d = q - p;
    const float len = glm::length(d);
    Hit hit;
    if (len > 0 && tracer.intersect(p, d / len, 0.0f, len * 1.05f, &hit)) return;  // behind a surface
    if (len > 0 && backfaceShare(scene, tracer, q, 64) >= 0.25f) return;
    out.push_back(q);
  };
  add(glm::clamp(p, box.min, box.max));
  if (!(a > 0)) return out;
  for (int corner = 0; corner < 8; ++corner)
    add(p + a * glm::vec3(corner & 1 ? 1.0f : -1.0f, corner & 2 ? 1.0f : -1.0f,
                          corner & 4 ? 1.0f : -1.0f));
  return out;
}

// The file's per-probe SH orders and bands 4 and 6, from the probes' bakes.
void shOrdersFor(const ProbeSet& probes, const TargetSettings& settings, ProbeFile* file) {
  const ProbeFileLayout& l = settings.layout;
  shOrdersOf(probes.baked, evaluationNormals(), l.sh_order, l.sh_order_error, l.lobes, &file->sh_order,
             &file->sh_high);
}

}  // namespace

Status measurableFile(const Scene& scene, const RayTracer& tracer, const ProbeSet& probes,
                      const TargetSettings& settings, const Cells* cells, ProbeFile* file) {
  ProbeFileLayout layout = settings.layout;
  layout.visibility_encoding = VisibilityEncoding::kFull;
  layout.sh_half = false;
  Cells own;
  if (cells) {
    own = *cells;
  } else {
    CellReport report;
    PB_RETURN_IF_ERROR(buildCells(probes.positions, &own, &report));
  }
  ProbeFileBuilder builder(layout, probes.positions, std::move(own), scene.lights);
  builder.addProbes(0, probes.baked);
  const uint32_t r = layout.visibility_resolution;
  if (r > 0)  // moved, not copied: one set of maps besides the cache
    builder.setMaps(settings.moment_cache ? settings.moment_cache->of(probes.positions)
                                          : computeDepthMoments(tracer, probes.positions, r,
                                                                visibilityDistance(scene)));
  *file = builder.finish(scene, tracer);
  return Status::ok();
}

Status refineToTarget(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                      const TargetSettings& settings, Reporter& reporter, ProbeSet* probes,
                      Cells* cells, std::vector<TargetRound>* rounds, DenoisedSet* denoised,
                      RoundTruth* truth) {
  rounds->clear();
  if (!(settings.target > 0)) return Status::ok();
  EndToEndSettings e2e;
  e2e.points = settings.points;
  e2e.samples = settings.samples;
  bool added_any = false;
  const Bounds box = Bounds::of(probes->positions);  // on a grid, its outer layer
  ProbeFile file;
  for (uint32_t round = 0; round < settings.rounds; ++round) {
    // The first round measures the set as it came, whose cells are built; later rounds build
    // their own, and the last one's are the final set's (a last round only measures).
    PB_RETURN_IF_ERROR(
        measurableFile(scene, tracer, *probes, settings, round == 0 ? cells : nullptr, &file));
    e2e.seed = kRoundSeed + round;
    size_t first_standing = 0;
    const std::vector<glm::vec3> points =
        heldOutBands(scene, tracer, settings.points, settings.standing, e2e.seed, &first_standing);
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
    if (last && denoised) {
      // The same file with only the SH (and the orders they choose) denoised: the cells,
      // depth maps, lobes and shadow maps do not depend on them.
      ProbeSet set = *probes;
      denoiseProbes(tracer, set.positions, file.cells, &set.baked, &denoised->stats, settings.authored);
      // Measured in `file` itself, its SH and orders swapped for the denoised ones and back:
      // a copy of the file would hold every depth map twice.
      std::vector<ShRgb> sh = set.radianceSh();
      std::vector<uint8_t> orders;
      std::vector<ShHighRgb> high;
      std::swap(file.radiance_sh, sh);
      std::swap(file.sh_order, orders);
      std::swap(file.sh_high, high);
      shOrdersFor(set, settings, &file);
      EndToEndResult m;
      measureEndToEnd(scene, tracer, file, points, measured.direct, &m);
      std::swap(file.radiance_sh, sh);
      std::swap(file.sh_order, orders);
      std::swap(file.sh_high, high);
      r.denoised_p95 = m.point_max.p95;
      r.denoised_rms = m.rms;
      denoised->baked = std::move(set.baked);
    }
    if (last && truth) {
      truth->points = points;
      truth->direct = measured.direct;
    }
    std::vector<glm::vec3> add;
    for (size_t i : order) {
      if (last || measured.points[i].max <= settings.target) break;
      for (const glm::vec3& q : refineAround(scene, tracer, box, probes->positions, points[i])) {
        // Not on a probe already added this round (neighbouring points' cubes meet).
        bool taken = false;
        for (const glm::vec3& o : add) taken = taken || glm::length(o - q) < 1e-4f * scene.scale();
        if (!taken) add.push_back(q);
      }
    }
    if (!add.empty()) {
      // Baked as the other probes are, to the bake's own noise target, not taken from the
      // measurement's fixed paths: where a point's light comes through a small bright pool
      // (a point light over a ground, seen from far off) those are noisier than the probes,
      // and adding them made every round worse (p95 21% to 244% in four rounds). Streams of
      // their own, so the bytes stay the same for any threads or shards.
      BakeSettings probe_bake = bake;
      // A round adds up to 9 probes a point (the point and its cube): 2^32 streams a round.
      probe_bake.first_probe_id = kRoundProbeStreams + (uint64_t(round) << 32);
      std::vector<ProbeBake> baked;
      Reporter quiet(Reporter::Mode::kQuiet);
      PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, add, probe_bake, quiet, &baked, nullptr));
      for (size_t k = 0; k < add.size(); ++k) probes->append(add[k], baked[k], -1);
      r.added = add.size();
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
  if (added_any) *cells = std::move(file.cells);
  return Status::ok();
}

}  // namespace probebake
