// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "bake/cache_check.h"
#include "bake/dering.h"
#include "bake/probe_denoise.h"
#include "bake/ray_tracer.h"
#include "bake/shadow_map.h"
#include "bake/visibility.h"
#include "core/atomic_file.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "evaluate/refine_to_target.h"
#include "import/environment.h"
#include "import/positions_file.h"
#include "output/provenance.h"
#include "pipeline/plan_file.h"
#include "output/scene_view.h"
#include "placement/evaluation.h"
#include "placement/priority.h"
#include "placement/probe_set.h"

namespace probebake {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// What the bake reads besides the scene, read before the import so a bad file fails first.
struct Inputs {
  std::vector<glm::vec3> positions;
  ProbeFile reference;
};

Status readInputs(const PipelineSettings& settings, Inputs* in) {
  if (!settings.positions_path.empty())
    PB_RETURN_IF_ERROR(readPositionsFile(settings.positions_path, &in->positions));
  if (!settings.reference_path.empty()) {
    std::vector<uint8_t> bytes;
    PB_RETURN_IF_ERROR(readFile(settings.reference_path, &bytes, kProbeFileMagicSize, probeFileMagicError));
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

// What a bake of `probes` probes over `triangles` triangles holds at its peak, a line fitted
// to measured peaks with ~10% headroom. Measured (bundled Cornell box, --samples 4, peak RSS):
// 23k probes 396 MB and 110k probes 1282 MB with 16x16 depth maps, 110k probes 625 MB at 8x8
// and 386 MB without: 160 MB fixed, then per probe ~2 KB (SH tallies, cells, file) plus ~32
// bytes per depth-map texel (the 8-byte moments, ~4 copies at the peak). Estimates for those
// four: 424, 1420, 690 and 413 MB. Per triangle, Embree's BVH and the scene: ~300 B.
uint64_t estimatedBakeBytes(const PipelineSettings& settings, size_t probes, size_t triangles) {
  const uint64_t texels = uint64_t(settings.visibility_resolution) *
                          settings.visibility_resolution;
  const uint64_t per_probe = 2304 + texels * 36;
  const uint64_t cache = settings.radiance_cache != RadianceCacheMode::kOff ? kRadianceCacheBuildBytes : 0;
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 + uint64_t(probes) * per_probe + cache;
}

// The peaks of the stages that hold the most, for --dry-run. The scene and its BVH: 160 MB of
// process and ~300 B a triangle. TetGen's child: measured 54 MiB at 10k probes, 144 at 100k,
// 1047 at 1M (probebake_bench --cells): ~50 MB + ~1.05 KB a probe, over the parent's pages.
std::vector<std::pair<std::string, uint64_t>> stageMemoryEstimates(const PipelineSettings& settings,
                                                                   size_t probes, size_t triangles) {
  const uint64_t scene = (uint64_t(160) << 20) + uint64_t(triangles) * 300;
  return {{"import and ray tracer", scene},
          {"cells (TetGen's child)", (uint64_t(50) << 20) + uint64_t(probes) * 1075},
          {"bake to probe file", estimatedBakeBytes(settings, probes, triangles)}};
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

// What the plan's cells hold in memory (each shard and the merge read them).
uint64_t cellBytes(const Cells& cells) {
  return cells.vertices.size() * (sizeof(cells.vertices[0]) + sizeof(cells.neighbours[0])) +
         cells.hull.vertices.size() * 40 + cells.hull.normals.size() * 12;
}

// A shard's peak: the scene, then the larger of the plan read (its bytes and the plan) and
// the plan beside the slice's bakes (~1.7 KB a probe with its 26 normals' irradiance and
// bands 4 and 6) and depth maps (8 B a texel). Measured (12,164,912-probe interior, 16x16
// maps, a 3.1 GB plan): 6.38 GB for a 760,307-probe shard; this gives 6.4 GB.
uint64_t shardBytes(const PipelineSettings& settings, const BakePlan& plan, size_t probes,
                    size_t triangles) {
  const uint64_t texels = uint64_t(settings.visibility_resolution) * settings.visibility_resolution;
  const uint64_t held = cellBytes(plan.cells) + plan.placed.probes.size() * sizeof(PlacedProbe);
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 +
         std::max(2 * held, held + uint64_t(probes) * (1700 + texels * 8));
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

// The cache mode a bake uses: auto resolved by its expected rays (*expected) against the
// probes' expected paths (*paths per probe).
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

// The radiance cache the probes' paths share, when the bake uses one (*cache stays null
// otherwise). `positions` are the whole set's, so every shard of a plan decides (and checks) alike.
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

// Probes [slice->begin, slice->end) of `positions`, baked (with the shared cache, or none),
// and their depth maps. Feedback passes read every probe: only a slice of all of them.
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

// The end-to-end target: measurement rounds that add probes where the error misses it; with
// `denoised`, the last one also measures the final set denoised.
Status targetStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                   DepthMomentCache& moment_cache, const RadianceCache* built, Reporter& reporter,
                   ProbeSet* probes, Cells* cells, DenoisedSet* denoised, PipelineResult* result) {
  if (!(settings.end_to_end_target > 0)) return Status::ok();
  TargetSettings t;
  t.target = settings.end_to_end_target;
  t.rounds = settings.end_to_end_rounds;
  t.visibility_resolution = settings.visibility_resolution;
  t.sh_order = settings.sh_order;
  t.sh_order_error = settings.sh_order_error;
  t.punctual_lobes = settings.storesLobes();
  t.shadow_map_resolution = settings.shadow_map_resolution;
  t.moment_cache = &moment_cache;
  const std::vector<uint8_t> authored = authoredProbes(*probes, result->placed, settings.fixedSet());
  t.authored = &authored;
  // The probes a round adds are baked as the others were, through the same radiance cache:
  // the one the bake built, or (a merge of shards has none in memory) built again here, the
  // same bytes from the same scene and seed. With full paths instead, an added probe in the
  // shared furnace came out 3.5% dark at the noise target where its cached neighbours were
  // within 0.3%.
  BakeSettings bake = probeBakeSettings(settings);
  std::unique_ptr<RadianceCache> cache;
  if (result->cache_mode != RadianceCacheMode::kOff) {
    if (!built) {
      RadianceCacheSettings cs = settings.cache;
      cs.seed = bake.seed;
      PB_RETURN_IF_ERROR(RadianceCache::build(scene, tracer, bake, cs, &cache));
      built = cache.get();
    }
    bake.cache = built;
    bake.cache_depth = result->cache_mode == RadianceCacheMode::kHit ? 0 : 1;
  }
  PB_RETURN_IF_ERROR(refineToTarget(scene, tracer, bake, t, reporter, probes, cells,
                                    &result->target_rounds, denoised));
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

// Each probe's SH order and its bands 4 and 6 (none stored when every probe is L2).
void reportShOrders(const ProbeFile& file, Reporter& reporter, PipelineResult* result) {
  result->sh_orders = shOrderCounts(file.sh_order, file.positions.size());
  reporter.stage("sh order: " + std::to_string(result->sh_orders[0]) + " L0, " +
                 std::to_string(result->sh_orders[1]) + " L1, " +
                 std::to_string(result->sh_orders[2]) + " L2, " +
                 std::to_string(result->sh_orders[3]) + " + band 4, " +
                 std::to_string(result->sh_orders[4]) + " + bands 4 and 6");
}

void assignShOrders(const PipelineSettings& settings, const ProbeSet& probes, Reporter& reporter,
                    ProbeFile* file, PipelineResult* result) {
  shOrdersOf(probes.baked, evaluationNormals(), settings.sh_order, settings.sh_order_error,
             settings.storesLobes(), &file->sh_order, &file->sh_high);
  reportShOrders(*file, reporter, result);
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
                      PipelineResult* result);

// Depth moments, the held-out evaluation with them, the ringing window, provenance.
Status finishFile(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const ProbeSet& probes, const HeldOut& held_out, DepthMomentCache& moment_cache,
                  Reporter& reporter, ProbeFile* file, PipelineResult* result) {
  file->sh_half = settings.sh_half;
  assignShOrders(settings, probes, reporter, file, result);
  if (settings.storesLobes()) {
    punctualLobesOf(scene.lights, probes.baked, file);
    shadowMapsOf(scene, tracer, settings.shadow_map_resolution, file);
  }
  if (settings.visibility_resolution > 0) {
    file->visibility = moment_cache.of(probes.positions);
    moment_cache.clear();  // the file holds every map now
    if (settings.visibility_encoding == VisibilityEncoding::kCompact)
      file->visibility = compactVisibility(std::move(file->visibility), file->positions, file->cells);
    reportVisibility(settings, *file, reporter);
  }
  return finishFileTail(settings, scene, tracer, held_out, reporter, file, result);
}

// What follows the probes' own arrays (SH, orders, lobes, maps): the held-out evaluation with
// them, the ringing window, provenance, --evaluate.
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
  file->metadata = provenanceMetadata(settings, result->placed, scene, result->cache_mode, result->denoised);
  if (settings.evaluate_points > 0) {
    // What an engine shows with this very file, against exact irradiance (evaluate verb).
    result->end_to_end_settings.points = settings.evaluate_points;
    const auto points = heldOutPoints(scene, tracer, settings.evaluate_points, 0);
    if (!points.empty())
      PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, tracer, *file, points, settings.bake,
                                          result->end_to_end_settings, &result->end_to_end));
    reporter.stage("evaluate: end-to-end RMS " + formatFloat(float(100 * result->end_to_end.rms)) +
                   "%, p95 of the per-point max " +
                   formatFloat(float(100 * result->end_to_end.point_max.p95)) + "% at " +
                   std::to_string(points.size()) + " held-out points");
  }
  return Status::ok();
}

// Closes a stage in the log: its time and peak since the last mark, then a fresh peak.
void markStage(PipelineResult* result, const std::string& name) {
  StageLog& log = result->stages;
  uint64_t peak = peakResidentBytes();
  if (name == "cells") peak = std::max(peak, peakChildResidentBytes());
  log.records.push_back({name, secondsSince(log.since), peak});
  resetPeakResident();
  log.since = Clock::now();
}

// What every bake starts from: the inputs, the imported scene, its ray tracer and the placed
// probes (a bake and a dry run alike).
struct Placed {
  Inputs in;
  Scene scene;
  std::unique_ptr<RayTracer> tracer;
  ProbeSet probes;
};

Status placeScene(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result,
                  Placed* p) {
  resetPeakResident();
  PB_RETURN_IF_ERROR(readInputs(settings, &p->in));
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &p->scene));
  markStage(result, "import");
  PB_RETURN_IF_ERROR(RayTracer::build(p->scene, &p->tracer));
  markStage(result, "ray tracer");
  PB_RETURN_IF_ERROR(placeStage(settings, p->scene, *p->tracer, p->in.positions, reporter, result, &p->probes));
  markStage(result, "placement");
  return Status::ok();
}

// Plan: the memory check and the cells of the placed probes (placement itself is
// placeScene's). Cells first: a set the interpolation cannot use fails before the bake.
Status planStage(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                 PipelineResult* result, BakePlan* plan, bool sharded = false) {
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

// The probes of a plan, and its placement and cells, into the result (a merge starts here).
void startFromPlan(const BakePlan& plan, ProbeSet* probes, PipelineResult* result) {
  result->placed = plan.placed;
  describePlacement(result);
  result->cells = plan.cell_report;
  result->memory_estimate = plan.memory_estimate;
  *probes = keptProbes(plan.placed);
}

// What a bake that takes up a plan starts from: the inputs, the imported scene, its ray
// tracer, and the plan's probes, placement and cells in the result.
Status placedFromPlan(const PipelineSettings& settings, const BakePlan& plan, Reporter& reporter,
                      PipelineResult* result, Placed* p) {
  PB_RETURN_IF_ERROR(readInputs(settings, &p->in));
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &p->scene));
  PB_RETURN_IF_ERROR(RayTracer::build(p->scene, &p->tracer));
  startFromPlan(plan, &p->probes, result);
  return Status::ok();
}

// After the probe file: the scene view (with a debug folder) and the result's counts.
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

// Merge: the slices' probes, then every stage that reads the whole set (held-out bakes,
// priority, target rounds, SH orders, depth maps of added probes, deringing, evaluation) and
// the scene view.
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
  PB_RETURN_IF_ERROR(targetStage(settings, scene, tracer, moments, cache, reporter, &probes, &cells,
                                 try_denoise, result));
  markStage(result, "priority and target rounds");
  PB_RETURN_IF_ERROR(denoiseStage(settings, tracer, reporter, &probes, cells, &denoised, result));
  result->bake_seconds = bake_seconds + result->cache_seconds + secondsSince(merge_start);

  out->file = probeFileFrom(probes, result->placed, std::move(cells));
  PB_RETURN_IF_ERROR(
      finishFile(settings, scene, tracer, probes, held_out, moments, reporter, &out->file, result));
  markStage(result, "probe file");
  closeBake(settings, p, start, reporter, out, result);
  return Status::ok();
}

// The plan's identity: its options and its inputs' bytes.
Status planIdentity(const PipelineSettings& settings, BakePlan* plan) {
  plan->args = settings.plan_args;
  // The scene is an input, not a setting: a plan of other scene bytes is another plan.
  std::vector<std::string> options = settings.plan_args;
  const auto scene = std::find(options.begin(), options.end(), settings.scene_path);
  if (scene != options.end()) options.erase(scene);
  plan->settings_id = planSettingsId(options);
  std::vector<std::string> inputs = {settings.scene_path, settings.positions_path, settings.env_path,
                                     settings.reference_path};
  inputs.insert(inputs.end(), settings.plan_inputs.begin(), settings.plan_inputs.end());
  return hashInputFiles(inputs, &plan->inputs_id);
}

std::string shardPath(const std::string& dir, uint32_t index) {
  return (std::filesystem::path(dir) / ("shard." + std::to_string(index) + ".bin")).string();
}

// How many slices a checkpointed bake writes: about 2048 probes each, at most 256.
uint32_t checkpointShards(size_t probes) {
  return uint32_t(std::clamp<size_t>((probes + 2047) / 2048, 1, 256));
}

// A checkpointed one-machine bake (settings.checkpoint_dir): the plan and each slice are
// written there as they finish, and a bake of the same options and inputs started again
// takes up the plan and the slices it finds.
Status checkpointedSlices(const PipelineSettings& settings, Placed& p, Reporter& reporter,
                          PipelineResult* result, BakePlan* plan, std::vector<BakedSlice>* slices) {
  std::error_code ec;
  std::filesystem::create_directories(settings.checkpoint_dir, ec);
  if (ec || !std::filesystem::is_directory(settings.checkpoint_dir))
    return {ErrorCode::kIo, settings.checkpoint_dir + ": cannot create the checkpoint folder"};
  const std::string plan_path = (std::filesystem::path(settings.checkpoint_dir) / "plan.pbp").string();
  BakePlan identity;
  PB_RETURN_IF_ERROR(planIdentity(settings, &identity));
  BakePlan found;
  const bool reuse = std::filesystem::exists(plan_path) && readPlan(plan_path, &found).isOk() &&
                     found.settings_id == identity.settings_id &&
                     found.inputs_id == identity.inputs_id;
  if (reuse) {
    *plan = std::move(found);
    reporter.stage("checkpoint: " + plan_path + " taken up (placement and cells)");
    PB_RETURN_IF_ERROR(placedFromPlan(settings, *plan, reporter, result, &p));
  } else {
    PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &p));
    *plan = std::move(identity);
    PB_RETURN_IF_ERROR(planStage(settings, p, reporter, result, plan));
    sealPlan(plan);
    PB_RETURN_IF_ERROR(writePlanFile(plan_path, *plan));
  }
  const uint32_t count = checkpointShards(p.probes.size());
  std::unique_ptr<RadianceCache> cache;
  BakedSlice shared;
  bool cache_built = false;
  size_t reused = 0;
  for (uint32_t i = 0; i < count; ++i) {
    const std::string path = shardPath(settings.checkpoint_dir, i);
    BakedSlice slice;
    if (std::filesystem::exists(path) && readShard(path, &slice).isOk() &&
        slice.plan_id == plan->plan_id && slice.settings_id == plan->settings_id &&
        slice.index == i && slice.count == count) {
      slices->push_back(std::move(slice));
      ++reused;
      continue;
    }
    if (!cache_built) {
      PB_RETURN_IF_ERROR(cacheStage(settings, p.scene, *p.tracer, p.probes.positions, reporter, &cache, &shared));
      cache_built = true;
    }
    slice = BakedSlice{};
    slice.plan_id = plan->plan_id;
    slice.settings_id = plan->settings_id;
    slice.index = i;
    slice.count = count;
    slice.begin = shardBegin(p.probes.size(), i, count);
    slice.end = shardBegin(p.probes.size(), i + 1, count);
    slice.cache_mode = shared.cache_mode;
    slice.cache = shared.cache;
    slice.cache_seconds = shared.cache_seconds;
    PB_RETURN_IF_ERROR(sliceStage(settings, p.scene, *p.tracer, p.probes, result->placed, plan->cells,
                                  cache.get(), reporter, &slice));
    PB_RETURN_IF_ERROR(writeShardFile(path, slice));
    slices->push_back(std::move(slice));
  }
  reporter.stage("checkpoint: " + std::to_string(reused) + " of " + std::to_string(count) +
                 " slices taken up from " + settings.checkpoint_dir);
  // The cache is counted once (its stats ride on every slice).
  for (size_t i = 1; i < slices->size(); ++i) (*slices)[i].cache_seconds = 0;
  return Status::ok();
}

}  // namespace

Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  const ThreadLimit limit(settings.threads);
  Placed placed;
  BakePlan plan;
  std::vector<BakedSlice> slices;
  std::unique_ptr<RadianceCache> cache;  // the bake's, for the target rounds (null: none built)
  if (!settings.checkpoint_dir.empty()) {
    PB_RETURN_IF_ERROR(checkpointedSlices(settings, placed, reporter, result, &plan, &slices));
    markStage(result, "bake and depth maps (checkpointed slices)");
  } else {
    PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &placed));
    PB_RETURN_IF_ERROR(planStage(settings, placed, reporter, result, &plan));
    BakedSlice all;
    all.end = placed.probes.size();
    PB_RETURN_IF_ERROR(cacheStage(settings, placed.scene, *placed.tracer, placed.probes.positions,
                                  reporter, &cache, &all));
    markStage(result, "radiance cache");
    PB_RETURN_IF_ERROR(sliceStage(settings, placed.scene, *placed.tracer, placed.probes, result->placed,
                                  plan.cells, cache.get(), reporter, &all));
    markStage(result, "bake and depth maps");
    slices.push_back(std::move(all));
  }
  result->cells = plan.cell_report;
  return mergeStage(settings, placed, std::move(plan.cells), std::move(slices), cache.get(), start,
                    reporter, out, result);
}

Status planBake(const PipelineSettings& settings, Reporter& reporter, BakePlan* plan,
                PipelineResult* result) {
  *result = PipelineResult{};
  PB_RETURN_IF_ERROR(validateSettings(settings));
  if (settings.feedback_passes > 0)
    return {ErrorCode::kUsage, "probe feedback passes read every probe at once: a sharded bake "
                               "cannot use them"};
  const ThreadLimit limit(settings.threads);
  Placed placed;
  *plan = BakePlan{};
  PB_RETURN_IF_ERROR(planIdentity(settings, plan));
  PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &placed));
  PB_RETURN_IF_ERROR(planStage(settings, placed, reporter, result, plan, true));
  plan->cwd = std::filesystem::current_path().string();
  sealPlan(plan);
  return Status::ok();
}

Status bakeShard(const PipelineSettings& settings, const BakePlan& plan, uint32_t index,
                 uint32_t count, Reporter& reporter, BakedSlice* slice) {
  *slice = BakedSlice{};
  const ThreadLimit limit(settings.threads);
  Scene scene;
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &scene));
  std::unique_ptr<RayTracer> tracer;
  PB_RETURN_IF_ERROR(RayTracer::build(scene, &tracer));
  const ProbeSet probes = keptProbes(plan.placed);
  slice->plan_id = plan.plan_id;
  slice->settings_id = plan.settings_id;
  slice->index = index;
  slice->count = count;
  slice->begin = shardBegin(probes.size(), index, count);
  slice->end = shardBegin(probes.size(), index + 1, count);
  const uint64_t needed = shardBytes(settings, plan, size_t(slice->end - slice->begin),
                                     scene.triangles.size());
  PB_RETURN_IF_ERROR(checkMemory("shard " + std::to_string(index) + " of " + std::to_string(count) +
                                     " (" + std::to_string(slice->end - slice->begin) + " probes)",
                                 needed, availableMemoryBytes(), "split the plan into more shards"));
  std::unique_ptr<RadianceCache> cache;
  PB_RETURN_IF_ERROR(cacheStage(settings, scene, *tracer, probes.positions, reporter, &cache, slice));
  return sliceStage(settings, scene, *tracer, probes, plan.placed, plan.cells, cache.get(), reporter, slice);
}

Status checkShards(const std::string& plan_path, const BakePlan& plan,
                   const std::vector<std::string>& paths, const std::vector<BakedSlice>& shards) {
  if (shards.empty()) return {ErrorCode::kUsage, plan_path + ": no shard files to merge"};
  const uint32_t count = shards[0].count;
  std::vector<size_t> seen(count, SIZE_MAX);
  const size_t probes = plan.probes();
  for (size_t k = 0; k < shards.size(); ++k) {
    const BakedSlice& s = shards[k];
    if (s.settings_id != plan.settings_id)
      return {ErrorCode::kBadInput, paths[k] + ": baked with other settings than " + plan_path};
    if (s.plan_id != plan.plan_id)
      return {ErrorCode::kBadInput, paths[k] + ": from another plan than " + plan_path +
                                        " (another scene, placement or cells)"};
    if (s.count != count)
      return {ErrorCode::kBadInput, paths[k] + ": a shard of " + std::to_string(s.count) +
                                        ", but " + paths[0] + " is a shard of " + std::to_string(count)};
    if (s.begin != shardBegin(probes, s.index, count) || s.end != shardBegin(probes, s.index + 1, count))
      return {ErrorCode::kBadInput, paths[k] + ": its probes are not shard " + std::to_string(s.index) +
                                        " of " + std::to_string(count) + " of " + plan_path};
    if (seen[s.index] != SIZE_MAX)
      return {ErrorCode::kBadInput, paths[k] + ": shard " + std::to_string(s.index) + " of " +
                                        std::to_string(count) + " again (also " + paths[seen[s.index]] + ")"};
    seen[s.index] = k;
  }
  for (uint32_t i = 0; i < count; ++i)
    if (seen[i] == SIZE_MAX)
      return {ErrorCode::kBadInput, plan_path + ": shard " + std::to_string(i) + " of " +
                                        std::to_string(count) + " is missing"};
  return Status::ok();
}

namespace {

// Whether a merge streams its shards: no stage after the bake reads every probe's bake at
// once (probe priority, the end-to-end target's rounds and denoising do).
bool streamsShards(const PipelineSettings& s) {
  return !s.prioritized() && !(s.end_to_end_target > 0) && s.denoise != DenoiseMode::kOn;
}

// A streamed merge's peak before the maps: the plan, the file's per-probe arrays, one shard
// read whole and decoded. Per probe: position 12 B in the plan's placement (~48 B a record)
// and in the file, SH 108 B, stats 32 B, order 1 B and bands 264 B, map index 4 B, VIS1's
// incidence ~100 B.
uint64_t streamedMergeBytes(size_t probes, const Cells& cells, uint64_t largest_shard, size_t triangles) {
  return (uint64_t(160) << 20) + uint64_t(triangles) * 300 + uint64_t(probes) * 580 +
         2 * cellBytes(cells) + 2 * largest_shard;
}

// A merge that holds one shard at a time (README "Sharded bakes"): every shard is read whole
// once to check it (its checksum, that it belongs), then again in order for its probes' SH,
// stats, orders, lobes and which of its depth maps the file keeps, then its maps a third time
// for the kept ones. The same bytes as mergeStage's.
Status streamShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                    const std::vector<std::string>& shard_paths, Clock::time_point start,
                    Reporter& reporter, PipelineResult* result) {
  std::vector<BakedSlice> shards(shard_paths.size());
  std::vector<uint64_t> maps_at(shard_paths.size(), 0), sizes(shard_paths.size(), 0);
  float far = 0;
  for (size_t k = 0; k < shard_paths.size(); ++k) {
    PB_RETURN_IF_ERROR(readShard(shard_paths[k], &shards[k], &maps_at[k]));
    if (shards[k].visibility_resolution != settings.visibility_resolution)
      return {ErrorCode::kBadInput, shard_paths[k] + ": its depth maps are not of " + plan_path +
                                        "'s resolution"};
    far = std::max(far, largestMean(shards[k].moments.data(), shards[k].moments.size()));
    std::error_code ec;
    sizes[k] = std::filesystem::file_size(shard_paths[k], ec);
    std::vector<ProbeBake>().swap(shards[k].baked);
    std::vector<float>().swap(shards[k].moments);
  }
  PB_RETURN_IF_ERROR(checkShards(plan_path, plan, shard_paths, shards));
  std::vector<size_t> order(shards.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return shards[a].index < shards[b].index; });
  reporter.stage("merge: " + std::to_string(shards.size()) + " shards of " +
                 std::to_string(plan.probes()) + " probes, streamed (one shard in memory at a time)");
  markStage(result, "shards checked");
  const ThreadLimit limit(settings.threads);
  Placed p;
  PB_RETURN_IF_ERROR(placedFromPlan(settings, plan, reporter, result, &p));
  plan.placed = Placement{};  // result->placed holds it now
  const size_t n = p.probes.size();
  result->memory_estimate = streamedMergeBytes(n, plan.cells, *std::max_element(sizes.begin(), sizes.end()),
                                               p.scene.triangles.size());
  if (const Status fits = checkMemory("a merge of " + std::to_string(n) + " probes", result->memory_estimate,
                                      availableMemoryBytes(), "split the plan into more shards");
      !fits.isOk())
    return {fits.code(), plan_path + ": " + fits.message()};
  markStage(result, "import");

  BakeOutputs out;
  ProbeFile& file = out.file;
  file.sh_half = settings.sh_half;
  file.positions.reserve(n);
  for (const glm::vec3& q : p.probes.positions) file.positions.push_back({q.x, q.y, q.z});
  file.cells = std::move(plan.cells);
  file.radiance_sh.reserve(n);
  file.stats.reserve(n);
  file.sh_order.reserve(n);
  file.sh_high.reserve(n);
  const bool lobes = settings.storesLobes(), vis = settings.visibility_resolution > 0;
  const size_t per = size_t(settings.visibility_resolution) * settings.visibility_resolution * 2;
  std::unique_ptr<VisibilityCompactor> compactor;
  if (vis && settings.visibility_encoding == VisibilityEncoding::kCompact)
    compactor = std::make_unique<VisibilityCompactor>(settings.visibility_resolution, far, file.positions,
                                                      file.cells);
  else if (vis) {
    file.visibility.resolution = settings.visibility_resolution;
    file.visibility.moments.reserve(n * per);
  }
  if (lobes) startPunctualLobes(p.scene.lights, &file);
  for (size_t k : order) {
    BakedSlice slice;
    PB_RETURN_IF_ERROR(readShard(shard_paths[k], &slice));
    if (slice.plan_id != shards[k].plan_id || slice.index != shards[k].index ||
        slice.begin != shards[k].begin || slice.end != shards[k].end)
      return {ErrorCode::kBadInput, shard_paths[k] + ": changed while it was merged"};
    appendToFile(p.probes.records, size_t(slice.begin), slice.baked, result->placed, &file);
    appendShOrders(slice.baked, evaluationNormals(), settings.sh_order, settings.sh_order_error, lobes,
                   &file.sh_order, &file.sh_high);
    if (lobes) appendPunctualLobes(slice.baked, &file);
    if (compactor)
      compactor->decide(size_t(slice.begin), &slice.moments);
    else if (vis)
      file.visibility.moments.insert(file.visibility.moments.end(), slice.moments.begin(), slice.moments.end());
    result->rays += slice.rays;
  }
  endShOrders(&file.sh_order, &file.sh_high);
  reportShOrders(file, reporter, result);
  const BakedSlice& first = shards[order.front()];
  result->cache_mode = first.cache_mode;
  result->cache = first.cache;
  if (result->cache_mode != RadianceCacheMode::kOff) result->rays += first.cache.rays;
  if (lobes) {
    endPunctualLobes(&file);
    shadowMapsOf(p.scene, *p.tracer, settings.shadow_map_resolution, &file);
  }
  markStage(result, "shards in");
  if (compactor) {
    const uint64_t bytes = uint64_t(compactor->kept()) * per * sizeof(float);
    if (const Status fits = checkMemory("the merge's " + std::to_string(compactor->kept()) + " kept depth maps",
                                        bytes, availableMemoryBytes(), "lower --visibility-resolution");
        !fits.isOk())
      return {fits.code(), plan_path + ": " + fits.message()};
    compactor->reserve(compactor->kept());
    std::vector<float> maps;
    constexpr size_t kMapsARead = 65536;
    for (size_t k : order)
      for (size_t at = size_t(shards[k].begin); at < size_t(shards[k].end); at += kMapsARead) {
        const size_t count = std::min(kMapsARead, size_t(shards[k].end) - at);
        PB_RETURN_IF_ERROR(readShardMaps(shard_paths[k],
                                         maps_at[k] + (at - shards[k].begin) * per * sizeof(float),
                                         count * per, &maps));
        compactor->keep(at, &maps);
      }
    file.visibility = compactor->finish();
    compactor.reset();
  }
  if (vis) reportVisibility(settings, file, reporter);
  markStage(result, "depth maps in");
  const auto merge_start = Clock::now();
  HeldOut held_out;
  PB_RETURN_IF_ERROR(bakeHeldOut(p.scene, *p.tracer, settings.bake, settings.evaluate_points, &held_out));
  result->bake_seconds = secondsSince(merge_start);
  PB_RETURN_IF_ERROR(finishFileTail(settings, p.scene, *p.tracer, held_out, reporter, &file, result));
  markStage(result, "probe file");
  closeBake(settings, p, start, reporter, &out, result);
  return writeOutputs(settings, std::move(out), reporter, result);
}

}  // namespace

Status mergeShards(const PipelineSettings& settings, const std::string& plan_path, BakePlan plan,
                   const std::vector<std::string>& shard_paths, Reporter& reporter,
                   PipelineResult* result) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  PB_RETURN_IF_ERROR(validateSettings(settings));
  if (streamsShards(settings))
    return streamShards(settings, plan_path, std::move(plan), shard_paths, start, reporter, result);
  // The whole-set stages hold every probe's bake and map: the one-machine bake's peak (its
  // probes' share; the scene's is not known before the import).
  const Status fits = checkMemory("a merge of " + std::to_string(plan.probes()) +
                                      " probes that runs probe priority, target rounds or denoising",
                                  estimatedBakeBytes(settings, plan.probes(), 0), availableMemoryBytes(),
                                  "a merge streams its shards only without them");
  if (!fits.isOk()) return {fits.code(), plan_path + ": " + fits.message()};
  std::vector<BakedSlice> shards(shard_paths.size());
  for (size_t k = 0; k < shard_paths.size(); ++k) PB_RETURN_IF_ERROR(readShard(shard_paths[k], &shards[k]));
  PB_RETURN_IF_ERROR(checkShards(plan_path, plan, shard_paths, shards));
  std::sort(shards.begin(), shards.end(),
            [](const BakedSlice& a, const BakedSlice& b) { return a.index < b.index; });
  for (size_t i = 1; i < shards.size(); ++i) shards[i].cache_seconds = 0;
  reporter.stage("merge: " + std::to_string(shards.size()) + " shards of " +
                 std::to_string(plan.probes()) + " probes");
  const ThreadLimit limit(settings.threads);
  Placed placed;
  PB_RETURN_IF_ERROR(placedFromPlan(settings, plan, reporter, result, &placed));
  BakeOutputs out;
  markStage(result, "import");
  PB_RETURN_IF_ERROR(mergeStage(settings, placed, std::move(plan.cells), std::move(shards),
                                nullptr, start, reporter, &out, result));
  return writeOutputs(settings, std::move(out), reporter, result);
}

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
  if (settings.end_to_end_target > 0)
    out->extra_paths = uint64_t(settings.end_to_end_rounds) * TargetSettings{}.points *
                       TargetSettings{}.samples;
  out->visibility_rays = uint64_t(probes.size()) * settings.visibility_resolution *
                         settings.visibility_resolution * 4;
  // Calibration: up to 16 of the probes, spread over the set, at a fixed path count.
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

Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result) {
  PB_RETURN_IF_ERROR(validateSettings(settings));
  BakeOutputs out;
  PB_RETURN_IF_ERROR(bakeToProbeFile(settings, reporter, &out, result));
  return writeOutputs(settings, std::move(out), reporter, result);
}

Status runEvaluation(const EvaluateRequest& request, Reporter& reporter, EndToEndResult* result,
                     Image* slice) {
  const ThreadLimit limit(request.scene.threads);
  std::vector<uint8_t> bytes;
  PB_RETURN_IF_ERROR(readFile(request.probes_path, &bytes, kProbeFileMagicSize, probeFileMagicError));
  DecodeResult decoded = decodeProbeFile(bytes.data(), bytes.size());
  if (!decoded.ok) return {ErrorCode::kBadInput, request.probes_path + ": " + decoded.error};
  if (decoded.file.cells.vertices.empty())
    return {ErrorCode::kBadInput, request.probes_path + ": the file has no cells to interpolate in"};
  std::vector<glm::vec3> points;
  if (!request.points_path.empty())
    PB_RETURN_IF_ERROR(readPositionsFile(request.points_path, &points));
  Scene scene;
  PB_RETURN_IF_ERROR(importScene(request.scene, reporter, &scene));
  std::unique_ptr<RayTracer> tracer;
  PB_RETURN_IF_ERROR(RayTracer::build(scene, &tracer));
  if (request.at_probes)
    for (const auto& p : decoded.file.positions) points.emplace_back(p[0], p[1], p[2]);
  else if (request.points_path.empty())
    points = heldOutPoints(scene, *tracer, request.end_to_end.points, request.end_to_end.seed);
  if (points.empty())
    return {ErrorCode::kBadInput, request.scene.scene_path + ": no free-air point to evaluate at"};
  reporter.stage("evaluate: " + std::to_string(points.size()) + " points, " +
                 std::to_string(request.end_to_end.samples) + " paths each");
  PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, *tracer, decoded.file, points, request.scene.bake,
                                      request.end_to_end, result));
  if (request.slice_columns > 0 && slice) {
    const float y = std::isnan(request.slice_y)
                        ? 0.5f * (scene.bounds.min.y + scene.bounds.max.y) : request.slice_y;
    const SliceGrid grid = endToEndSliceGrid(scene, *tracer, y, request.slice_columns);
    reporter.stage("evaluate: slice of " + std::to_string(grid.points.size()) + " points at y = " +
                   formatFloat(y));
    EndToEndResult at_slice;
    if (!grid.points.empty())
      PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, *tracer, decoded.file, grid.points,
                                          request.scene.bake, request.end_to_end, &at_slice));
    *slice = endToEndSliceImage(grid, at_slice,
                                {{"probebake:tool", "probebake " PROBEBAKE_VERSION},
                                 {"probebake:probes", request.probes_path}});
  }
  return Status::ok();
}

}  // namespace probebake
