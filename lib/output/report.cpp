// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/report.h"
#include "core/json_text.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "output/evaluation_report.h"

namespace probebake {
namespace {

// The elements of a long array, as text: each one's JSON made and dumped alone, so the report
// of millions of probes never holds a JSON value per probe (12.2M probes: the tree alone ran a
// 24 GB machine out of memory). The array is dumped empty at `key` and filled here.
template <class Element>
void spliceArray(std::string* text, const std::string& key, size_t count, const Element& element) {
  const std::string empty = "\"" + key + "\": []";
  const size_t at = text->find(empty);
  if (at == std::string::npos || count == 0) return;
  std::string items = "\"" + key + "\": [";
  for (size_t i = 0; i < count; ++i) {
    items += i ? ",\n  " : "\n  ";
    items += jsonText(element(i));
  }
  items += "\n ]";
  text->replace(at, empty.size(), items);
}

}  // namespace

std::string reportJson(const PipelineSettings& settings, const PipelineResult& r,
                       const ProbeFile& file, const std::vector<Warning>& warnings) {
  nlohmann::ordered_json j;
  j["schema"] = "probebake.report/1";  // docs/schemas/report.schema.json
  j["tool"] = "probebake " PROBEBAKE_VERSION;
  j["scene"] = std::filesystem::path(settings.scene_path).filename().string();
  const auto& c = r.counts;
  j["scene_counts"] = {{"nodes", c.nodes},
                       {"triangles_kept", c.triangles_kept},
                       {"triangles_dropped_degenerate", c.triangles_degenerate},
                       {"triangles_dropped_non_finite", c.triangles_non_finite},
                       {"primitives_skipped", c.primitives_skipped},
                       {"materials", r.materials},
                       {"textures", c.textures},
                       {"textures_failed", c.textures_failed},
                       {"emissive_triangles", c.emissive_triangles},
                       {"markers", c.markers},
                       {"volumes", c.volumes},
                       {"lights", {{"point", c.point_lights},
                                   {"spot", c.spot_lights},
                                   {"directional", c.directional_lights},
                                   {"baked_indirect", c.lights_indirect},
                                   {"baked_none", c.lights_none}}}};
  auto& list = j["warnings"] = nlohmann::ordered_json::array();
  for (const auto& w : warnings) {
    nlohmann::ordered_json item;
    if (!w.file.empty()) item["file"] = w.file;
    if (!w.pointer.empty()) item["pointer"] = w.pointer;
    item["message"] = w.message;
    if (!w.code.empty()) item["code"] = w.code;
    list.push_back(item);
  }
  const char* dims[] = {"single probe", "segments", "triangles", "tetrahedra"};
  j["probes"] = {{"count", r.probes},
                 {"placement", r.placement},
                 {"candidates", r.candidates},
                 {"relocated", r.relocated},
                 {"dropped", r.dropped.size()},
                 {"dropped_inside_geometry", r.placed.count(ProbeStatus::kInside)},
                 {"dropped_below_ground", r.placed.count(ProbeStatus::kBelowGround)},
                 {"merged", r.placed.count(ProbeStatus::kMerged)},
                 {"pruned", r.placed.count(ProbeStatus::kPruned)},
                 {"visibility_maps", file.visibility.maps()},
                 {"punctual_lobes", file.lobes.size()},
                 {"sh_order", {{"0", r.sh_orders[0]}, {"1", r.sh_orders[1]}, {"2", r.sh_orders[2]},
                               {"4", r.sh_orders[3]}, {"6", r.sh_orders[4]}}},
                 {"bytes_per_probe",
                  {{"sh", r.probes ? (file.sh_half ? 54 : 108) : 0},
                   {"bands_4_6", r.probes ? double(r.sh_orders[3] * 108 + r.sh_orders[4] * 264) / double(r.probes) : 0.0},
                   {"visibility", r.probes ? double(file.visibility.chunkBytes(r.probes)) / double(r.probes) : 0.0},
                   {"punctual", r.probes ? double(punctualChunkBytes(file) + punctualSourceChunkBytes(file) + shadowMapChunkBytes(file)) / double(r.probes) : 0.0},
                   {"cells", r.probes ? double(file.cells.vertices.size() * 32) / double(r.probes) : 0.0}}},
                 {"dropped_positions", nlohmann::ordered_json::array()},  // spliced in below
                 {"cells", {{"dimension", r.cells.dimension},
                            {"kind", dims[std::min<uint32_t>(r.cells.dimension, 3)]},
                            {"count", file.cells.vertices.size()},
                            {"slivers", r.cells.slivers},
                            {"unused_probes", r.cells.unused_probes}}}};
  uint64_t samples = 0, fewest = UINT64_MAX, most = 0;
  double worst = 0, mean = 0;
  j["per_probe"] = nlohmann::ordered_json::array();  // spliced in below
  for (const auto& s : file.stats) {
    samples += s.samples;
    fewest = std::min<uint64_t>(fewest, s.samples);
    most = std::max<uint64_t>(most, s.samples);
    worst = std::max(worst, double(s.irradiance_error));
    mean += s.irradiance_error;
  }
  if (!file.stats.empty()) mean /= double(file.stats.size());
  j["bake"] = {{"paths", samples},
               {"paths_per_probe", {{"min", file.stats.empty() ? 0 : fewest}, {"max", most}}},
               {"irradiance_error", {{"mean", mean}, {"worst", worst}}},
               {"target_error", settings.bake.target_error},
               {"authored_noise_target",
                settings.bake.target_error > 0 ? settings.bake.authored_target_error : 0.0f},
               {"rays", r.rays},
               {"seconds", r.bake_seconds},
               {"total_seconds", r.total_seconds},
               {"memory_estimate_bytes", r.memory_estimate}};
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  uint64_t peak = 0;
  for (const StageRecord& st : r.stages.records) {
    stages.push_back({{"name", st.name}, {"seconds", st.seconds}, {"peak_bytes", st.peak_bytes}});
    peak = std::max(peak, st.peak_bytes);
  }
  j["bake"]["peak_bytes"] = peak;
  j["bake"]["stages"] = stages;
  if (r.cache_mode != RadianceCacheMode::kOff)
    j["bake"]["radiance_cache"] = {{"mode", nameOf(kRadianceCacheModes, r.cache_mode)},
                                   {"resolution", settings.cache.resolution},
                                   {"cell_size", r.cache.cell_size},
                                   {"cells", r.cache.cells},
                                   {"anchors", r.cache.anchors},
                                   {"passes", r.cache.passes},
                                   {"rays", r.cache.rays},
                                   {"seconds", r.cache_seconds},
                                   {"missing_bounces", r.cache.tail_estimate}};
  if (r.cache.check_probes > 0)
    j["bake"]["radiance_cache_check"] = {{"probes", r.cache.check_probes},
                                         {"paths", r.cache.check_paths},
                                         {"difference", r.cache.check_difference},
                                         {"standard_error", r.cache.check_error},
                                         {"kept", r.cache_mode != RadianceCacheMode::kOff}};
  auto summary = [](const ErrorSummary& e) {
    return nlohmann::ordered_json{{"checkpoints", e.count}, {"mean", e.mean}, {"rms", e.rms}, {"median", e.median},
                                  {"p95", e.p95}, {"max", e.max}};
  };
  auto rounds = nlohmann::ordered_json::array();
  for (const auto& t : r.target_rounds)
    rounds.push_back({{"probes", t.probes}, {"p95", t.p95}, {"rms", t.rms}, {"added", t.added}});
  j["end_to_end_target"] = {{"p95_target", settings.endToEndTarget()}, {"rounds", rounds}};
  if (settings.fit != FitMode::kOff) {
    const FitResult& f = r.fit;
    j["fit"] = {{"mode", nameOf(kFitModes, settings.fit)},
                {"applied", r.fitted},
                {"estimates", f.points},
                {"paths_per_estimate", settings.fit_settings.samples},
                {"probes_moved", r.fitted ? f.stats.moved : 0},
                {"kept_as_placed", f.kept},
                {"kept_non_negative", f.non_negative},
                {"misfit_ratio", f.stats.misfit_before > 0 ? f.stats.misfit_after / f.stats.misfit_before : 1.0},
                {"iterations", f.stats.iterations}};
    if (f.rms_before >= 0)
      j["fit"]["target_round"] = {{"rms_before", f.rms_before}, {"rms_after", f.rms_after},
                                  {"p95_before", f.p95_before}, {"p95_after", f.p95_after}};
  }
  j["priority"] = {{"prune_error", settings.priority.prune_error},
                   {"refine_error", settings.priority.refine_error},
                   {"pruned", r.pruned},
                   {"added", r.added}};
  if (settings.evaluate_points > 0)
    j["evaluation"] = {{"what", "relative irradiance difference of the interpolated probes (visibility-weighted "
                                "when the file has depth moments) at held-out checkpoints baked "
                                "directly"},
                       {"before_priority", summary(r.evaluation_before)},
                       {"final", summary(r.evaluation_after)},
                       {"end_to_end", endToEndJson(r.end_to_end, r.end_to_end_settings, false)}};
  j["metadata"] = file.metadata;
  std::string text = jsonText(j, 1);
  spliceArray(&text, "dropped_positions", r.dropped.size(), [&](size_t i) {
    const glm::vec3& d = r.dropped[i];
    return nlohmann::ordered_json::array({d.x, d.y, d.z});
  });
  spliceArray(&text, "per_probe", file.stats.size(), [&](size_t i) {
    const auto& s = file.stats[i];
    return nlohmann::ordered_json{{"id", i},
                                  {"position", file.positions[i]},
                                  {"flags", s.flags},
                                  {"relocated", (s.flags & kProbeRelocated) != 0},
                                  {"offset", s.offset},
                                  {"samples", s.samples},
                                  {"irradiance_error", s.irradiance_error},
                                  {"window", s.window}};
  });
  text.push_back('\n');
  return text;
}

std::string placementJson(const Placement& placed) {
  nlohmann::ordered_json j;
  j["mode"] = placementModeName(placed.mode);
  j["spacing"] = placed.spacing;
  auto& list = j["candidates"] = nlohmann::ordered_json::array();
  int64_t id = 0;
  for (const auto& p : placed.probes) {
    nlohmann::ordered_json c = {{"source", probeSourceName(p.source)},
                                {"status", probeStatusName(p.status)},
                                {"candidate", {p.candidate.x, p.candidate.y, p.candidate.z}},
                                {"position", {p.position.x, p.position.y, p.position.z}},
                                {"spacing", p.spacing},
                                {"backface_share", p.backface_share}};
    // Kept probes appear in probes.bin in record order (refined ones were appended last).
    if (p.kept()) c["probe_id"] = id++;
    list.push_back(c);
  }
  return jsonText(j, 1) + "\n";
}

}  // namespace probebake
