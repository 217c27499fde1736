#include "pipeline.h"


#include <algorithm>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

#include "atomic_file.h"
#include "debug_images.h"
#include "dering.h"
#include "environment.h"
#include "positions_file.h"
#include "priority.h"
#include "report.h"
#include "scene_view.h"
#include "visibility.h"
#include "ray_tracer.h"
#include "parallel.h"

namespace probebake {
namespace {

using Clock = std::chrono::steady_clock;

// FNV-1a, 64-bit: provenance hashes of the scene and settings (not a security measure).
class Fnv1a {
 public:
  void add(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001B3ull;
  }
  template <typename T>
  void addVector(const std::vector<T>& v) {
    add(v.data(), v.size() * sizeof(T));
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)hash_);
    return buf;
  }

 private:
  uint64_t hash_ = 0xCBF29CE484222325ull;
};

std::string sceneHash(const Scene& s) {
  Fnv1a h;
  h.addVector(s.vertices);
  h.addVector(s.triangles);
  h.addVector(s.triangle_material);
  for (const auto& m : s.materials) {
    h.add(&m.albedo, sizeof m.albedo);
    h.add(&m.alpha, sizeof m.alpha);
    h.add(&m.emission, sizeof m.emission);
    for (const TextureRef* t : {&m.base_color, &m.emissive}) {
      h.add(&t->texture, sizeof t->texture);
      h.add(&t->texcoord, sizeof t->texcoord);
      h.add(&t->transform, sizeof t->transform);
    }
    const char flags[3] = {char(m.double_sided), char(m.alpha_mode), 0};
    h.add(flags, 3);
    h.add(&m.alpha_cutoff, sizeof m.alpha_cutoff);
  }
  for (const auto& t : s.textures) {
    h.addVector(t.rgba);
    const int32_t dims[5] = {t.width, t.height, int32_t(t.wrap_s), int32_t(t.wrap_t), t.nearest};
    h.add(dims, sizeof dims);
  }
  h.addVector(s.corner_uv[0]);
  h.addVector(s.corner_uv[1]);
  h.addVector(s.corner_colour);
  h.add(&s.sky, sizeof s.sky);
  return h.hex();
}

std::string formatFloat(float v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

}  // namespace

Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, ProbeFile* file,
                       PipelineResult* result, Image* view) {
  *result = PipelineResult{};
  const auto start = Clock::now();
  const ThreadLimit limit(settings.threads);

  reporter.stage("import " + settings.scene_path);
  Scene scene;
  PB_RETURN_IF_ERROR(importGltf(settings.scene_path, settings.import, reporter, &scene));
  if (!settings.env_path.empty())
    PB_RETURN_IF_ERROR(loadEnvironment(settings.env_path, settings.env_intensity,
                                       settings.env_rotation, &scene.environment));
  reporter.stage("scene: " + std::to_string(scene.counts.triangles_kept) + " triangles (" +
                 std::to_string(scene.counts.triangles_degenerate +
                                scene.counts.triangles_non_finite) +
                 " dropped), " + std::to_string(scene.counts.emissive_triangles) + " emissive");

  std::unique_ptr<RayTracer> tracer;
  PB_RETURN_IF_ERROR(RayTracer::build(scene, &tracer));

  PlacementSettings placement_settings = settings.placement;
  if (!settings.positions_path.empty()) {
    PB_RETURN_IF_ERROR(readPositionsFile(settings.positions_path, &placement_settings.positions));
    if (placement_settings.mode != PlacementMode::kAuto &&
        placement_settings.mode != PlacementMode::kPositions)
      return {ErrorCode::kUsage, std::string("--positions conflicts with --placement ") +
                                     placementModeName(placement_settings.mode)};
  }
  Placement& placed = result->placed;
  {
    const Status s = placeProbes(scene, *tracer, placement_settings, &placed);
    if (!s.isOk()) return {s.code(), settings.scene_path + ": " + s.message()};
    for (const auto& w : placed.warnings) reporter.warning(settings.scene_path + ": " + w);
  }
  const std::string placement = placementModeName(placed.mode);
  const float spacing = placed.spacing;
  std::vector<glm::vec3> positions, offsets;
  std::vector<bool> relocated;
  std::vector<int64_t> records;  // placement record of each probe
  for (size_t i = 0; i < placed.probes.size(); ++i) {
    const auto& p = placed.probes[i];
    if (!p.kept()) continue;
    positions.push_back(p.position);
    offsets.push_back(p.position - p.candidate);
    relocated.push_back(p.status == ProbeStatus::kRelocated);
    records.push_back(int64_t(i));
  }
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
  if (positions.empty())
    return {ErrorCode::kBadInput, settings.scene_path +
                                      ": every candidate probe lies inside geometry; give "
                                      "--positions or a finer --spacing"};
  std::string spacing_text;
  if (placed.mode == PlacementMode::kGrid)
    spacing_text = (settings.placement.adaptive_levels > 0 ? ", finest spacing " : ", spacing ") +
                   formatFloat(spacing);
  else if (placed.mode == PlacementMode::kVolumes)
    spacing_text = ": " + std::to_string(scene.volumes.size()) + " authored volume(s), " +
                   std::to_string(scene.markers.size()) + " marker(s)";
  reporter.stage("place: " + std::to_string(positions.size()) + " probes (" + placement +
                 spacing_text + ")");

  // Cells first: a probe set the interpolation cannot use fails before the expensive bake.
  Cells cells;
  PB_RETURN_IF_ERROR(buildCells(positions, &cells, &result->cells));
  if (result->cells.unused_probes)
    reporter.warning(std::to_string(result->cells.unused_probes) +
                     " probes are not vertices of any cell");
  if (result->cells.slivers)
    reporter.warning(std::to_string(result->cells.slivers) + " sliver tetrahedra");

  const BakeSettings& b = settings.bake;
  reporter.stage("bake: " + std::to_string(positions.size()) + " probes, " +
                 (b.target_error > 0 ? std::to_string(b.min_samples) + ".." +
                                           std::to_string(b.max_samples) +
                                           " samples to a relative error of " +
                                           std::to_string(b.target_error).substr(0, 6)
                                     : std::to_string(b.samples) + " samples"));
  std::vector<ProbeBake> baked;
  const auto bake_start = Clock::now();
  if (settings.feedback_passes == 0) {
    PB_RETURN_IF_ERROR(bakeProbes(scene, *tracer, positions, settings.bake, reporter, &baked,
                                  &result->rays));
  } else {
    // Pass 0: one bounce; pass k: one bounce plus the irradiance of pass k-1 at each hit.
    ProbeFile previous;
    for (const auto& p : positions) previous.positions.push_back({p.x, p.y, p.z});
    previous.cells = cells;
    for (uint32_t pass = 0; pass <= settings.feedback_passes; ++pass) {
      BakeSettings pass_settings = settings.bake;
      pass_settings.probe_feedback = true;
      pass_settings.feedback = pass == 0 ? nullptr : &previous;
      uint64_t rays = 0;
      PB_RETURN_IF_ERROR(
          bakeProbes(scene, *tracer, positions, pass_settings, reporter, &baked, &rays));
      result->rays += rays;
      previous.radiance_sh.clear();
      for (const auto& pb : baked) previous.radiance_sh.push_back(pb.reflected_sh);
    }
  }
  const PrioritySettings& pr = settings.priority;
  const bool prioritized = pr.prune_error > 0 || pr.refine_error > 0;
  std::vector<glm::vec3> eval_at;
  std::vector<ShRgb> eval_want;
  double eval_floor = 0;
  // The held-out error of the current probe set; `moments` are its depth moments (computed
  // here when not given).
  auto evaluate = [&](ErrorSummary* out, const Visibility* moments) -> Status {
    std::vector<ShRgb> sh;
    for (const auto& pb : baked) sh.push_back(pb.radiance_sh);
    Visibility own;
    if (!moments && settings.visibility_resolution > 0) {
      own = computeDepthMoments(*tracer, positions, settings.visibility_resolution, 4.0f * scene.scale());
      moments = &own;
    }
    std::vector<double> e;
    PB_RETURN_IF_ERROR(interpolationErrors(positions, sh, eval_at, eval_want, eval_floor, &e, moments));
    *out = summarize(e);
    return Status::ok();
  };
  if (settings.evaluate_points > 0) {
    // Held-out checkpoints: never added as probes; the same points for any placement.
    eval_at = checkpointPositions(scene, *tracer, settings.evaluate_points, settings.bake.seed + 2);
    BakeSettings eb = settings.bake;
    eb.seed ^= 0xE7A1u;
    std::vector<ProbeBake> ref;
    uint64_t rays = 0;
    Reporter quiet(Reporter::Mode::kQuiet);
    PB_RETURN_IF_ERROR(bakeProbes(scene, *tracer, eval_at, eb, quiet, &ref, &rays));
    for (const auto& r : ref) eval_want.push_back(r.radiance_sh);
    eval_floor = errorFloor(eval_want);
    // Before priority changes the set (the final set is evaluated with the file's moments).
    if (prioritized) PB_RETURN_IF_ERROR(evaluate(&result->evaluation_before, nullptr));
  }
  if (prioritized) {
    if (settings.feedback_passes > 0)
      return {ErrorCode::kUsage, "--prune-error / --refine-error do not combine with --feedback-passes"};
    std::vector<PriorityProbe> probes;
    for (size_t i = 0; i < positions.size(); ++i) probes.push_back({positions[i], baked[i], records[i]});
    PriorityResult pres;
    PrioritySettings prs = pr;
    prs.visibility_resolution = settings.visibility_resolution;
    prs.visibility_distance = 4.0f * scene.scale();
    PB_RETURN_IF_ERROR(prioritize(scene, *tracer, settings.bake, prs, reporter, &probes, &pres));
    result->rays += pres.rays;
    for (int64_t r : pres.pruned) placed.probes[size_t(r)].status = ProbeStatus::kPruned;
    positions.clear(), offsets.clear(), relocated.clear(), records.clear(), baked.clear();
    for (const auto& q : probes) {
      int64_t r = q.record;
      if (r < 0) {
        PlacedProbe added;
        added.candidate = added.position = q.position;
        added.source = ProbeSource::kRefined;
        placed.probes.push_back(added);
        r = int64_t(placed.probes.size() - 1);
      }
      const auto& rec = placed.probes[size_t(r)];
      positions.push_back(q.position);
      offsets.push_back(rec.position - rec.candidate);
      relocated.push_back(rec.status == ProbeStatus::kRelocated);
      records.push_back(r);
      baked.push_back(q.bake);
    }
    result->pruned = pres.pruned.size();
    result->added = pres.added;
    PB_RETURN_IF_ERROR(buildCells(positions, &cells, &result->cells));
    reporter.stage("priority: " + std::to_string(pres.pruned.size()) + " pruned, " +
                   std::to_string(pres.added) + " added: " + std::to_string(positions.size()) +
                   " probes");
  }
  result->bake_seconds = std::chrono::duration<double>(Clock::now() - bake_start).count();

  *file = ProbeFile{};
  for (size_t i = 0; i < positions.size(); ++i) {
    file->positions.push_back({positions[i].x, positions[i].y, positions[i].z});
    file->radiance_sh.push_back(baked[i].radiance_sh);
    file->stats.push_back(baked[i].stats);
    if (i < relocated.size() && relocated[i]) {
      file->stats.back().flags |= kProbeRelocated;
      file->stats.back().offset = {offsets[i].x, offsets[i].y, offsets[i].z};
    }
  }
  file->cells = std::move(cells);
  file->sh_half = settings.sh_half;
  if (settings.visibility_resolution > 0) {
    reporter.stage("visibility: depth moments, " + std::to_string(settings.visibility_resolution) +
                   "^2 texels per probe");
    file->visibility = computeDepthMoments(*tracer, positions, settings.visibility_resolution,
                                           4.0f * scene.scale());
  }
  if (!eval_at.empty()) {
    PB_RETURN_IF_ERROR(evaluate(&result->evaluation_after,
                                settings.visibility_resolution > 0 ? &file->visibility : nullptr));
    if (!prioritized) result->evaluation_before = result->evaluation_after;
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
  std::ostringstream settings_text;
  settings_text << "placement=" << placement << "\n"
                << "spacing=" << formatFloat(spacing) << "\n"
                << "samples=" << (b.target_error > 0 ? 0 : b.samples) << "\n"
                << "target_error=" << formatFloat(b.target_error) << "\n"
                << "min_samples=" << b.min_samples << "\n"
                << "max_samples=" << b.max_samples << "\n"
                << "next_event=" << (b.next_event ? (b.mis ? "mis" : "nee") : "off") << "\n"
                << "directions=" << (b.low_discrepancy ? "r2" : "random") << "\n"
                << "clamp=" << formatFloat(b.clamp) << "\n"
                << "feedback_passes=" << settings.feedback_passes << "\n"
                << "env=" << std::filesystem::path(settings.env_path).filename().string() << "\n"
                << "env_intensity=" << formatFloat(settings.env_intensity) << "\n"
                << "env_rotation=" << formatFloat(settings.env_rotation) << "\n"
                << "validity="
                << (settings.placement.validity && placed.mode != PlacementMode::kPositions
                        ? "relocate"
                        : "off")
                << "\n"
                << "adaptive_levels=" << settings.placement.adaptive_levels << "\n"
                << "prune_error=" << formatFloat(pr.prune_error) << "\n"
                << "refine_error=" << formatFloat(pr.refine_error) << "\n"
                << "visibility_resolution=" << settings.visibility_resolution << "\n"
                << "dering=" << (settings.dering ? "per-probe-gaussian" : "off") << "\n"
                << "seed=" << settings.bake.seed << "\n"
                << "max_bounces=" << settings.bake.max_bounces << "\n"
                << "roulette_depth=" << settings.bake.roulette_depth << "\n"
                << "estimator=" << (settings.feedback_passes ? "probe feedback" : "path tracing")
                << "; exact punctual at the probe\n"
                << "sky=" << formatFloat(scene.sky.x) << "," << formatFloat(scene.sky.y) << ","
                << formatFloat(scene.sky.z) << "\n";
  Fnv1a settings_hash;
  const std::string st = settings_text.str();
  settings_hash.add(st.data(), st.size());
  file->metadata = "tool=probebake " PROBEBAKE_VERSION "\n"
                   "scene=" + std::filesystem::path(settings.scene_path).filename().string() +
                   "\n" "scene_hash=" + sceneHash(scene) + "\n" + st +
                   "settings_hash=" + settings_hash.hex() + "\n";
  if (view) {
    reporter.stage("view: rendering the scene with interpolated probe lighting");
    *view = sceneView(scene, *tracer, *file, 480, 360,
                      {{"probebake:tool", "probebake " PROBEBAKE_VERSION},
                       {"probebake:settings", file->metadata}},
                      settings.view_scene_camera);
  }
  result->probes = positions.size();
  result->counts = scene.counts;
  result->materials = scene.materials.size() - 1;  // without the glTF default material
  result->lights = scene.lights.size();
  result->placement = placement;
  result->total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return Status::ok();
}

namespace {

using Staged = std::vector<std::pair<std::string, std::string>>;  // temporary, target

// Writes every output of a bake as a temporary file beside its target (flushed, and read back
// for EXRs); the caller renames them all, or removes them all on the first error.
Status stageOutputs(const PipelineSettings& settings, const ProbeFile& file,
                    const std::vector<uint8_t>& bytes, Image view, const PipelineResult& result,
                    const Reporter& reporter, Staged* staged) {
  auto stage = [&](const std::string& target,
                   const std::function<Status(const std::string& temporary)>& write) {
    const std::string tmp = temporaryPathFor(target);
    const Status s = write(tmp);
    if (s.isOk()) staged->emplace_back(tmp, target);
    return s;
  };
  PB_RETURN_IF_ERROR(stage(settings.output_path, [&](const std::string& tmp) {
    return writeTemporary(tmp, settings.output_path, bytes);
  }));
  if (!settings.debug_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(settings.debug_dir, ec);
    if (ec) return {ErrorCode::kIo, settings.debug_dir + ": cannot create folder: " + ec.message()};
    const std::vector<std::pair<std::string, std::string>> header = {
        {"probebake:tool", "probebake " PROBEBAKE_VERSION}, {"probebake:settings", file.metadata}};
    std::vector<std::pair<std::string, Image>> images;
    images.emplace_back("sphere_atlas.exr", sphereAtlas(file, 32, header));
    images.emplace_back("view.exr", std::move(view));
    for (uint32_t id : settings.debug_probes) {
      if (id >= file.positions.size())
        return {ErrorCode::kUsage, "--debug-probe " + std::to_string(id) + ": there are " +
                                       std::to_string(file.positions.size()) + " probes"};
      images.emplace_back("probe_" + std::to_string(id) + ".exr",
                          probeIrradianceMap(file, id, 128, header));
    }
    if (!settings.reference_path.empty()) {
      std::vector<uint8_t> ref_bytes;
      PB_RETURN_IF_ERROR(readFile(settings.reference_path, &ref_bytes));
      const DecodeResult ref = decodeProbeFile(ref_bytes.data(), ref_bytes.size());
      if (!ref.ok) return {ErrorCode::kBadInput, settings.reference_path + ": " + ref.error};
      if (ref.file.positions != file.positions)
        return {ErrorCode::kBadInput,
                settings.reference_path + ": its probes are not at this bake's positions"};
      images.emplace_back("error_atlas.exr", errorAtlas(file, ref.file, 32, header));
    }
    if (!file.positions.empty()) {
      // Slices through the middle of the probe volume, one per axis, with the placement
      // records within half a local spacing of each plane.
      std::vector<SliceMark> marks;
      float fallback = 0;
      for (int k = 0; k < 3; ++k) {
        float lo = file.positions[0][size_t(k)], hi = lo;
        for (const auto& p : file.positions) lo = std::min(lo, p[size_t(k)]), hi = std::max(hi, p[size_t(k)]);
        fallback = std::max(fallback, (hi - lo) / 16.0f);
      }
      for (const auto& r : result.placed.probes) {
        const float kind = r.source == ProbeSource::kMarker     ? 7.0f
                           : r.source == ProbeSource::kRefined  ? 6.0f
                           : r.status == ProbeStatus::kValid    ? 1.0f
                           : r.status == ProbeStatus::kRelocated ? 2.0f
                           : r.status == ProbeStatus::kInside   ? 3.0f
                           : r.status == ProbeStatus::kBelowGround ? 8.0f
                           : r.status == ProbeStatus::kMerged   ? 4.0f
                                                                : 5.0f;
        const glm::vec3& at = r.kept() ? r.position : r.candidate;
        marks.push_back({{at.x, at.y, at.z}, r.spacing > 0 ? 0.5f * r.spacing : fallback, kind});
      }
      for (int axis = 0; axis < 3; ++axis) {
        float lo = file.positions[0][size_t(axis)], hi = lo;
        for (const auto& p : file.positions)
          lo = std::min(lo, p[size_t(axis)]), hi = std::max(hi, p[size_t(axis)]);
        images.emplace_back(std::string("slice_") + "xyz"[axis] + ".exr",
                            probeSlice(file, axis, 0.5f * (lo + hi), 256, header, marks));
      }
    }
    for (const auto& [name, img] : images) {
      const std::string target = (std::filesystem::path(settings.debug_dir) / name).string();
      PB_RETURN_IF_ERROR(stage(target, [&](const std::string& tmp) {
        return writeExrTemporary(img, tmp, target);
      }));
      if (settings.png) {
        const std::string png = target.substr(0, target.size() - 4) + ".png";
        PB_RETURN_IF_ERROR(stage(png, [&](const std::string& tmp) {
          return writePngPreviewTemporary(img, tmp, png);
        }));
      }
    }
    // Where every candidate went and why, for the artist (and the slices' marks).
    const std::string placement = (std::filesystem::path(settings.debug_dir) / "placement.json").string();
    const std::string text = placementJson(result.placed);
    PB_RETURN_IF_ERROR(stage(placement, [&](const std::string& tmp) {
      return writeTemporary(tmp, placement, std::vector<uint8_t>(text.begin(), text.end()));
    }));
  }
  if (!settings.report_path.empty()) {
    const std::string text = reportJson(settings, result, file, reporter.warnings());
    PB_RETURN_IF_ERROR(stage(settings.report_path, [&](const std::string& tmp) {
      return writeTemporary(tmp, settings.report_path,
                            std::vector<uint8_t>(text.begin(), text.end()));
    }));
  }
  return Status::ok();
}

}  // namespace

Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result) {
  ProbeFile file;
  Image view;
  PB_RETURN_IF_ERROR(bakeToProbeFile(settings, reporter, &file, result,
                                     settings.debug_dir.empty() ? nullptr : &view));
  std::string error;
  const std::vector<uint8_t> bytes = encodeProbeFile(file, &error);
  if (bytes.empty()) return {ErrorCode::kInternal, "encoding probes.bin failed: " + error};

  // Stage every output as a temporary, then rename them all: no partial output.
  Staged staged;
  auto discard = [&] {
    for (const auto& s : staged) std::remove(s.first.c_str());
  };
  const Status staging = stageOutputs(settings, file, bytes, std::move(view), *result, reporter,
                                      &staged);
  if (!staging.isOk()) {
    discard();
    return staging;
  }
  for (const auto& [tmp, target] : staged) {
    const Status s = commitFile(tmp, target);
    if (!s.isOk()) {
      discard();
      return s;
    }
    result->written.push_back(target);
  }
  return Status::ok();
}

}  // namespace probebake
