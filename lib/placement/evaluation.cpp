// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/evaluation.h"

#include <algorithm>
#include <cmath>

#include "cells/tetrahedralize.h"
#include "core/sampling.h"
#include "placement/validity.h"
#include "probebake/interpolation.h"
#include "probebake/irradiance_difference.h"

namespace probebake {
namespace {

constexpr uint64_t kCheckpointSeed = 0xC0FFEE5EEDull;  // apart from the probes' streams
constexpr uint64_t kHeldOutBakeSeed = 0xE7A1u;         // apart from the training checkpoints

}  // namespace

std::vector<glm::vec3> checkpointPositions(const Scene& scene, const RayTracer& tracer, size_t n,
                                           uint64_t seed) {
  std::vector<glm::vec3> out;
  const Bounds space = scene.space();
  if (space.empty) return out;
  Rng rng = probeStream(seed ^ kCheckpointSeed, 0);
  const glm::vec3 lo = space.min, ext = space.extent();
  for (size_t tries = 0; out.size() < n && tries < 20 * n; ++tries) {
    const glm::vec3 p = lo + ext * glm::vec3(rng.next(), rng.next(), rng.next());
    if (backfaceShare(scene, tracer, p, 64) < 0.25f) out.push_back(p);
  }
  return out;
}

ErrorSummary summarize(std::vector<double> e) {
  ErrorSummary s;
  s.count = e.size();
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  for (double v : e) s.mean += v, s.rms += v * v;
  s.mean /= double(e.size());
  s.rms = std::sqrt(s.rms / double(e.size()));
  s.median = e[e.size() / 2];
  s.p95 = e[std::min(e.size() - 1, size_t(0.95 * double(e.size())))];
  s.max = e.back();
  return s;
}

Status interpolatableFile(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                          const Visibility* visibility, ProbeFile* file, const Cells* cells) {
  *file = ProbeFile{};
  for (const auto& p : positions) file->positions.push_back({p.x, p.y, p.z});
  file->radiance_sh = sh;
  if (visibility) file->visibility = *visibility;
  if (cells) {
    file->cells = *cells;
    return Status::ok();
  }
  CellReport report;
  return buildCells(positions, &file->cells, &report);
}

std::vector<double> interpolationErrors(const ProbeFile& file, const std::vector<glm::vec3>& at,
                                        const std::vector<ShRgb>& want, double floor) {
  ProbeInterpolator interp(file);
  interp.setVisibility(file.visibility.resolution > 0);
  std::vector<double> errors(at.size(), 0.0);
  int32_t hint = -1;
  for (size_t i = 0; i < at.size(); ++i) {
    const CellWeights w = interp.locate({at[i].x, at[i].y, at[i].z}, hint);
    hint = w.cell;
    errors[i] = irradianceDifference(interp.interpolate(w), want[i], floor);
  }
  return errors;
}

Status interpolationErrors(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                           const std::vector<glm::vec3>& at, const std::vector<ShRgb>& want,
                           double floor, std::vector<double>* errors,
                           const Visibility* visibility) {
  ProbeFile file;
  PB_RETURN_IF_ERROR(interpolatableFile(positions, sh, visibility, &file));
  *errors = interpolationErrors(file, at, want, floor);
  return Status::ok();
}

Status bakeHeldOut(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                   size_t points, HeldOut* out) {
  *out = HeldOut{};
  if (points == 0) return Status::ok();
  out->at = checkpointPositions(scene, tracer, points, bake.seed + 2);
  BakeSettings held_out_bake = bake;
  held_out_bake.seed ^= kHeldOutBakeSeed;
  std::vector<ProbeBake> baked;
  Reporter quiet(Reporter::Mode::kQuiet);
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, out->at, held_out_bake, quiet, &baked, nullptr));
  for (const auto& b : baked) out->want.push_back(b.radiance_sh);
  out->floor = irradianceDifferenceFloor(out->want);
  return Status::ok();
}

ErrorSummary evaluateHeldOut(const HeldOut& held_out, const ProbeFile& file) {
  return summarize(interpolationErrors(file, held_out.at, held_out.want, held_out.floor));
}

Status evaluateHeldOut(const HeldOut& held_out, const std::vector<glm::vec3>& positions,
                       const std::vector<ShRgb>& sh, const Visibility* visibility,
                       ErrorSummary* out) {
  std::vector<double> errors;
  PB_RETURN_IF_ERROR(interpolationErrors(positions, sh, held_out.at, held_out.want,
                                         held_out.floor, &errors, visibility));
  *out = summarize(errors);
  return Status::ok();
}

}  // namespace probebake
