// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/bake.h"


#include <algorithm>
#include <cmath>

#include "bake/lights.h"
#include "bake/next_event.h"
#include "bake/path.h"
#include "bake/radiance_cache.h"
#include "core/interrupt.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "import/environment.h"
#include "probebake/constants.h"
#include "probebake/sh.h"
#include "probebake/sh_high.h"

namespace probebake {
namespace {

constexpr float kPiF = float(kPi);
constexpr float kInvPiF = float(kInvPi);
constexpr float kSpherePdf = 1.0f / (4.0f * kPiF);

// The luminance of each coefficient of RGB radiance SH `sh` ([i * 3 + channel]).
void coefficientLuminances(const double* sh, double* lum) {
  for (int i = 0; i < kShCoefficients; ++i) lum[i] = luminance(sh[i * 3], sh[i * 3 + 1], sh[i * 3 + 2]);
}

// The luminance of the irradiance those SH give for one normal, whose cosine-lobe-weighted
// basis values are `basis`, from the coefficients' luminances.
double axisLuminance(const double* basis, const double* lum) {
  double e = 0;
  for (int i = 0; i < kShCoefficients; ++i) e += basis[i] * lum[i];
  return e;
}

// Sums over samples of a fixed number of values: a sample's terms are added into it, then
// endSample() adds the sample and its square to the totals, for the mean and its standard
// error.
class SampleMoments {
 public:
  explicit SampleMoments(size_t count) : sample_(count), sum_(count), sum_sq_(count) {}
  size_t size() const { return sample_.size(); }
  void add(size_t i, double v) { sample_[i] += v; }
  void endSample() {
    for (size_t i = 0; i < sample_.size(); ++i) {
      sum_[i] += sample_[i];
      sum_sq_[i] += sample_[i] * sample_[i];
      sample_[i] = 0;
    }
  }
  double mean(size_t i, uint32_t n) const { return sum_[i] / n; }
  double standardError(size_t i, uint32_t n) const {
    const double m = mean(i, n);
    return n > 1 ? std::sqrt(std::max(0.0, (sum_sq_[i] - n * m * m) / (n - 1)) / n) : 0.0;
  }

 private:
  std::vector<double> sample_, sum_, sum_sq_;
};

// Direct cosine-weighted irradiance at fixed normals: each sample adds value x max(0, n.w)
// for every (value, w) it adds to the SH, so E(n) is estimated without the band limit.
class IrradianceTally {
 public:
  explicit IrradianceTally(const std::vector<glm::vec3>* normals)
      : normals_(normals ? *normals : kNone), moments_(normals_.size() * 3) {}
  void add(const glm::vec3& value, const glm::vec3& dir) {
    for (size_t k = 0; k < normals_.size(); ++k) {
      const double c = glm::dot(normals_[k], dir);
      if (c > 0)
        for (int ch = 0; ch < 3; ++ch) moments_.add(k * 3 + size_t(ch), double(value[ch]) * c);
    }
  }
  void endSample() { moments_.endSample(); }
  // Mean and standard error over n samples, plus the exact irradiance `exact` (per normal).
  void finish(uint32_t n, const std::vector<glm::vec3>& exact, ProbeBake* out) const {
    out->irradiance.assign(normals_.size(), glm::vec3(0.0f));
    out->irradiance_stderr.assign(normals_.size(), glm::vec3(0.0f));
    for (size_t i = 0; i < moments_.size(); ++i) {
      out->irradiance[i / 3][int(i % 3)] = float(moments_.mean(i, n) + exact[i / 3][int(i % 3)]);
      out->irradiance_stderr[i / 3][int(i % 3)] = float(moments_.standardError(i, n));
    }
  }
  const std::vector<glm::vec3>& normals() const { return normals_; }

 private:
  static inline const std::vector<glm::vec3> kNone{};
  const std::vector<glm::vec3>& normals_;
  SampleMoments moments_;  // [normal * 3 + channel]
};

// Bands 4 and 6 of the radiance, accumulated like the L2 coefficients when asked for.
class HighBandTally {
 public:
  explicit HighBandTally(bool on) : moments_(on ? kShHighFloats : 0) {}
  void add(const glm::vec3& value, const glm::vec3& dir) {
    if (moments_.size() == 0) return;
    const auto y = shHighBasis(dir.x, dir.y, dir.z);
    for (int k = 0; k < kShHighCoefficients; ++k)
      for (int ch = 0; ch < 3; ++ch) moments_.add(size_t(k * 3 + ch), double(value[ch]) * y[size_t(k)]);
  }
  void endSample() { moments_.endSample(); }
  void finish(uint32_t n, const double* exact, ProbeBake* out) const {
    for (size_t i = 0; i < moments_.size(); ++i) {
      out->high[i] = float(moments_.mean(i, n) + exact[i]);
      out->high_stderr[i] = float(moments_.standardError(i, n));
    }
  }

 private:
  SampleMoments moments_;  // [k * 3 + channel]; empty when off
};

ProbeBake bakeOne(const PathContext& c, const glm::vec3& position, uint64_t probe_id) {
  Rng rng = probeStream(c.settings.seed, probe_id);
  const bool adaptive = c.settings.target_error > 0;
  const bool authored = adaptive && c.settings.authored && probe_id < c.settings.authored->size() &&
                        (*c.settings.authored)[probe_id] && c.settings.authored_target_error > 0;
  const double target_error = authored ? c.settings.authored_target_error : c.settings.target_error;
  const uint32_t max_n = std::max<uint32_t>(
      1, !adaptive ? c.settings.samples
                   : authored ? c.settings.authoredCap()
                              : c.settings.max_samples);
  const uint32_t min_n = adaptive ? std::clamp<uint32_t>(c.settings.min_samples, 2, max_n) : max_n;
  constexpr uint32_t kBatch = 64;  // convergence is checked every kBatch samples after min_n
  double axis_basis[6][kShCoefficients];
  for (int a = 0; a < 6; ++a) {
    const auto y = shBasis<double>(kAxisNormals[a][0], kAxisNormals[a][1], kAxisNormals[a][2]);
    for (int i = 0; i < kShCoefficients; ++i) axis_basis[a][i] = kShCosineLobe[shBand(i)] * y[i];
  }
  // Punctual lights at the probe: exact delta terms, added after the Monte Carlo mean. A light
  // baked `indirect` has none: its direct light is the engine's (its light after a bounce still
  // comes in through the paths). Lobes name their light by its place among the file's lights,
  // those baked `all` (startPunctualLobes).
  IrradianceTally tally(c.settings.irradiance_normals);
  HighBandTally high(c.settings.high_bands);
  double exact[kShFloats] = {}, exact_high[kShHighFloats] = {};
  std::vector<glm::vec3> exact_irradiance(tally.normals().size(), glm::vec3(0.0f));
  std::vector<PunctualLobe> lobes;
  std::vector<uint32_t> lobe_lights;
  for (uint32_t li = 0, file_light = 0; li < c.scene.lights.size(); ++li) {
    const PunctualLight& light = c.scene.lights[li];
    if (light.bake != LightBake::kAll) continue;
    const uint32_t source = file_light++;
    glm::vec3 wl;
    float dist;
    const glm::vec3 e = punctualIlluminance(light, position, &wl, &dist);
    if ((e.x > 0 || e.y > 0 || e.z > 0) && visible(c, position, wl, dist)) {
      lobes.push_back({{wl.x, wl.y, wl.z}, {e.x, e.y, e.z}});
      lobe_lights.push_back(source);
      const auto y = shBasis<double>(wl.x, wl.y, wl.z);
      for (int i = 0; i < kShCoefficients; ++i)
        for (int ch = 0; ch < 3; ++ch) exact[i * 3 + ch] += double(e[ch]) * y[i];
      for (size_t k = 0; k < exact_irradiance.size(); ++k)
        exact_irradiance[k] += e * std::max(0.0f, glm::dot(tally.normals()[k], wl));
      if (c.settings.high_bands) {
        const auto yh = shHighBasis(wl.x, wl.y, wl.z);
        for (int k = 0; k < kShHighCoefficients; ++k)
          for (int ch = 0; ch < 3; ++ch) exact_high[k * 3 + ch] += double(e[ch]) * yh[size_t(k)];
      }
    }
  }

  double sum[kShFloats] = {}, sum_sq[kShFloats] = {}, reflected[kShFloats] = {};
  double e_sum[6] = {}, e_sq[6] = {};  // luminance irradiance per axis normal
  // Probe directions: a randomly shifted R2 sequence (RQMC). The per-sample variance below is
  // the plain Monte Carlo formula, which overstates the error of this estimator: the
  // convergence test errs on the safe side.
  const glm::vec2 shift(rng.next(), rng.next());
  float probe_shifts[kDimBounce];
  for (float& v : probe_shifts) v = rng.next();
  double exact_lum[kShCoefficients];
  coefficientLuminances(exact, exact_lum);
  auto relativeError = [&](uint32_t n, double* worst_se, double* largest_e) {
    *worst_se = 0;
    *largest_e = 0;
    for (int a = 0; a < 6; ++a) {
      const double exact_e = axisLuminance(axis_basis[a], exact_lum);
      const double mean = e_sum[a] / n;
      const double var = n > 1 ? std::max(0.0, (e_sq[a] - n * mean * mean) / (n - 1)) : 0.0;
      *worst_se = std::max(*worst_se, std::sqrt(var / n));
      *largest_e = std::max(*largest_e, std::abs(mean + exact_e));
    }
    return *largest_e > 0 ? *worst_se / *largest_e : 0.0;
  };
  uint32_t n = 0;
  for (uint32_t k = 0; k < max_n; ++k) {
    if (k >= min_n && (k - min_n) % kBatch == 0) {
      double se, le;
      if (relativeError(k, &se, &le) <= target_error) break;
    }
    n = k + 1;
    double contrib[kShFloats] = {};
    auto add = [&](const glm::vec3& value, const glm::vec3& dir) {
      const auto y = shBasis<double>(dir.x, dir.y, dir.z);
      for (int i = 0; i < kShCoefficients; ++i)
        for (int ch = 0; ch < 3; ++ch) contrib[i * 3 + ch] += double(value[ch]) * y[i];
      tally.add(value, dir);
      high.add(value, dir);
    };
    glm::vec2 u;
    if (c.settings.lowDiscrepancy()) {
      u = shiftedR2(k, shift);
    } else {
      u.x = rng.next();
      u.y = rng.next();
    }
    const glm::vec3 dir = uniformSphere(u.x, u.y);
    glm::vec3 emitted;
    const SampleDims dims(c.settings.lowDiscrepancy(), probe_shifts, k, rng);
    glm::vec3 l = incomingRadiance(c, position, dir, kSpherePdf, dims, &emitted);
    if (c.settings.clamp > 0) l = glm::min(l, glm::vec3(c.settings.clamp));
    const auto y = shBasis<double>(dir.x, dir.y, dir.z);
    const glm::vec3 value = l / kSpherePdf;
    for (int i = 0; i < kShCoefficients; ++i)
      for (int ch = 0; ch < 3; ++ch) contrib[i * 3 + ch] += double(value[ch]) * y[size_t(i)];
    if (c.feedback_mode) {  // only probe feedback reads the reflected part
      const glm::vec3 refl = glm::max(l - emitted, glm::vec3(0.0f)) / kSpherePdf;
      for (int i = 0; i < kShCoefficients; ++i)
        for (int ch = 0; ch < 3; ++ch) reflected[i * 3 + ch] += double(refl[ch]) * y[size_t(i)];
    }
    tally.add(value, dir);
    high.add(value, dir);
    if (c.light_sampling) {
      glm::vec3 wl;
      float pdf;
      const glm::vec3 le = sampleEmitter(c, position, dims, kDimProbeEmitter, &wl, &pdf);
      if (pdf > 0) add(le * misWeight(c, pdf, kSpherePdf, true), wl);
    }
    if (c.env && c.settings.nextEvent()) {
      float pdf;
      const glm::vec3 wl = c.env->sample(dims(kDimProbeEnv), dims(kDimProbeEnv + 1),
                                         dims(kDimProbeEnv + 2), &pdf);
      if (pdf > 0 && visible(c, position, wl, INFINITY))
        add(c.env->radiance(wl) * (misWeight(c, pdf, kSpherePdf, true) / pdf), wl);
    }
    for (int i = 0; i < kShFloats; ++i) {
      sum[i] += contrib[i];
      sum_sq[i] += contrib[i] * contrib[i];
    }
    double lum[kShCoefficients];
    coefficientLuminances(contrib, lum);
    for (int a = 0; a < 6; ++a) {
      const double e = axisLuminance(axis_basis[a], lum);
      e_sum[a] += e;
      e_sq[a] += e * e;
    }
    tally.endSample();
    high.endSample();
  }
  ProbeBake out;
  for (int i = 0; i < kShFloats; ++i) {
    const double mean = sum[i] / n;
    const double var = n > 1 ? std::max(0.0, (sum_sq[i] - n * mean * mean) / (n - 1)) : 0.0;
    out.radiance_sh[size_t(i)] = float(mean + exact[i]);
    out.reflected_sh[size_t(i)] = float(reflected[i] / n);
    out.radiance_sh_stderr[size_t(i)] = float(std::sqrt(var / n));
  }
  tally.finish(n, exact_irradiance, &out);
  high.finish(n, exact_high, &out);
  double worst_se, largest_e;
  out.stats.samples = n;
  out.lobes = std::move(lobes);
  out.lobe_lights = std::move(lobe_lights);
  out.stats.irradiance_error = float(relativeError(n, &worst_se, &largest_e));
  return out;
}

}  // namespace

ShRgb punctualSh(const ProbeBake& b) {
  ShRgb sh{};
  for (const PunctualLobe& l : b.lobes) {
    const auto y = shBasis<float>(l.direction[0], l.direction[1], l.direction[2]);
    for (int i = 0; i < kShCoefficients; ++i)
      for (int ch = 0; ch < 3; ++ch) sh[size_t(i * 3 + ch)] += l.illuminance[size_t(ch)] * y[size_t(i)];
  }
  return sh;
}

Status bakeProbes(const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, const BakeSettings& settings,
                  Reporter& reporter, std::vector<ProbeBake>* out, uint64_t* rays_traced) {
  for (size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return {ErrorCode::kBadInput, "probe " + std::to_string(i) + " has a non-finite position"};
  }
  const EmitterTable emitters(scene, tracer);
  std::unique_ptr<EnvironmentSampler> env;
  if (!scene.environment.empty()) env = std::make_unique<EnvironmentSampler>(scene.environment);
  std::unique_ptr<ProbeInterpolator> feedback;
  if (settings.feedback) feedback = std::make_unique<ProbeInterpolator>(*settings.feedback);
  out->assign(positions.size(), ProbeBake{});
  std::atomic<uint64_t> done{0}, rays{0};
  std::atomic<bool> cancelled{false};
  parallelFor(positions.size(), 1, [&](size_t begin, size_t end) {
        for (size_t i = begin; i != end; ++i) {
          if (cancelled.load(std::memory_order_relaxed)) return;
          if (interrupted()) {  // SIGINT or SIGTERM (core/interrupt.h)
            cancelled = true;
            return;
          }
          uint64_t local_rays = 0;
          int32_t hint = -1;
          // Offsets scale with the scene (metres or millimetres) and the hit's coordinates.
          const PathContext ctx{scene,
                                tracer,
                                emitters,
                                1e-7f * scene.scale(),
                                settings,
                                settings.nextEvent() && !emitters.empty(),
                                &local_rays,
                                env.get(),
                                feedback.get(),
                                settings.probe_feedback,
                                &hint};
          (*out)[i] = bakeOne(ctx, positions[i], settings.first_probe_id + i);
          rays += local_rays;
          reporter.progress(++done, positions.size(), rays.load());
        }
      });
  reporter.finishProgress();
  if (rays_traced) *rays_traced = rays.load();
  if (cancelled) return {ErrorCode::kInterrupted, "interrupted while tracing paths; nothing written"};
  return Status::ok();
}

Status bakeProbesWithFeedback(const Scene& scene, const RayTracer& tracer,
                              const std::vector<glm::vec3>& positions, const Cells& cells,
                              const BakeSettings& settings, uint32_t passes, Reporter& reporter,
                              std::vector<ProbeBake>* out, uint64_t* rays_traced) {
  ProbeFile previous;
  for (const auto& p : positions) previous.positions.push_back({p.x, p.y, p.z});
  previous.cells = cells;
  uint64_t total = 0;
  for (uint32_t pass = 0; pass <= passes; ++pass) {
    BakeSettings pass_settings = settings;
    pass_settings.probe_feedback = true;
    pass_settings.feedback = pass == 0 ? nullptr : &previous;
    uint64_t rays = 0;
    PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, positions, pass_settings, reporter, out, &rays));
    total += rays;
    previous.radiance_sh.clear();
    for (const auto& pb : *out) previous.radiance_sh.push_back(pb.reflected_sh);
  }
  if (rays_traced) *rays_traced = total;
  return Status::ok();
}

}  // namespace probebake
