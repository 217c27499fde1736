#include "priority.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "probebake/interpolation.h"
#include "sampling.h"
#include "tetrahedralize.h"
#include "validity.h"

namespace probebake {
namespace {

constexpr uint64_t kCheckpointSeed = 0xC0FFEE5EEDull;  // apart from the probes' streams

double peak(const ShRgb& sh) {
  double p = 0;
  for (const auto& n : kAxisNormals) {
    const auto e = irradianceFromRadianceSh(sh, n[0], n[1], n[2]);
    for (float v : e) p = std::max(p, double(v));
  }
  return p;
}

Status makeFile(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                ProbeFile* file) {
  *file = ProbeFile{};
  for (const auto& p : positions) file->positions.push_back({p.x, p.y, p.z});
  file->radiance_sh = sh;
  CellReport report;
  return buildCells(positions, &file->cells, &report);
}

Status bakeAt(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
              const std::vector<glm::vec3>& at, uint64_t salt, Reporter& reporter,
              std::vector<ProbeBake>* out, uint64_t* rays) {
  BakeSettings s = bake;
  s.seed = bake.seed ^ (kCheckpointSeed + salt);
  Reporter quiet(Reporter::Mode::kQuiet);
  (void)reporter;
  uint64_t r = 0;
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, s, quiet, out, &r));
  *rays += r;
  return Status::ok();
}

}  // namespace

std::vector<glm::vec3> checkpointPositions(const Scene& scene, const RayTracer& tracer, size_t n,
                                           uint64_t seed) {
  std::vector<glm::vec3> out;
  if (scene.bounds.empty) return out;
  Rng rng = probeStream(seed ^ kCheckpointSeed, 0);
  const glm::vec3 lo = scene.bounds.min, ext = scene.bounds.extent();
  for (size_t tries = 0; out.size() < n && tries < 20 * n; ++tries) {
    const glm::vec3 p = lo + ext * glm::vec3(rng.next(), rng.next(), rng.next());
    if (backfaceShare(scene, tracer, p, 64) < 0.25f) out.push_back(p);
  }
  return out;
}

double irradianceError(const ShRgb& got, const ShRgb& want, double floor) {
  double worst = 0, scale = floor;
  for (const auto& n : kAxisNormals) {
    const auto a = irradianceFromRadianceSh(got, n[0], n[1], n[2]);
    const auto b = irradianceFromRadianceSh(want, n[0], n[1], n[2]);
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(a[size_t(c)]) - double(b[size_t(c)])));
      scale = std::max(scale, double(b[size_t(c)]));
    }
  }
  return scale > 0 ? worst / scale : 0.0;
}

double errorFloor(const std::vector<ShRgb>& sh) {
  std::vector<double> peaks;
  for (const auto& s : sh) peaks.push_back(peak(s));
  if (peaks.empty()) return 0;
  std::nth_element(peaks.begin(), peaks.begin() + long(peaks.size() / 2), peaks.end());
  return 0.05 * peaks[peaks.size() / 2];
}

ErrorSummary summarize(std::vector<double> e) {
  ErrorSummary s;
  s.count = e.size();
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  for (double v : e) s.mean += v, s.rms += v * v;
  s.mean /= double(e.size());
  s.rms = std::sqrt(s.rms / double(e.size()));
  s.p95 = e[std::min(e.size() - 1, size_t(0.95 * double(e.size())))];
  s.max = e.back();
  return s;
}

Status interpolationErrors(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                           const std::vector<glm::vec3>& at, const std::vector<ShRgb>& want,
                           double floor, std::vector<double>* errors) {
  ProbeFile file;
  PB_RETURN_IF_ERROR(makeFile(positions, sh, &file));
  ProbeInterpolator interp(file);
  interp.setVisibility(false);
  errors->assign(at.size(), 0.0);
  int32_t hint = -1;
  for (size_t i = 0; i < at.size(); ++i) {
    const CellWeights w = interp.locate({at[i].x, at[i].y, at[i].z}, hint);
    hint = w.cell;
    (*errors)[i] = irradianceError(interp.interpolate(w), want[i], floor);
  }
  return Status::ok();
}

Status prioritize(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                  const PrioritySettings& settings, Reporter& reporter,
                  std::vector<PriorityProbe>* probes, PriorityResult* result) {
  *result = PriorityResult{};
  auto positionsOf = [&] {
    std::vector<glm::vec3> p;
    for (const auto& q : *probes) p.push_back(q.position);
    return p;
  };
  auto shOf = [&] {
    std::vector<ShRgb> s;
    for (const auto& q : *probes) s.push_back(q.bake.radiance_sh);
    return s;
  };
  const double floor = errorFloor(shOf());

  // Prune: leave-one-out through the tetrahedral interpolation of each probe's star (the
  // probes it shares a cell with). Probes pruned in one round share no cell, so each decision
  // holds for the set that results; rounds repeat until none is pruned.
  for (uint32_t round = 0; settings.prune_error > 0 && round < settings.max_rounds; ++round) {
    ProbeFile file;
    PB_RETURN_IF_ERROR(makeFile(positionsOf(), shOf(), &file));
    if (file.cells.dimension < 3 || probes->size() <= 8) break;
    const size_t n = probes->size();
    std::vector<std::vector<uint32_t>> star(n);
    for (const auto& c : file.cells.vertices)
      for (uint32_t a : c)
        for (uint32_t b : c)
          if (a != b) star[a].push_back(b);
    std::vector<std::pair<double, uint32_t>> loo;
    for (uint32_t i = 0; i < n; ++i) {
      auto& s = star[i];
      std::sort(s.begin(), s.end());
      s.erase(std::unique(s.begin(), s.end()), s.end());
      if (s.size() < 4) continue;
      std::vector<glm::vec3> p;
      std::vector<ShRgb> sh;
      for (uint32_t j : s) p.push_back((*probes)[j].position), sh.push_back((*probes)[j].bake.radiance_sh);
      ProbeFile local;
      if (!makeFile(p, sh, &local).isOk()) continue;
      ProbeInterpolator li(local);
      li.setVisibility(false);
      const auto& q = (*probes)[i].position;
      const CellWeights w = li.locate({q.x, q.y, q.z});
      // Outside its neighbours' hull (a corner of the set) the prediction is an extrapolation:
      // such probes bound the volume and are never pruned.
      if (!w.inside) continue;
      const double e = irradianceError(li.interpolate(w), (*probes)[i].bake.radiance_sh, floor);
      if (e < settings.prune_error) loo.push_back({e, i});
    }
    std::sort(loo.begin(), loo.end());
    std::vector<char> blocked(n, 0), drop(n, 0);
    size_t dropped = 0;
    for (const auto& [err, i] : loo) {
      if (blocked[i]) continue;
      drop[i] = 1;
      ++dropped;
      for (uint32_t j : star[i]) blocked[j] = 1;
    }
    if (dropped == 0) break;
    std::vector<PriorityProbe> kept;
    for (size_t i = 0; i < n; ++i)
      if (drop[i]) result->pruned.push_back((*probes)[i].record);
      else kept.push_back(std::move((*probes)[i]));
    *probes = std::move(kept);
    result->prune_rounds = round + 1;
    reporter.stage("priority: prune round " + std::to_string(round + 1) + ": " +
                   std::to_string(dropped) + " probes predicted by their neighbours, " +
                   std::to_string(probes->size()) + " left");
  }

  // Refine: add probes at training checkpoints the interpolation misses by more than
  // refine_error, worst first, at most one per cell of the current set per round.
  if (settings.refine_error > 0) {
    const size_t want_points = settings.training_points ? settings.training_points : 2 * probes->size();
    const auto at = checkpointPositions(scene, tracer, want_points, bake.seed + 1);
    std::vector<ProbeBake> ref;
    PB_RETURN_IF_ERROR(bakeAt(scene, tracer, bake, at, 1, reporter, &ref, &result->rays));
    std::vector<ShRgb> want;
    for (const auto& r : ref) want.push_back(r.radiance_sh);
    std::vector<char> used(at.size(), 0);
    for (uint32_t round = 0; round < settings.max_rounds; ++round) {
      std::vector<double> e;
      PB_RETURN_IF_ERROR(interpolationErrors(positionsOf(), shOf(), at, want, floor, &e));
      ProbeFile file;
      PB_RETURN_IF_ERROR(makeFile(positionsOf(), shOf(), &file));
      const ProbeInterpolator interp(file);
      std::vector<std::pair<double, size_t>> miss;
      for (size_t i = 0; i < at.size(); ++i)
        if (!used[i] && e[i] > settings.refine_error) miss.push_back({-e[i], i});
      std::sort(miss.begin(), miss.end());
      std::vector<char> cell_taken(file.cells.vertices.size() + 1, 0);
      size_t added = 0;
      for (const auto& [neg, i] : miss) {
        if (probes->size() >= settings.max_probes) break;
        const CellWeights w = interp.locate({at[i].x, at[i].y, at[i].z});
        const size_t slot = w.cell < 0 ? cell_taken.size() - 1 : size_t(w.cell);
        if (slot < cell_taken.size() && cell_taken[slot]) continue;
        if (slot < cell_taken.size()) cell_taken[slot] = 1;
        used[i] = 1;
        probes->push_back({at[i], ref[i], -1});
        ++added;
      }
      if (added == 0) break;
      result->added += added;
      result->refine_rounds = round + 1;
      reporter.stage("priority: refine round " + std::to_string(round + 1) + ": " +
                     std::to_string(added) + " probes added where checkpoints missed by > " +
                     std::to_string(settings.refine_error).substr(0, 5) + ", " +
                     std::to_string(probes->size()) + " probes");
    }
  }
  return Status::ok();
}

}  // namespace probebake
