// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/priority.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "bake/visibility.h"
#include "cells/tetrahedralize.h"
#include "core/sampling.h"
#include "placement/evaluation.h"
#include "placement/validity.h"
#include "probebake/interpolation.h"
#include "probebake/irradiance_difference.h"

namespace probebake {
namespace {

// The training checkpoints' bake: a stream apart from the probes' and the held-out ones.
constexpr uint64_t kTrainingBakeSeed = 0xC0FFEE5EEEull;

// Each probe's star: the probes it shares a cell with, sorted, without repeats.
std::vector<std::vector<uint32_t>> stars(const Cells& cells, size_t n) {
  std::vector<std::vector<uint32_t>> star(n);
  for (const auto& c : cells.vertices)
    for (uint32_t a : c)
      for (uint32_t b : c)
        if (a != b) star[a].push_back(b);
  for (auto& st : star) {
    std::sort(st.begin(), st.end());
    st.erase(std::unique(st.begin(), st.end()), st.end());
  }
  return star;
}

Status bakeAt(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
              const std::vector<glm::vec3>& at, std::vector<ProbeBake>* out, uint64_t* rays) {
  BakeSettings s = bake;
  s.seed = bake.seed ^ kTrainingBakeSeed;
  Reporter quiet(Reporter::Mode::kQuiet);
  uint64_t r = 0;
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, at, s, quiet, out, &r));
  *rays += r;
  return Status::ok();
}

// Leave-one-out prediction of probe i from its star (the probes it shares a cell with).
// Removing a vertex from a Delaunay tetrahedralization re-fills its cavity with the Delaunay
// tetrahedralization of its link, so the cell that holds p_i once i is gone is the
// tetrahedron of star points that contains p_i and has no star point inside its
// circumsphere. Stars are small (~15-30 probes): found by enumeration, in double, with no
// TetGen call. Weights are barycentric x visibility, as the run time weighs them. False when
// no star tetrahedron contains p_i (i is on the set's hull).
bool predictFromStar(const std::vector<glm::vec3>& pos, const std::vector<uint32_t>& star, uint32_t i,
                     const ProbeInterpolator& full, const std::vector<ShRgb>& sh, ShRgb* out) {
  using glm::dvec3;
  const dvec3 p(pos[i]);
  const size_t n = star.size();
  std::vector<dvec3> q(n);
  double extent = 0;
  for (size_t k = 0; k < n; ++k) q[k] = dvec3(pos[star[k]]), extent = std::max(extent, glm::length(q[k] - p));
  const double min_volume = 1e-9 * extent * extent * extent;
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b)
      for (size_t c = b + 1; c < n; ++c)
        for (size_t d = c + 1; d < n; ++d) {
          const dvec3 e1 = q[b] - q[a], e2 = q[c] - q[a], e3 = q[d] - q[a];
          const double vol = glm::dot(e1, glm::cross(e2, e3));
          if (std::abs(vol) < min_volume) continue;
          const dvec3 r = p - q[a];
          const double w1 = glm::dot(r, glm::cross(e2, e3)) / vol;
          const double w2 = glm::dot(e1, glm::cross(r, e3)) / vol;
          const double w3 = glm::dot(e1, glm::cross(e2, r)) / vol;
          const double w0 = 1 - w1 - w2 - w3;
          const double tol = -1e-9;
          if (w0 < tol || w1 < tol || w2 < tol || w3 < tol) continue;
          // Circumcentre: |x - a|^2 = |x - b|^2 = ... as a 3 x 3 linear system.
          const dvec3 rhs(0.5 * glm::dot(e1, e1), 0.5 * glm::dot(e2, e2), 0.5 * glm::dot(e3, e3));
          const dvec3 centre = q[a] + (rhs.x * glm::cross(e2, e3) + rhs.y * glm::cross(e3, e1) +
                                       rhs.z * glm::cross(e1, e2)) / vol;
          const double r2 = glm::dot(centre - q[a], centre - q[a]) * (1 - 1e-7);
          bool empty = true;
          for (size_t k = 0; k < n && empty; ++k)
            if (k != a && k != b && k != c && k != d && glm::dot(q[k] - centre, q[k] - centre) < r2)
              empty = false;
          if (!empty) continue;
          const uint32_t ids[4] = {star[a], star[b], star[c], star[d]};
          double w[4] = {w0, w1, w2, w3}, sum = 0;
          double v[4];
          for (int k = 0; k < 4; ++k) sum += v[k] = w[k] * full.visibilityOf(ids[k], {pos[i].x, pos[i].y, pos[i].z});
          if (sum > 1e-12)
            for (int k = 0; k < 4; ++k) w[k] = v[k] / sum;
          out->fill(0.0f);
          for (int k = 0; k < 4; ++k)
            for (size_t f = 0; f < out->size(); ++f) (*out)[f] += float(w[k]) * sh[ids[k]][f];
          return true;
        }
  return false;
}

}  // namespace

Status leaveOneOut(const std::vector<glm::vec3>& positions, const std::vector<ShRgb>& sh,
                   const Cells& cells, const Visibility* visibility,
                   std::vector<ShRgb>* predicted, std::vector<char>* has) {
  const size_t n = positions.size();
  predicted->assign(n, ShRgb{});
  has->assign(n, 0);
  if (cells.dimension < 3) return Status::ok();
  const auto star = stars(cells, n);
  ProbeFile full_file;
  for (const auto& p : positions) full_file.positions.push_back({p.x, p.y, p.z});
  full_file.radiance_sh = sh;
  full_file.cells = cells;
  if (visibility) full_file.visibility = *visibility;
  ProbeInterpolator full(full_file);
  full.setVisibility(visibility != nullptr);
  for (uint32_t i = 0; i < n; ++i)
    if (star[i].size() >= 4) (*has)[i] = predictFromStar(positions, star[i], i, full, sh, &(*predicted)[i]);
  return Status::ok();
}

Status prioritize(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                  const PrioritySettings& settings, uint32_t visibility_resolution,
                  Reporter& reporter, ProbeSet* probes, PriorityResult* result,
                  DepthMomentCache* moment_cache) {
  *result = PriorityResult{};
  const double floor = irradianceDifferenceFloor(probes->radianceSh());
  const bool vis = visibility_resolution > 0;
  auto momentsOf = [&] {
    if (!vis) return Visibility{};
    if (moment_cache) return moment_cache->of(probes->positions);
    return computeDepthMoments(tracer, probes->positions, visibility_resolution,
                               visibilityDistance(scene));
  };

  // Prune: leave-one-out through the tetrahedral interpolation of each probe's star (the
  // probes it shares a cell with). Probes pruned in one round share no cell, so each decision
  // holds for the set that results; rounds repeat until none is pruned.
  for (uint32_t round = 0; settings.prune_error > 0 && round < settings.max_rounds; ++round) {
    ProbeFile file;
    PB_RETURN_IF_ERROR(interpolatableFile(probes->positions, probes->radianceSh(), nullptr, &file));
    if (file.cells.dimension < 3 || probes->size() <= 8) break;
    const Visibility moments = momentsOf();
    const size_t n = probes->size();
    const auto star = stars(file.cells, n);
    std::vector<std::pair<double, uint32_t>> loo;
    const std::vector<ShRgb> sh = probes->radianceSh();
    std::vector<ShRgb> predicted;
    std::vector<char> has;
    PB_RETURN_IF_ERROR(leaveOneOut(probes->positions, sh, file.cells, vis ? &moments : nullptr,
                                   &predicted, &has));
    for (uint32_t i = 0; i < n; ++i) {
      // Outside its neighbours' hull (a corner of the set) there is no prediction: such
      // probes bound the volume and are never pruned.
      if (!has[i]) continue;
      const double e = irradianceDifference(predicted[i], sh[i], floor);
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
    std::vector<char> keep(n, 1);
    for (size_t i = 0; i < n; ++i)
      if (drop[i]) result->pruned.push_back(probes->records[i]), keep[i] = 0;
    probes->keepOnly(keep);
    result->prune_rounds = round + 1;
    reporter.stage("priority: prune round " + std::to_string(round + 1) + ": " +
                   std::to_string(dropped) + " probes predicted by their neighbours, " +
                   std::to_string(probes->size()) + " left");
  }

  // Refine: add probes at training checkpoints the interpolation misses by more than
  // refine_error, worst first, at most one per cell of the current set per round.
  if (settings.refine_error > 0) {
    const size_t want_points =
        settings.training_points ? settings.training_points : std::max<size_t>(1000, 4 * probes->size());
    const auto at = checkpointPositions(scene, tracer, want_points, bake.seed + 1);
    std::vector<ProbeBake> ref;
    PB_RETURN_IF_ERROR(bakeAt(scene, tracer, bake, at, &ref, &result->rays));
    std::vector<ShRgb> want;
    for (const auto& r : ref) want.push_back(r.radiance_sh);
    std::vector<char> used(at.size(), 0);
    // Only checkpoints inside the set's box (on a grid, its outer layer) become probes: one
    // outside it bumps the hull out, and the cells between such probes low over a ground ran
    // flat through a block (bundled open sky, --refine-error 0.05: a Cycles point 5 cm over
    // the ground beside a block read 37% off through a sliver spanning 3.4 m; 1.3% before).
    const Bounds box = Bounds::of(probes->positions);
    for (size_t i = 0; i < at.size(); ++i)
      if (!box.contains(at[i])) used[i] = 1;
    for (uint32_t round = 0; round < settings.max_rounds; ++round) {
      const Visibility moments = momentsOf();
      ProbeFile file;
      PB_RETURN_IF_ERROR(
          interpolatableFile(probes->positions, probes->radianceSh(), vis ? &moments : nullptr, &file));
      const std::vector<double> e = interpolationErrors(file, at, want, floor);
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
        probes->append(at[i], ref[i], -1);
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
