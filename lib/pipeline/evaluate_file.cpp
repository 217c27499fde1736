// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/evaluate_file.h"

#include <cmath>
#include <memory>
#include <vector>

#include "core/atomic_file.h"
#include "core/parallel.h"
#include "import/positions_file.h"
#include "output/provenance.h"
#include "pipeline/stages.h"
#include "probebake/probe_file.h"

namespace probebake {

Status runEvaluation(const EvaluateRequest& request, Reporter& reporter, EndToEndResult* result,
                     Image* slice) {
  const ThreadLimit limit(request.scene.threads);
  std::vector<uint8_t> bytes;
  PB_RETURN_IF_ERROR(readFile(request.probes_path, &bytes, kProbeFileHeadSize, probeFileHeadError));
  DecodeResult decoded = decodeProbeFile(bytes.data(), bytes.size());
  if (!decoded.ok) return {ErrorCode::kBadInput, request.probes_path + ": " + decoded.error};
  if (request.reader != Reader::kProbebake) decoded.file = readerView(decoded.file, request.reader);
  if (decoded.file.cells.vertices.empty())
    return {ErrorCode::kBadInput, request.probes_path + ": the file has no cells to interpolate in"};
  if (request.reader == Reader::kGodot && decoded.file.cells.dimension != 3)
    return {ErrorCode::kBadInput, request.probes_path + ": Godot reads tetrahedra, and the file's cells are " +
                                      std::to_string(decoded.file.cells.dimension) + "-dimensional (as export --to godot refuses it)"};
  std::vector<glm::vec3> points;
  if (!request.points_path.empty()) {
    PB_RETURN_IF_ERROR(readPositionsFile(request.points_path, &points));
    // As many as --count allows: each is a full bake of its own (1M took 2.9 GB).
    if (points.size() > kMaxEvaluationPoints)
      return {ErrorCode::kBadInput, request.points_path + ": " + std::to_string(points.size()) +
                                        " points; evaluate measures at most " +
                                        std::to_string(kMaxEvaluationPoints)};
  }
  // The lights as the file was baked (META light_bake): a light baked `indirect` has its
  // direct light left out of the truth too, one baked `none` all of its light.
  PipelineSettings scene_settings = request.scene;
  const std::string light_bake = metadataValue(decoded.file.metadata, "light_bake");
  if (!parseLightBakeMeta(light_bake, &scene_settings.import.light_bake_record))
    return {ErrorCode::kBadInput, request.probes_path + ": META light_bake '" + light_bake.substr(0, 200) +
                                      "' is not a list of all, indirect and none"};
  Scene scene;
  PB_RETURN_IF_ERROR(importScene(scene_settings, reporter, &scene));
  std::unique_ptr<RayTracer> tracer;
  PB_RETURN_IF_ERROR(RayTracer::build(scene, &tracer));
  size_t first_standing = SIZE_MAX;  // given points and probe positions: free air
  // A file measured in a scene other than its own is measured, but said so (W401).
  const std::string baked_from = metadataValue(decoded.file.metadata, "scene_hash");
  if (!baked_from.empty() && baked_from != sceneHash(scene))
    reporter.warning("W401", request.probes_path + " was baked from another scene than " +
                                 request.scene.scene_path + " (its scene_hash differs)");
  if (request.at_probes)
    for (const auto& p : decoded.file.positions) points.emplace_back(p[0], p[1], p[2]);
  else if (request.points_path.empty())
    points = heldOutBands(scene, *tracer, request.end_to_end.points, request.end_to_end.standing,
                          request.end_to_end.seed, &first_standing);
  if (points.empty())
    return {ErrorCode::kBadInput, request.scene.scene_path + ": no free-air point to evaluate at"};
  reporter.stage("evaluate: " + std::to_string(points.size()) + " points, " +
                 std::to_string(request.end_to_end.samples) + " paths each");
  EndToEndSettings e2e = request.end_to_end;
  e2e.reader = request.reader;
  PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, *tracer, decoded.file, points, request.scene.bake, e2e, result));
  summarizeBands(first_standing, result);
  if (request.slice_columns > 0 && slice) {
    const float y = std::isnan(request.slice_y)
                        ? 0.5f * (scene.bounds.min.y + scene.bounds.max.y) : request.slice_y;
    const SliceGrid grid = endToEndSliceGrid(scene, *tracer, y, request.slice_columns);
    reporter.stage("evaluate: slice of " + std::to_string(grid.points.size()) + " points at y = " +
                   formatFloat(y));
    EndToEndResult at_slice;
    if (!grid.points.empty())
      PB_RETURN_IF_ERROR(evaluateEndToEnd(scene, *tracer, decoded.file, grid.points,
                                          request.scene.bake, e2e, &at_slice));
    *slice = endToEndSliceImage(grid, at_slice,
                                {{"probebake:tool", "probebake " PROBEBAKE_VERSION},
                                 {"probebake:probes", request.probes_path}});
  }
  return Status::ok();
}

}  // namespace probebake
