// SPDX-License-Identifier: AGPL-3.0-or-later
#include "evaluate/fit_to_samples.h"

#include <algorithm>
#include <cmath>

#include "bake/dering.h"
#include "core/parallel.h"
#include "evaluate/end_to_end.h"
#include "probebake/interpolation.h"

namespace probebake {
namespace {

constexpr uint64_t kFitSeed = 0xF17F17ull;                     // points apart from every round's
constexpr uint64_t kFitStreams = uint64_t(3) << 40;           // past the rounds' probe streams
constexpr double kKeptConfidence = 1e12;                      // a probe the fit must not move

// What the fit moves: the SH less its exact punctual part when the file stores lobes.
ShRgb estimatedPart(const ProbeBake& b, bool split) {
  ShRgb sh = b.radiance_sh;
  if (!split) return sh;
  const ShRgb exact = punctualSh(b);
  for (int k = 0; k < kShFloats; ++k) sh[size_t(k)] -= exact[size_t(k)];
  return sh;
}

// An estimate's brightness for its confidence: the mean over channels of |L00|.
double brightnessOf(const ShRgb& sh) {
  return (std::abs(double(sh[0])) + std::abs(double(sh[1])) + std::abs(double(sh[2]))) / 3.0;
}

std::vector<glm::vec3> fitPoints(const Scene& scene, const RayTracer& tracer, size_t probes,
                                 const FitSettings& settings) {
  const double want = std::min(double(settings.max_points), settings.points_per_probe * double(probes));
  const size_t total = size_t(want);
  size_t first_standing = 0;
  return heldOutBands(scene, tracer, total - total / 3, total / 3, kFitSeed, &first_standing);
}

}  // namespace

Status fitToSamples(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                    const ProbeFile& file, const FitSettings& settings,
                    const std::vector<uint8_t>* keep, std::vector<ProbeBake>* baked, FitResult* result) {
  *result = FitResult{};
  const size_t n = baked->size();
  if (n != file.positions.size() || file.cells.vertices.empty())
    return {ErrorCode::kInternal, "fit: the probe file does not hold the probes' cells"};
  const std::vector<glm::vec3> points = fitPoints(scene, tracer, n, settings);
  result->points = points.size();
  const bool split = !file.lobes.empty();
  std::vector<ShRgb> own(n);
  for (size_t i = 0; i < n; ++i) own[i] = estimatedPart((*baked)[i], split);
  if (points.empty()) {
    result->stats.probes = n;
    return Status::ok();
  }

  BakeSettings b = bake;
  b.target_error = 0;
  b.samples = settings.samples;
  b.first_probe_id = kFitStreams;
  b.irradiance_normals = nullptr;
  b.high_bands = false;
  b.authored = nullptr;
  std::vector<ProbeBake> estimates;
  Reporter quiet(Reporter::Mode::kQuiet);
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, points, b, quiet, &estimates, &result->rays));

  // The probes' confidences: brightness floored at 5% of the median, so a dark probe beside a
  // lit one does not outweigh it by the square of their ratio.
  std::vector<double> bright(n);
  for (size_t i = 0; i < n; ++i) bright[i] = brightnessOf(own[i]);
  std::vector<double> sorted = bright;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(n / 2), sorted.end());
  const double floor = 0.05 * sorted[n / 2];
  std::vector<double> conf(n);
  for (size_t i = 0; i < n; ++i) {
    const bool kept = keep && i < keep->size() && (*keep)[i];
    result->kept += kept;
    const double c = fitConfidence(meanVariance((*baked)[i].radiance_sh_stderr), std::max(bright[i], floor));
    conf[i] = kept ? kKeptConfidence * c : c;
  }

  ProbeInterpolator reader(file);
  reader.setVisibility(settings.visibility);
  reader.buildHintGrid();
  std::vector<FitObservation> obs(points.size());
  std::vector<double> expected_bright(points.size(), 0.0), relative(points.size(), 0.0);
  parallelFor(points.size(), 64, [&](size_t begin, size_t end) {
    for (size_t k = begin; k != end; ++k) {
      const CellWeights w = reader.locate({points[k].x, points[k].y, points[k].z});
      FitObservation& o = obs[k];
      o.count = std::min<uint32_t>(w.count, 4);
      double expected = 0;
      for (uint32_t a = 0; a < o.count; ++a) {
        o.probes[a] = w.probes[a];
        o.weights[a] = w.weights[a];
        expected += double(w.weights[a]) * bright[w.probes[a]];
      }
      o.sh = estimatedPart(estimates[k], split);
      // Brightness from the probes' values there (far less noisy than the estimate's own).
      expected_bright[k] = std::max(expected, floor);
      relative[k] = meanVariance(estimates[k].radiance_sh_stderr) / (expected_bright[k] * expected_bright[k]);
    }
  });
  // The estimates' noise, pooled: each one's own standard error from a few dozen paths is
  // itself noisy (one whose paths happened to agree would outweigh its neighbours many times
  // over), so each gets the median relative variance at its brightness.
  std::vector<double> sorted_relative = relative;
  std::nth_element(sorted_relative.begin(), sorted_relative.begin() + std::ptrdiff_t(relative.size() / 2),
                   sorted_relative.end());
  const double pooled = sorted_relative[relative.size() / 2];
  for (size_t k = 0; k < obs.size(); ++k)
    obs[k].confidence = obs[k].count > 0
                            ? fitConfidence(pooled * expected_bright[k] * expected_bright[k], expected_bright[k])
                            : 0;

  std::vector<ShRgb> fitted;
  fitProbeValues(own, conf, obs, &fitted, &result->stats);

  std::vector<uint8_t> revert(n, 0);
  parallelFor(n, 64, [&](size_t begin, size_t end) {
    for (size_t i = begin; i != end; ++i) {
      if (fitted[i] == own[i]) continue;
      if (keep && i < keep->size() && (*keep)[i]) {
        revert[i] = 1;
        continue;
      }
      const ShRgb exact = split ? punctualSh((*baked)[i]) : ShRgb{};
      ShRgb before = own[i], after = fitted[i];
      for (int k = 0; k < kShFloats; ++k) {
        before[size_t(k)] += exact[size_t(k)];
        after[size_t(k)] += exact[size_t(k)];
      }
      if (negativeWhereNot(before, after)) revert[i] = 2;
    }
  });

  const std::vector<glm::vec3>& normals = evaluationNormals();
  for (size_t i = 0; i < n; ++i) {
    if (revert[i] == 2) ++result->non_negative;
    if (revert[i] || fitted[i] == own[i]) continue;
    ProbeBake& p = (*baked)[i];
    const ShRgb exact = split ? punctualSh(p) : ShRgb{};
    ShRgb delta;
    for (int k = 0; k < kShFloats; ++k) {
      const float v = fitted[i][size_t(k)] + exact[size_t(k)];
      delta[size_t(k)] = v - p.radiance_sh[size_t(k)];
      p.radiance_sh[size_t(k)] = v;
    }
    // The probe's own exact irradiance moves with it, so the SH orders (bake/sh_order.h) see
    // the same representation error as before the fit: the fit is of the field between
    // probes, not of what bands 4 and 6 add at each.
    if (p.irradiance.size() == normals.size())
      for (size_t j = 0; j < normals.size(); ++j) {
        const auto d = irradianceFromRadianceSh(delta, normals[j].x, normals[j].y, normals[j].z);
        p.irradiance[j] += glm::vec3(d[0], d[1], d[2]);
      }
  }
  return Status::ok();
}

}  // namespace probebake
