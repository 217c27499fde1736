// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/pipeline.h"

#include <chrono>
#include <memory>
#include <string>

#include "bake/dering.h"
#include "bake/ray_tracer.h"
#include "bake/visibility.h"
#include "core/atomic_file.h"
#include "core/memory_budget.h"
#include "core/parallel.h"
#include "evaluate/refine_to_target.h"
#include "import/environment.h"
#include "import/positions_file.h"
#include "output/provenance.h"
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
  result->placement = placementModeName(placed.mode);
  result->candidates = placed.probes.size();
  result->relocated = placed.count(ProbeStatus::kRelocated);
  for (const auto& p : placed.probes)
    if (!p.kept()) result->dropped.push_back(p.candidate);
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

Status memoryStage(const PipelineSettings& settings, const Scene& scene, const ProbeSet& probes,
                   PipelineResult* result) {
  result->memory_estimate = estimatedBakeBytes(settings, probes.size(), scene.triangles.size());
  const Status s = checkMemory("a bake of " + std::to_string(probes.size()) + " probes",
                               result->memory_estimate, availableMemoryBytes(),
                               "raise --spacing, lower --max-probes or --visibility-resolution");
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

Status bakeStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                 const Cells& cells, Reporter& reporter, ProbeSet* probes, PipelineResult* result) {
  BakeSettings b = probeBakeSettings(settings);
  std::unique_ptr<RadianceCache> cache;
  uint64_t expected = 0, paths = 0;
  const RadianceCacheMode mode = resolveCacheMode(settings, scene, probes->size(), b, &expected, &paths);
  if (settings.radiance_cache == RadianceCacheMode::kAuto && mode == RadianceCacheMode::kOff)
    reporter.stage("radiance cache: off (auto: ~" + std::to_string(expected) +
                   " rays expected, more than " + std::to_string(paths) + " paths per probe trace)");
  if (mode != RadianceCacheMode::kOff) {
    const auto start = Clock::now();
    RadianceCacheSettings cs = settings.cache;
    cs.seed = b.seed;
    PB_RETURN_IF_ERROR(RadianceCache::build(scene, tracer, b, cs, &cache));
    const RadianceCacheStats& st = cache->stats();
    result->cache = st;
    result->cache_mode = mode;
    result->cache_seconds = secondsSince(start);
    result->rays += st.rays;
    reporter.stage("radiance cache: " + std::to_string(st.cells) + " cells, " +
                   std::to_string(st.passes) + " passes, " + std::to_string(st.rays) + " rays in " +
                   std::to_string(result->cache_seconds).substr(0, 5) + " s");
    b.cache = cache.get();
    b.cache_depth = mode == RadianceCacheMode::kHit ? 0 : 1;
  }
  reporter.stage("bake: " + std::to_string(probes->size()) + " probes, " +
                 (b.target_error > 0 ? std::to_string(b.min_samples) + ".." +
                                           std::to_string(b.max_samples) +
                                           " samples to a relative error of " +
                                           std::to_string(b.target_error).substr(0, 6)
                                     : std::to_string(b.samples) + " samples"));
  uint64_t rays = 0;
  const Status s = settings.feedback_passes > 0
                       ? bakeProbesWithFeedback(scene, tracer, probes->positions, cells, b,
                                                settings.feedback_passes, reporter, &probes->baked, &rays)
                       : bakeProbes(scene, tracer, probes->positions, b, reporter, &probes->baked, &rays);
  result->rays += rays;
  if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
  return s;
}

// Probe priority, with the held-out error of the set before it (the final set is evaluated
// in finishFile, with the file's own depth moments).
Status priorityStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                     const HeldOut& held_out, Reporter& reporter, ProbeSet* probes, Cells* cells,
                     PipelineResult* result) {
  if (!held_out.empty()) {
    const bool vis = settings.visibility_resolution > 0;
    const Visibility moments = vis ? computeDepthMoments(tracer, probes->positions,
                                                         settings.visibility_resolution,
                                                         visibilityDistance(scene))
                                   : Visibility{};
    PB_RETURN_IF_ERROR(evaluateHeldOut(held_out, probes->positions, probes->radianceSh(),
                                       vis ? &moments : nullptr, &result->evaluation_before));
  }
  PriorityResult pr;
  PB_RETURN_IF_ERROR(prioritize(scene, tracer, probeBakeSettings(settings), settings.priority,
                                settings.visibility_resolution, reporter, probes, &pr));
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

// The end-to-end target: measurement rounds that add probes where the error misses it.
Status targetStage(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                   Reporter& reporter, ProbeSet* probes, Cells* cells, PipelineResult* result) {
  if (!(settings.end_to_end_target > 0)) return Status::ok();
  TargetSettings t;
  t.target = settings.end_to_end_target;
  t.rounds = settings.end_to_end_rounds;
  t.visibility_resolution = settings.visibility_resolution;
  t.sh_order = settings.sh_order;
  t.sh_order_error = settings.sh_order_error;
  PB_RETURN_IF_ERROR(refineToTarget(scene, tracer, probeBakeSettings(settings), t, reporter, probes,
                                    cells, &result->target_rounds));
  recordPriority({}, &result->placed, probes);
  for (const auto& r : result->target_rounds) result->added += r.added;
  return validateProbeCount(settings, probes->size());
}

// Each probe's SH order and its bands 4 and 6 (none stored when every probe is L2).
void assignShOrders(const PipelineSettings& settings, const ProbeSet& probes, Reporter& reporter,
                    ProbeFile* file, PipelineResult* result) {
  shOrdersOf(probes.baked, evaluationNormals(), settings.sh_order, settings.sh_order_error,
             &file->sh_order, &file->sh_high);
  result->sh_orders = {probes.size(), 0, 0};
  if (!file->sh_order.empty()) {
    result->sh_orders = {0, 0, 0};
    for (uint8_t o : file->sh_order) ++result->sh_orders[o / 2 - 1];
  }
  reporter.stage("sh order: " + std::to_string(result->sh_orders[0]) + " L2, " +
                 std::to_string(result->sh_orders[1]) + " + band 4, " +
                 std::to_string(result->sh_orders[2]) + " + bands 4 and 6");
}

// Depth moments, the held-out evaluation with them, the ringing window, provenance.
Status finishFile(const PipelineSettings& settings, const Scene& scene, const RayTracer& tracer,
                  const ProbeSet& probes, const HeldOut& held_out, Reporter& reporter,
                  ProbeFile* file, PipelineResult* result) {
  file->sh_half = settings.sh_half;
  assignShOrders(settings, probes, reporter, file, result);
  if (settings.visibility_resolution > 0) {
    reporter.stage("visibility: depth moments, " + std::to_string(settings.visibility_resolution) +
                   "^2 texels per probe");
    file->visibility = computeDepthMoments(tracer, probes.positions, settings.visibility_resolution,
                                           visibilityDistance(scene));
  }
  if (!held_out.empty()) {
    PB_RETURN_IF_ERROR(evaluateHeldOut(held_out, probes.positions, probes.radianceSh(),
                                       settings.visibility_resolution > 0 ? &file->visibility : nullptr,
                                       &result->evaluation_after));
    if (!settings.prioritized()) result->evaluation_before = result->evaluation_after;
  }
  if (settings.dering) {
    file->window = ShWindow::kPerProbeGaussian;
    size_t windowed = 0;
    for (size_t i = 0; i < file->radiance_sh.size(); ++i) {
      file->stats[i].window = deringToNonNegative(&file->radiance_sh[i]);
      windowed += file->stats[i].window > 0;
    }
    reporter.stage("dering: " + std::to_string(windowed) + " of " +
                   std::to_string(file->radiance_sh.size()) + " probes windowed");
  }
  file->metadata = provenanceMetadata(settings, result->placed, scene, result->cache_mode);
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
  PB_RETURN_IF_ERROR(readInputs(settings, &p->in));
  PB_RETURN_IF_ERROR(importScene(settings, reporter, &p->scene));
  PB_RETURN_IF_ERROR(RayTracer::build(p->scene, &p->tracer));
  return placeStage(settings, p->scene, *p->tracer, p->in.positions, reporter, result, &p->probes);
}

}  // namespace

Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, BakeOutputs* out,
                       PipelineResult* result) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  const ThreadLimit limit(settings.threads);
  Placed placed;
  PB_RETURN_IF_ERROR(placeScene(settings, reporter, result, &placed));
  Inputs& in = placed.in;
  const Scene& scene = placed.scene;
  const std::unique_ptr<RayTracer>& tracer = placed.tracer;
  ProbeSet& probes = placed.probes;
  PB_RETURN_IF_ERROR(memoryStage(settings, scene, probes, result));
  // Cells first: a probe set the interpolation cannot use fails before the expensive bake.
  Cells cells;
  PB_RETURN_IF_ERROR(cellStage(probeSource(settings, result->placed), probes, reporter, &cells,
                               &result->cells));
  if (!settings.prioritized()) PB_RETURN_IF_ERROR(checkFinalSet(settings, in, probes));

  const auto bake_start = Clock::now();
  PB_RETURN_IF_ERROR(bakeStage(settings, scene, *tracer, cells, reporter, &probes, result));
  HeldOut held_out;
  PB_RETURN_IF_ERROR(
      bakeHeldOut(scene, *tracer, settings.bake, settings.evaluate_points, &held_out));
  if (settings.prioritized()) {
    PB_RETURN_IF_ERROR(priorityStage(settings, scene, *tracer, held_out, reporter, &probes, &cells, result));
    PB_RETURN_IF_ERROR(checkFinalSet(settings, in, probes));
  }
  PB_RETURN_IF_ERROR(targetStage(settings, scene, *tracer, reporter, &probes, &cells, result));
  result->bake_seconds = secondsSince(bake_start);

  out->file = probeFileFrom(probes, result->placed, std::move(cells));
  PB_RETURN_IF_ERROR(
      finishFile(settings, scene, *tracer, probes, held_out, reporter, &out->file, result));
  if (!settings.debug_dir.empty()) {
    reporter.stage("view: rendering the scene with interpolated probe lighting");
    out->view = sceneView(scene, *tracer, out->file, 480, 360,
                          {{"probebake:tool", "probebake " PROBEBAKE_VERSION},
                           {"probebake:settings", out->file.metadata}},
                          settings.view == ViewFrom::kSceneCamera);
  }
  out->reference = std::move(in.reference);
  result->probes = probes.size();
  result->counts = scene.counts;
  result->materials = scene.materials.size() - 1;  // without the glTF default material
  result->lights = scene.lights.size();
  result->total_seconds = secondsSince(start);
  return Status::ok();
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
  if (request.points_path.empty())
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
