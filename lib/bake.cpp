#include "bake.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "probebake/sh.h"
#include "sampling.h"

namespace probebake {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The six axis normals at which the error estimate is taken.
const glm::vec3 kAxes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

struct PathContext {
  const Scene& scene;
  const RayTracer& tracer;
  const std::vector<glm::vec3>& normals;  // unit front-face normal per triangle
  float offset_floor;                     // smallest ray offset, scene units
  const BakeSettings& settings;
};

// Radiance arriving at `origin` from direction `dir` (cd/m^2), by Lambertian path tracing
// with BSDF sampling only (emission is found by hitting it).
glm::vec3 incomingRadiance(const PathContext& c, glm::vec3 origin, glm::vec3 dir, Rng& rng,
                           uint64_t* rays) {
  glm::vec3 radiance(0.0f), throughput(1.0f);
  float t_near = 0.0f;
  for (uint32_t depth = 0;; ++depth) {
    Hit hit;
    ++*rays;
    if (!c.tracer.intersect(origin, dir, t_near, INFINITY, &hit)) {
      radiance += throughput * c.scene.sky;
      break;
    }
    const Material& m = c.scene.materials[c.scene.triangle_material[hit.triangle]];
    const glm::vec3& n = c.normals[hit.triangle];
    const bool front = glm::dot(n, dir) < 0.0f;
    if (front || m.double_sided) radiance += throughput * m.emission;
    if (depth + 1 >= c.settings.max_bounces) break;
    throughput *= m.albedo;
    if (depth + 1 >= c.settings.roulette_depth) {
      const float q = std::min(0.95f, std::max({throughput.x, throughput.y, throughput.z}));
      if (!(q > 0.0f) || rng.next() >= q) break;
      throughput /= q;
    }
    // Both faces scatter: continue on the side the ray arrived from.
    const glm::vec3 ns = front ? n : -n;
    // Offset the new origin off the surface by a few float ulps of its coordinates.
    origin = origin + hit.t * dir;
    const float magnitude = std::max({std::abs(origin.x), std::abs(origin.y), std::abs(origin.z)});
    origin += (1e-5f * magnitude + c.offset_floor) * ns;
    dir = cosineHemisphere(rng.next(), rng.next(), ns);
    t_near = 0.0f;
  }
  return radiance;
}

ProbeBake bakeOne(const PathContext& c, const glm::vec3& position, uint64_t probe_id,
                  uint64_t* rays) {
  Rng rng = probeStream(c.settings.seed, probe_id);
  const uint32_t n = std::max<uint32_t>(1, c.settings.samples);
  double sum[kShFloats] = {}, sum_sq[kShFloats] = {};
  // Per axis-normal luminance irradiance estimates: sums of e and e^2 for the variance.
  double e_sum[6] = {}, e_sq[6] = {};
  double axis_basis[6][kShCoefficients];
  for (int a = 0; a < 6; ++a) {
    const auto y = shBasis<double>(kAxes[a].x, kAxes[a].y, kAxes[a].z);
    for (int i = 0; i < kShCoefficients; ++i)
      axis_basis[a][i] = kShCosineLobe[shBand(i)] * y[i];
  }
  for (uint32_t k = 0; k < n; ++k) {
    const glm::vec3 dir = uniformSphere(rng.next(), rng.next());
    const glm::vec3 l = incomingRadiance(c, position, dir, rng, rays);
    const auto y = shBasis<double>(dir.x, dir.y, dir.z);
    const double lum = 0.2126 * l.x + 0.7152 * l.y + 0.0722 * l.z;
    for (int i = 0; i < kShCoefficients; ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double v = 4.0 * kPi * double(l[ch]) * y[i];
        sum[i * 3 + ch] += v;
        sum_sq[i * 3 + ch] += v * v;
      }
    for (int a = 0; a < 6; ++a) {
      double e = 0;
      for (int i = 0; i < kShCoefficients; ++i) e += axis_basis[a][i] * y[i];
      e *= 4.0 * kPi * lum;
      e_sum[a] += e;
      e_sq[a] += e * e;
    }
  }
  ProbeBake out;
  for (int i = 0; i < kShFloats; ++i) {
    const double mean = sum[i] / n;
    const double var = n > 1 ? std::max(0.0, (sum_sq[i] - n * mean * mean) / (n - 1)) : 0.0;
    out.radiance_sh[size_t(i)] = float(mean);
    out.radiance_sh_stderr[size_t(i)] = float(std::sqrt(var / n));
  }
  double worst_se = 0, largest_e = 0;
  for (int a = 0; a < 6; ++a) {
    const double mean = e_sum[a] / n;
    const double var = n > 1 ? std::max(0.0, (e_sq[a] - n * mean * mean) / (n - 1)) : 0.0;
    worst_se = std::max(worst_se, std::sqrt(var / n));
    largest_e = std::max(largest_e, std::abs(mean));
  }
  out.stats.samples = n;
  out.stats.irradiance_error = largest_e > 0 ? float(worst_se / largest_e) : 0.0f;
  return out;
}

}  // namespace

Status bakeProbes(const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, const BakeSettings& settings,
                  Reporter& reporter, std::vector<ProbeBake>* out, uint64_t* rays_traced) {
  for (size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return {ErrorCode::kBadInput, "probe " + std::to_string(i) + " has a non-finite position"};
  }
  std::vector<glm::vec3> normals(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const auto& t = scene.triangles[i];
    const glm::vec3 &a = scene.vertices[t.x], &b = scene.vertices[t.y], &cc = scene.vertices[t.z];
    normals[i] = glm::normalize(glm::cross(b - a, cc - a));
  }
  // Offsets scale with the scene (metres or millimetres) and with the hit's coordinates.
  const PathContext ctx{scene, tracer, normals, 1e-7f * scene.scale(), settings};

  out->assign(positions.size(), ProbeBake{});
  std::atomic<uint64_t> done{0}, rays{0};
  std::atomic<bool> cancelled{false};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size(), 1),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        if (cancelled.load(std::memory_order_relaxed)) return;
                        if (settings.cancel && settings.cancel->load()) {
                          cancelled = true;
                          return;
                        }
                        uint64_t local_rays = 0;
                        (*out)[i] = bakeOne(ctx, positions[i], i, &local_rays);
                        rays += local_rays;
                        reporter.progress(++done, positions.size(), rays.load());
                      }
                    });
  reporter.finishProgress();
  if (rays_traced) *rays_traced = rays.load();
  if (cancelled) return {ErrorCode::kInterrupted, "interrupted during the bake"};
  return Status::ok();
}

}  // namespace probebake
