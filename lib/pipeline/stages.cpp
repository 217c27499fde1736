// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/stages.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "bake/cache_check.h"
#include "bake/dering.h"
#include "bake/probe_denoise.h"
#include "evaluate/fit_to_samples.h"
#include "bake/ray_tracer.h"
#include "bake/visibility.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "evaluate/refine_to_target.h"
#include "import/environment.h"
#include "import/positions_file.h"
#include "output/outputs.h"
#include "output/provenance.h"
#include "output/scene_view.h"
#include "pipeline/memory_model.h"
#include "pipeline/validate_settings.h"
#include "placement/evaluation.h"
#include "placement/priority.h"
#include "placement/probe_file_builder.h"
#include "placement/probe_set.h"

namespace probebake {

namespace {

// The report's view of result->placed.
void describePlacement(PipelineResult* result) {
  const Placement& placed = result->placed;
  result->placement = placementModeName(placed.mode);
  result->candidates = placed.probes.size();
  result->relocated = placed.count(ProbeStatus::kRelocated);
  result->dropped.clear();
  for (const auto& p : placed.probes)
    if (!p.kept()) result->dropped.push_back(p.candidate);
}

Status placeStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, Reporter& reporter, PipelineResult* result,
                  ProbeSet* probes) {
  Placement& placed = result->placed;
  const Status s = placeProbes(scene, tracer, settings.placement, positions, &placed);
  if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
  for (Warning w : placed.warnings) {
    w.file = settings.scene_path;
    reporter.warning(std::move(w));
  }
  *probes = keptProbes(placed);
  describePlacement(result);
  if (placed.mode != PlacementMode::kPositions)
    reporter.stage("validity: " + std::to_string(result->candidates) + " candidates, " +
                   std::to_string(result->relocated) + " relocated out of geometry, " +
                   std::to_string(placed.count(ProbeStatus::kInside)) + " dropped inside, " +
                   std::to_string(placed.count(ProbeStatus::kBelowGround)) + " below ground, " +
                   std::to_string(placed.count(ProbeStatus::kMerged)) + " merged");
  for (size_t i = 0; i < probes->size(); ++i)
    if (!glm::all(glm::lessThan(glm::abs(probes->positions[i]), glm::vec3(kMaxTraceableCoordinate))))
      return {ErrorCode::kBadInput, settings.scene_path + ": probe " + std::to_string(i) +
                                        " lies beyond 1e18 in scene units, where rays cannot be traced"};
  if (probes->size() == 0)
    return {ErrorCode::kBadInput, settings.scene_path +
                                      ": every candidate probe lies inside geometry; give "
                                      "explicit positions or a finer spacing"};
  std::string how = result->placement;
  if (placed.mode == PlacementMode::kGrid)
    how += (settings.placement.adaptive_levels > 0 ? ", finest spacing " : ", spacing ") +
           formatFloat(placed.spacing);
  else if (placed.mode == PlacementMode::kVolumes)
    how += ": " + std::to_string(scene.volumes.size()) + " authored volume(s), " +
           std::to_string(scene.markers.size()) + " marker(s)";
  reporter.stage("place: " + std::to_string(probes->size()) + " probes (" + how + ")");
  return Status::ok();
}

Status memoryStage(const PipelineSettings& settings, const Scene& scene, const ProbeSet& probes,
                   PipelineResult* result) {
  result->memory_estimate = estimatedBakeBytes(settings, probes.size(), scene.triangles.size());
  const Status s = checkMemory("a bake of " + std::to_string(probes.size()) + " probes",
                               result->memory_estimate, availableMemoryBytes(),
                               "raise --spacing, lower --max-probes or --visibility-resolution");
  if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
  return Status::ok();
}

// A plan's own peak: the scene and TetGen's child. The bake's is each shard's (bakeShard) and
// the merge's: a plan does not know how many shards will bake it.
Status planMemoryStage(const PipelineSettings& settings, const Scene& scene, const ProbeSet& probes,
                       PipelineResult* result) {
  result->memory_estimate = 0;
  for (const auto& [stage, bytes] : stageMemoryEstimates(settings, probes.size(), scene.triangles.size()))
    if (stage != "bake to probe file") result->memory_estimate = std::max(result->memory_estimate, bytes);
  const Status s = checkMemory("a plan of " + std::to_string(probes.size()) + " probes",
                               result->memory_estimate, availableMemoryBytes(),
                               "raise --spacing or lower --max-probes");
  if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
  return Status::ok();
}

// Errors name the file the probes came from: the positions file, or the scene.
std::string probeSource(const PipelineSettings& settings, const Placement& placed) {
  return placed.mode == PlacementMode::kPositions ? settings.positions_path : settings.scene_path;
}

Status cellStage(const std::string& source, const ProbeSet& probes, Reporter& reporter,
                 Cells* cells, CellReport* report) {
  const Status s = buildCells(probes.positions, cells, report);
  if (!s.isOk()) return {s.code(), source + ": " + s.message()};
  if (report->unused_probes)
    reporter.warning("W301", std::to_string(report->unused_probes) + " probes are not vertices of any cell");
  if (report->slivers) reporter.warning("W302", std::to_string(report->slivers) + " sliver tetrahedra");
  return Status::ok();
}

// The debug ids and the reference's positions, once the final probe set is known.
Status checkFinalSet(const PipelineSettings& settings, const Inputs& in, const ProbeSet& probes) {
  PB_RETURN_IF_ERROR(validateProbeCount(settings, probes.size()));
  if (settings.reference_path.empty()) return Status::ok();
  bool same = in.reference.positions.size() == probes.size();
  for (size_t i = 0; same && i < probes.size(); ++i)
    same = in.reference.positions[i] ==
           std::array<float, 3>{probes.positions[i].x, probes.positions[i].y, probes.positions[i].z};
  if (!same)
    return {ErrorCode::kBadInput,
            settings.reference_path + ": its probes are not at this bake's positions"};
  return Status::ok();
}

std::string formatPercent(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g%%", 100 * v);
  return b;
}

constexpr float kMaxLostCacheReads = 0.02f;
constexpr uint32_t kCacheCheckProbes = 8;

// Auto's bias check of a cache it built (bake/cache_check.h): 8 probes, at equal paths through
// it and without, at most 5% of the bake's expected paths (256 to 4096 each); a difference
// beyond their noise turns the cache off. Every shard of a plan checks the same probes alike.
Status cacheCheckStage(const Scene& scene, const RayTracer& tracer,
                       const std::vector<glm::vec3>& positions, BakeSettings b,
                       RadianceCacheMode mode, uint64_t paths, Reporter& reporter,
                       std::unique_ptr<RadianceCache>* cache, BakedSlice* slice) {
  b.cache = cache->get();
  b.cache_depth = mode == RadianceCacheMode::kHit ? 0 : 1;
  const uint64_t budget = positions.size() * paths / 20 / (2 * kCacheCheckProbes);
  const uint32_t check_paths = uint32_t(std::clamp<uint64_t>(budget, 256, 4096));
  CacheCheck check;
  PB_RETURN_IF_ERROR(checkCacheBias(scene, tracer, positions, b, kCacheCheckProbes, check_paths, &check));
  RadianceCacheStats& st = slice->cache;
  st.check_probes = check.probes;
  st.check_paths = check.paths;
  st.check_difference = float(check.difference);
  st.check_error = float(check.standard_error);
  const std::string measured = std::to_string(check.probes) + " probes at " +
                               std::to_string(check.paths) + " paths, through the cache " +
                               formatPercent(check.difference) + " +- " +
                               formatPercent(check.standard_error) + " against full paths";
  if (!check.biased()) {
    reporter.stage("radiance cache: bias check: " + measured + " (kept)");
    return Status::ok();
  }
  reporter.stage("radiance cache: off (auto: bias check: " + measured + ", beyond 3 standard errors)");
  cache->reset();
  slice->cache_mode = RadianceCacheMode::kOff;
  return Status::ok();
}

// Probe priority, with the held-out error of the set before it (the final set is evaluated
// in finishFile, with the file's own depth moments).
Status priorityStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                     const HeldOut& held_out, DepthMomentCache& moment_cache, Reporter& reporter,
                     ProbeSet* probes, Cells* cells, PipelineResult* result) {
  if (!held_out.empty()) {
    const bool vis = settings.visibility_resolution > 0;
    const Visibility moments = vis ? moment_cache.of(probes->positions) : Visibility{};
    PB_RETURN_IF_ERROR(evaluateHeldOut(held_out, probes->positions, probes->radianceSh(),
                                       vis ? &moments : nullptr, &result->evaluation_before));
  }
  PriorityResult pr;
  PB_RETURN_IF_ERROR(prioritize(scene, tracer, probeBakeSettings(settings), settings.priority,
                                settings.visibility_resolution, reporter, probes, &pr,
                                &moment_cache));
  recordPriority(pr.pruned, &result->placed, probes);
  result->rays += pr.rays;
  result->pruned = pr.pruned.size();
  result->added = pr.added;
  PB_RETURN_IF_ERROR(buildCells(probes->positions, cells, &result->cells));
  reporter.stage("priority: " + std::to_string(pr.pruned.size()) + " pruned, " +
                 std::to_string(pr.added) + " added: " + std::to_string(probes->size()) +
                 " probes");
  return Status::ok();
}

// The probes' bake settings through the radiance cache they were baked with: the one the bake
// built, or (a merge of shards has none in memory) built again into `holder`, the same bytes
// from the same scene and seed. Probes a later stage bakes (a target round's, the fit's
// estimates) are baked so: with full paths instead, an added probe in the shared furnace came
// out 3.5% dark at the noise target where its cached neighbours were within 0.3%.
Status cachedProbeBake(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                       const RadianceCache* built, const PipelineResult& result,
                       std::unique_ptr<RadianceCache>* holder, BakeSettings* bake) {
  *bake = probeBakeSettings(settings);
  if (result.cache_mode == RadianceCacheMode::kOff) return Status::ok();
  if (!built) {
    RadianceCacheSettings cs = settings.cache;
    cs.seed = bake->seed;
    PB_RETURN_IF_ERROR(RadianceCache::build(scene, tracer, *bake, cs, holder));
    built = holder->get();
  }
  bake->cache = built;
  bake->cache_depth = result.cache_mode == RadianceCacheMode::kHit ? 0 : 1;
  return Status::ok();
}

// The end-to-end target: measurement rounds that add probes where the error misses it; with
// `denoised`, the last one also measures the final set denoised; `truth` keeps its points.
Status targetStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                   DepthMomentCache& moment_cache, const RadianceCache* built, Reporter& reporter,
                   ProbeSet* probes, Cells* cells, DenoisedSet* denoised, RoundTruth* truth,
                   PipelineResult* result) {
  if (!(settings.endToEndTarget() > 0)) return Status::ok();
  TargetSettings t;
  t.target = settings.endToEndTarget();
  t.rounds = settings.end_to_end_rounds;
  t.layout = probeFileLayout(settings);
  t.moment_cache = &moment_cache;
  const std::vector<uint8_t> authored = authoredProbes(*probes, result->placed, settings.fixedSet());
  t.authored = &authored;
  BakeSettings bake;
  std::unique_ptr<RadianceCache> cache;
  PB_RETURN_IF_ERROR(cachedProbeBake(settings, scene, tracer, built, *result, &cache, &bake));
  PB_RETURN_IF_ERROR(refineToTarget(scene, tracer, bake, t, reporter, probes, cells,
                                    &result->target_rounds, denoised, truth));
  recordPriority({}, &result->placed, probes);
  for (const auto& r : result->target_rounds) result->added += r.added;
  return validateProbeCount(settings, probes->size());
}

// Denoising between probes (bake/probe_denoise.h): on, or auto when the target's last round
// measured the denoised set (`denoised`, which it made) closer to the truth at its points, in
// RMS and in p95.
Status denoiseStage(const PipelineSettings& settings, const RayTracer& tracer, Reporter& reporter,
                    ProbeSet* probes, const Cells& cells, DenoisedSet* denoised,
                    PipelineResult* result) {
  result->denoised = false;
  if (settings.denoise == DenoiseMode::kOff) return Status::ok();
  DenoiseStats ds;
  std::string why = "on";
  if (settings.denoise == DenoiseMode::kAuto) {
    if (result->target_rounds.empty() || !(result->target_rounds.back().denoised_rms >= 0)) return Status::ok();
    const TargetRound& r = result->target_rounds.back();
    const std::string measured = "target round: RMS " + formatPercent(r.rms) + " raw, " +
                                 formatPercent(r.denoised_rms) + " denoised; p95 " +
                                 formatPercent(r.p95) + ", " + formatPercent(r.denoised_p95);
    // Both lower: on the sunlit object the RMS fell (0.373% to 0.340%) and the p95 rose (1.60%
    // to 1.74%), and at its Cycles points 5-30 cm from the object, nearer than any held-out
    // point, the denoised file was 1.20% RMS off against 0.76% without.
    if (!(r.denoised_rms < r.rms && r.denoised_p95 < r.p95)) {
      reporter.stage("denoise: off (" + measured + ")");
      return Status::ok();
    }
    why = measured;
    probes->baked = std::move(denoised->baked);
    ds = denoised->stats;
  } else {
    const std::vector<uint8_t> authored = authoredProbes(*probes, result->placed, settings.fixedSet());
    denoiseProbes(tracer, probes->positions, cells, &probes->baked, &ds, &authored);
  }
  result->denoised = true;
  reporter.stage("denoise: " + std::to_string(ds.shrunk) + " of " + std::to_string(ds.probes) +
                 " probes shrunk towards their neighbours, variance to " +
                 formatPercent(ds.variance_kept) + " (" + why + ")");
  return Status::ok();
}

// The probe values fitted to the field between them (evaluate/fit_to_samples.h): on, or auto
// when the target's last round's points (`truth`) measure the fitted set closer to the truth
// than the set as it stands, in RMS and in p95.
Status fitStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                DepthMomentCache& moment_cache, const RadianceCache* built, const Cells& cells,
                const RoundTruth& truth, Reporter& reporter, ProbeSet* probes, PipelineResult* result) {
  result->fitted = false;
  if (settings.fit == FitMode::kOff) return Status::ok();
  if (settings.fit == FitMode::kAuto && truth.points.empty()) return Status::ok();
  TargetSettings t;
  t.layout = probeFileLayout(settings);
  t.moment_cache = &moment_cache;
  ProbeFile file;
  PB_RETURN_IF_ERROR(measurableFile(scene, tracer, *probes, t, &cells, &file));
  BakeSettings bake;
  std::unique_ptr<RadianceCache> cache;
  PB_RETURN_IF_ERROR(cachedProbeBake(settings, scene, tracer, built, *result, &cache, &bake));
  const std::vector<uint8_t> authored = authoredProbes(*probes, result->placed, settings.fixedSet());
  std::vector<ProbeBake> fitted = probes->baked;
  FitResult& fr = result->fit;
  PB_RETURN_IF_ERROR(fitToSamples(scene, tracer, bake, file, settings.fit_settings, &authored,
                                  &fitted, &fr));
  result->rays += fr.rays;
  std::string why = "on";
  if (settings.fit == FitMode::kAuto) {
    EndToEndResult before, after;
    measureEndToEnd(scene, tracer, file, truth.points, truth.direct, &before);
    for (size_t i = 0; i < fitted.size(); ++i) file.radiance_sh[i] = fitted[i].radiance_sh;
    measureEndToEnd(scene, tracer, file, truth.points, truth.direct, &after);
    fr.rms_before = before.rms;
    fr.rms_after = after.rms;
    fr.p95_before = before.point_max.p95;
    fr.p95_after = after.point_max.p95;
    why = "target round: RMS " + formatPercent(before.rms) + " as baked, " + formatPercent(after.rms) +
          " fitted; p95 " + formatPercent(before.point_max.p95) + ", " + formatPercent(after.point_max.p95);
    if (!(after.rms < before.rms && after.point_max.p95 < before.point_max.p95)) {
      reporter.stage("fit: off (" + why + ")");
      return Status::ok();
    }
  }
  if (fr.stats.moved == 0) return Status::ok();  // nothing read the probes: the file as baked
  probes->baked = std::move(fitted);
  result->fitted = true;
  reporter.stage("fit: " + std::to_string(fr.stats.moved) + " of " + std::to_string(fr.stats.probes) +
                 " probes fitted to " + std::to_string(fr.stats.observations) + " estimates of " +
                 std::to_string(settings.fit_settings.samples) + " paths, misfit " +
                 formatPercent(fr.stats.misfit_before > 0 ? fr.stats.misfit_after / fr.stats.misfit_before : 1) +
                 " of the baked values' (" + why + ")");
  return Status::ok();
}

// The probe file of the final set (its SH orders, lobes, depth maps), then finishFileTail.
Status finishFile(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const ProbeSet& probes, Cells cells, const HeldOut& held_out,
                  DepthMomentCache& moment_cache, Reporter& reporter, ProbeFile* file,
                  PipelineResult* result) {
  ProbeFileBuilder builder(probeFileLayout(settings), probes.positions, std::move(cells), scene.lights);
  builder.addProbes(0, probes.baked, &probes.records, &result->placed);
  if (settings.visibility_resolution > 0) {
    builder.setMaps(moment_cache.of(probes.positions));
    moment_cache.clear();  // the file holds every map now
  }
  *file = builder.finish(scene, tracer);
  reportShOrders(*file, reporter, result);
  if (settings.visibility_resolution > 0) reportVisibility(settings, *file, reporter);
  return finishFileTail(settings, scene, tracer, held_out, reporter, file, result);
}

// The probes of a plan, and its placement and cells, into the result (a merge starts here).
void startFromPlan(const BakePlan& plan, ProbeSet* probes, PipelineResult* result) {
  result->placed = plan.placed;
  describePlacement(result);
  result->cells = plan.cell_report;
  result->memory_estimate = plan.memory_estimate;
  *probes = keptProbes(plan.placed);
}

}  // namespace

ProbeFileLayout probeFileLayout(const PipelineSettings& settings) {
  ProbeFileLayout l;
  l.sh_order = settings.sh_order;
  l.sh_order_error = settings.sh_order_error;
  l.order_normals = &evaluationNormals();
  l.lobes = settings.storesLobes();
  l.shadow_map_resolution = settings.shadow_map_resolution;
  l.sh_half = settings.sh_half;
  l.visibility_resolution = settings.visibility_resolution;
  l.visibility_encoding = settings.visibility_encoding;
  return l;
}

Status readInputs(const PipelineSettings& settings, Inputs* in) {
  if (!settings.positions_path.empty())
    PB_RETURN_IF_ERROR(readPositionsFile(settings.positions_path, &in->positions));
  if (!settings.reference_path.empty()) {
    std::vector<uint8_t> bytes;
    PB_RETURN_IF_ERROR(readFile(settings.reference_path, &bytes, kProbeFileHeadSize, probeFileHeadError));
    DecodeResult ref = decodeProbeFile(bytes.data(), bytes.size());
    if (!ref.ok) return {ErrorCode::kBadInput, settings.reference_path + ": " + ref.error};
    in->reference = std::move(ref.file);
  }
  return Status::ok();
}

Status importScene(const PipelineSettings& settings, Reporter& reporter, Scene* scene) {
  reporter.stage("import " + settings.scene_path);
  PB_RETURN_IF_ERROR(importGltf(settings.scene_path, settings.import, reporter, scene));
  if (!settings.env_path.empty())
    PB_RETURN_IF_ERROR(loadEnvironment(settings.env_path, settings.env_intensity,
                                       settings.env_rotation, &scene->environment));
  const ImportCounts& c = scene->counts;
  reporter.stage("scene: " + std::to_string(c.triangles_kept) + " triangles (" +
                 std::to_string(c.triangles_degenerate + c.triangles_non_finite) + " dropped), " +
                 std::to_string(c.emissive_triangles) + " emissive");
  return Status::ok();
}

RadianceCacheMode resolveCacheMode(const PipelineSettings& settings, const Scene& scene,
                                   size_t probes, const BakeSettings& b, uint64_t* expected,
                                   uint64_t* paths) {
  *expected = expectedCacheRays(scene, settings.cache);
  // Adaptive probes trace several batches past their minimum (the default bake of the
  // bundled Cornell box: 5x on average); 4x is taken as their expected count.
  *paths = b.target_error > 0 ? std::min<uint64_t>(4 * uint64_t(b.min_samples), b.max_samples) : b.samples;
  if (settings.radiance_cache != RadianceCacheMode::kAuto) return settings.radiance_cache;
  return settings.feedback_passes == 0 && radianceCacheWorthIt(*expected, probes, *paths)
             ? RadianceCacheMode::kBounce
             : RadianceCacheMode::kOff;
}

Status cacheStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, Reporter& reporter,
                  std::unique_ptr<RadianceCache>* cache, BakedSlice* slice) {
  const size_t probes = positions.size();
  const BakeSettings b = probeBakeSettings(settings);
  uint64_t expected = 0, paths = 0;
  const RadianceCacheMode mode = resolveCacheMode(settings, scene, probes, b, &expected, &paths);
  if (settings.radiance_cache == RadianceCacheMode::kAuto && mode == RadianceCacheMode::kOff)
    reporter.stage("radiance cache: off (auto: ~" + std::to_string(expected) +
                   " rays expected, more than " + std::to_string(paths) + " paths per probe trace)");
  slice->cache_mode = mode;
  if (mode == RadianceCacheMode::kOff) return Status::ok();
  const auto start = Clock::now();
  RadianceCacheSettings cs = settings.cache;
  cs.seed = b.seed;
  PB_RETURN_IF_ERROR(RadianceCache::build(scene, tracer, b, cs, cache));
  slice->cache = (*cache)->stats();
  slice->cache_seconds = secondsSince(start);
  const RadianceCacheStats& st = slice->cache;
  // Light a cache cannot hold: a gather whose hit reads no cell goes on as a path, and only
  // one the bounce cap ends is lost, missing from every bounce after. Auto takes full paths if
  // more than 2% are (a safety net: since reads go on, no scene measured loses more than
  // 0.05%; before, zdm2 lost 14.9% and its probes came out up to 4x dark).
  if (settings.radiance_cache == RadianceCacheMode::kAuto && st.lost_reads > kMaxLostCacheReads) {
    reporter.stage("radiance cache: off (auto: " + std::to_string(100.0 * st.lost_reads).substr(0, 4) +
                   "% of its gathers found no cell, more than " +
                   std::to_string(100.0 * kMaxLostCacheReads).substr(0, 3) + "%)");
    cache->reset();
    slice->cache_mode = RadianceCacheMode::kOff;
    return Status::ok();
  }
  reporter.stage("radiance cache: " + std::to_string(st.cells) + " cells, " +
                 std::to_string(st.passes) + " passes, " + std::to_string(st.rays) + " rays (" +
                 std::to_string(100.0 * st.continued_reads).substr(0, 4) + "% of reads continued, " +
                 std::to_string(100.0 * st.lost_reads).substr(0, 4) + "% lost) in " +
                 std::to_string(slice->cache_seconds).substr(0, 5) + " s");
  if (settings.radiance_cache != RadianceCacheMode::kAuto) return Status::ok();
  return cacheCheckStage(scene, tracer, positions, b, mode, paths, reporter, cache, slice);
}

Status sliceStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const ProbeSet& probes, const Placement& placed, const Cells& cells,
                  const RadianceCache* cache, Reporter& reporter, BakedSlice* slice) {
  const auto start = Clock::now();
  const std::vector<glm::vec3>& positions = probes.positions;
  BakeSettings b = probeBakeSettings(settings);
  b.first_probe_id = slice->begin;
  const std::vector<uint8_t> authored = authoredProbes(probes, placed, settings.fixedSet());
  b.authored = &authored;
  const size_t authored_count =
      size_t(std::count(authored.begin() + std::ptrdiff_t(slice->begin),
                        authored.begin() + std::ptrdiff_t(slice->end), uint8_t(1)));
  if (cache) {
    b.cache = cache;
    b.cache_depth = slice->cache_mode == RadianceCacheMode::kHit ? 0 : 1;
  }
  const std::vector<glm::vec3> mine(positions.begin() + std::ptrdiff_t(slice->begin),
                                    positions.begin() + std::ptrdiff_t(slice->end));
  reporter.stage("bake: " + std::to_string(mine.size()) + " probes" +
                 (mine.size() < positions.size()
                      ? " (" + std::to_string(slice->begin) + ".." + std::to_string(slice->end) +
                            " of " + std::to_string(positions.size()) + ")"
                      : std::string()) +
                 ", " +
                 (b.target_error > 0 ? std::to_string(b.min_samples) + ".." +
                                           std::to_string(b.max_samples) +
                                           " samples to a relative error of " +
                                           std::to_string(b.target_error).substr(0, 6) +
                                           (authored_count > 0 && b.authored_target_error > 0
                                                ? " (" + std::to_string(authored_count) +
                                                      " read where they sit: " +
                                                      std::to_string(b.authored_target_error).substr(0, 6) +
                                                      ", at most " +
                                                      std::to_string(b.authoredCap()) +
                                                      ")"
                                                : std::string())
                                     : std::to_string(b.samples) + " samples"));
  uint64_t rays = 0;
  const Status s = settings.feedback_passes > 0
                       ? bakeProbesWithFeedback(scene, tracer, mine, cells, b,
                                                settings.feedback_passes, reporter, &slice->baked, &rays)
                       : bakeProbes(scene, tracer, mine, b, reporter, &slice->baked, &rays);
  slice->rays += rays;
  if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
  slice->visibility_resolution = settings.visibility_resolution;
  if (settings.visibility_resolution > 0) {
    Visibility v = computeDepthMoments(tracer, mine, settings.visibility_resolution,
                                       visibilityDistance(scene));
    slice->moments = std::move(v.moments);
  }
  slice->seconds = secondsSince(start);
  return Status::ok();
}

void reportShOrders(const ProbeFile& file, Reporter& reporter, PipelineResult* result) {
  result->sh_orders = shOrderCounts(file.sh_order, file.positions.size());
  reporter.stage("sh order: " + std::to_string(result->sh_orders[0]) + " L0, " +
                 std::to_string(result->sh_orders[1]) + " L1, " +
                 std::to_string(result->sh_orders[2]) + " L2, " +
                 std::to_string(result->sh_orders[3]) + " + band 4, " +
                 std::to_string(result->sh_orders[4]) + " + bands 4 and 6");
}

void reportVisibility(const PipelineSettings& settings, const ProbeFile& file, Reporter& reporter) {
  std::string kept = "every probe, float32";
  if (file.visibility.half)
    kept = std::to_string(file.visibility.maps()) + " of " + std::to_string(file.positions.size()) +
           " probes need one, float16";
  reporter.stage("visibility: depth moments, " + std::to_string(settings.visibility_resolution) +
                 "^2 texels per map, " + kept);
}

Status finishFileTail(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                      const HeldOut& held_out, Reporter& reporter, ProbeFile* file,
                      PipelineResult* result) {
  if (!held_out.empty()) {
    // Through the file's own positions, SH, cells and maps, moved into a bare file and back:
    // neither a copy of the maps nor the cells built again (12.2M probes: TetGen's child
    // beside the merge ran out of memory).
    ProbeFile bare;
    auto swapIn = [&] {
      std::swap(bare.positions, file->positions);
      std::swap(bare.radiance_sh, file->radiance_sh);
      std::swap(bare.cells, file->cells);
      std::swap(bare.visibility, file->visibility);
    };
    swapIn();
    result->evaluation_after = evaluateHeldOut(held_out, bare);
    swapIn();
    if (!settings.prioritized()) result->evaluation_before = result->evaluation_after;
  }
  if (settings.dering) {
    file->window = ShWindow::kPerProbeGaussian;
    parallelFor(file->radiance_sh.size(), 16, [&](size_t begin, size_t end) {
      for (size_t i = begin; i != end; ++i)
        file->stats[i].window = deringToNonNegative(
            &file->radiance_sh[i], file->sh_high.empty() ? nullptr : &file->sh_high[i]);
    });
    size_t windowed = 0;
    for (const auto& st : file->stats) windowed += st.window > 0;
    reporter.stage("dering: " + std::to_string(windowed) + " of " +
                   std::to_string(file->radiance_sh.size()) + " probes windowed");
  }
  file->metadata = provenanceMetadata(settings, result->placed, scene, result->cache_mode, result->denoised,
                                      result->fitted, result->inputs_id);
  if (settings.evaluate_points > 0) {
    // What an engine shows with this very file, against exact irradiance (evaluate verb).
    EndToEndSettings& e2e = result->end_to_end_settings;
    e2e.points = settings.evaluate_points;
    e2e.standing = settings.evaluate_points / 2;
    size_t first_standing = 0;
    const auto points = heldOutBands(scene, tracer, e2e.points, e2e.standing, 0, &first_standing);
    if (!points.empty())
      PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, tracer, *file, points, settings.bake, e2e,
                                          &result->end_to_end));
    summarizeBands(first_standing, &result->end_to_end);
    reporter.stage("evaluate: end-to-end RMS " + formatFloat(float(100 * result->end_to_end.rms)) +
                   "%, p95 of the per-point max " +
                   formatFloat(float(100 * result->end_to_end.point_max.p95)) + "% at " +
                   std::to_string(points.size()) + " held-out points");
  }
  return Status::ok();
}

void markStage(PipelineResult* result, const std::string& name) {
  StageLog& log = result->stages;
  uint64_t peak = peakResidentBytes();
  if (name == "cells") peak = std::max(peak, peakChildResidentBytes());
  log.records.push_back({name, secondsSince(log.since), peak});
  resetPeakResident();
  log.since = Clock::now();
}

Status placeScene(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result,
                  Placed* p) {
  resetPeakResident();
  PB_RETURN_IF_ERROR(readInputs(settings, &p->in));
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &p->scene));
  // The files only the import knew of (the scene's buffers and images) are inputs too.
  PB_RETURN_IF_ERROR(checkOutputFiles(outputPaths(settings), p->scene.files, settings.debug_dir));
  markStage(result, "import");
  PB_RETURN_IF_ERROR(RayTracer::build(p->scene, &p->tracer));
  markStage(result, "ray tracer");
  PB_RETURN_IF_ERROR(placeStage(settings, p->scene, *p->tracer, p->in.positions, reporter, result, &p->probes));
  markStage(result, "placement");
  return Status::ok();
}

Status planStage(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                 PipelineResult* result, BakePlan* plan, bool sharded) {
  PB_RETURN_IF_ERROR(sharded ? planMemoryStage(settings, p.scene, p.probes, result)
                             : memoryStage(settings, p.scene, p.probes, result));
  PB_RETURN_IF_ERROR(cellStage(probeSource(settings, result->placed), p.probes, reporter,
                               &plan->cells, &plan->cell_report));
  markStage(result, "cells");
  if (!settings.prioritized()) PB_RETURN_IF_ERROR(checkFinalSet(settings, p.in, p.probes));
  plan->placed = result->placed;
  plan->placed.warnings.clear();
  plan->memory_estimate = result->memory_estimate;
  return Status::ok();
}

Status placedFromPlan(const PipelineSettings& settings, const BakePlan& plan, Reporter& reporter,
                      PipelineResult* result, Placed* p) {
  PB_RETURN_IF_ERROR(readInputs(settings, &p->in));
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &p->scene));
  PB_RETURN_IF_ERROR(RayTracer::build(p->scene, &p->tracer));
  startFromPlan(plan, &p->probes, result);
  return Status::ok();
}

void closeBake(const PipelineSettings& settings, Placed& p, Clock::time_point start,
               Reporter& reporter, BakeOutputs* out, PipelineResult* result) {
  if (!settings.debug_dir.empty()) {
    reporter.stage("view: rendering the scene with interpolated probe lighting");
    out->view = sceneView(p.scene, *p.tracer, out->file, 480, 360,
                          {{"probebake:tool", "probebake " PROBEBAKE_VERSION},
                           {"probebake:settings", out->file.metadata}},
                          settings.view == ViewFrom::kSceneCamera);
    markStage(result, "scene view");
  }
  out->reference = std::move(p.in.reference);
  result->probes = p.probes.size();
  result->counts = p.scene.counts;
  result->materials = p.scene.materials.size() - 1;  // without the glTF default material
  result->lights = p.scene.lights.size();
  result->total_seconds = secondsSince(start);
}

Status mergeStage(const PipelineSettings& settings, Placed& p, Cells cells,
                  std::vector<BakedSlice> slices, const RadianceCache* cache,
                  Clock::time_point start, Reporter& reporter, BakeOutputs* out,
                  PipelineResult* result) {
  const Scene& scene = p.scene;
  const RayTracer& tracer = *p.tracer;
  ProbeSet& probes = p.probes;
  DepthMomentCache moments(tracer, settings.visibility_resolution, visibilityDistance(scene));
  probes.baked.clear();
  double bake_seconds = 0;
  for (BakedSlice& slice : slices) {  // each slice freed as it is taken in
    const std::vector<glm::vec3> at(probes.positions.begin() + std::ptrdiff_t(slice.begin),
                                    probes.positions.begin() + std::ptrdiff_t(slice.end));
    if (settings.visibility_resolution > 0) {
      moments.add(at, std::move(slice.moments));
      if (&slice == &slices.front()) moments.reserve(probes.size());  // no regrowth after it
    }
    std::vector<float>().swap(slice.moments);
    if (probes.baked.empty()) {
      probes.baked = std::move(slice.baked);
      probes.baked.reserve(probes.size());
    } else {
      for (auto& b : slice.baked) probes.baked.push_back(std::move(b));
    }
    std::vector<ProbeBake>().swap(slice.baked);
    result->rays += slice.rays;
    bake_seconds += slice.seconds;
  }
  if (!slices.empty()) {
    result->cache_mode = slices[0].cache_mode;
    result->cache = slices[0].cache;
    result->cache_seconds = slices[0].cache_seconds;
    if (result->cache_mode != RadianceCacheMode::kOff) result->rays += slices[0].cache.rays;
  }
  const auto merge_start = Clock::now();
  markStage(result, "slices in");
  HeldOut held_out;
  PB_RETURN_IF_ERROR(
      bakeHeldOut(scene, tracer, settings.bake, settings.evaluate_points, &held_out));
  if (settings.prioritized()) {
    PB_RETURN_IF_ERROR(priorityStage(settings, scene, tracer, held_out, moments, reporter, &probes,
                                     &cells, result));
    PB_RETURN_IF_ERROR(checkFinalSet(settings, p.in, probes));
  }
  DenoisedSet denoised;
  DenoisedSet* try_denoise = settings.denoise == DenoiseMode::kAuto ? &denoised : nullptr;
  RoundTruth truth;
  PB_RETURN_IF_ERROR(targetStage(settings, scene, tracer, moments, cache, reporter, &probes, &cells,
                                 try_denoise, &truth, result));
  markStage(result, "priority and target rounds");
  PB_RETURN_IF_ERROR(denoiseStage(settings, tracer, reporter, &probes, cells, &denoised, result));
  PB_RETURN_IF_ERROR(
      fitStage(settings, scene, tracer, moments, cache, cells, truth, reporter, &probes, result));
  result->bake_seconds = bake_seconds + result->cache_seconds + secondsSince(merge_start);

  PB_RETURN_IF_ERROR(finishFile(settings, scene, tracer, probes, std::move(cells), held_out, moments,
                                reporter, &out->file, result));
  markStage(result, "probe file");
  closeBake(settings, p, start, reporter, out, result);
  return Status::ok();
}

}  // namespace probebake
