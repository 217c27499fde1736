#include "validity.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace probebake {
namespace {

std::vector<glm::vec3> fibonacciDirections(uint32_t n) {
  std::vector<glm::vec3> d;
  const float golden = 3.14159265f * (3.0f - std::sqrt(5.0f));
  for (uint32_t i = 0; i < n; ++i) {
    const float z = 1.0f - 2.0f * (float(i) + 0.5f) / float(n), r = std::sqrt(1.0f - z * z);
    d.push_back({r * std::cos(golden * float(i)), z, r * std::sin(golden * float(i))});
  }
  return d;
}

struct Probe {
  float share = 0;
  std::vector<float> backface_t;  // distances to the back faces seen
  std::vector<glm::vec3> backface_dir;
};

Probe probeRays(const Scene& scene, const RayTracer& tracer, const glm::vec3& p,
                const std::vector<glm::vec3>& dirs) {
  Probe r;
  uint32_t back = 0;
  for (const auto& d : dirs) {
    Hit hit;
    if (!tracer.intersect(p, d, 0.0f, INFINITY, &hit)) continue;
    const Material& m = scene.materials[scene.triangle_material[hit.triangle]];
    if (!m.double_sided && glm::dot(scene.normals[hit.triangle], d) > 0) {
      ++back;
      r.backface_t.push_back(hit.t);
      r.backface_dir.push_back(d);
    }
  }
  r.share = dirs.empty() ? 0.0f : float(back) / float(dirs.size());
  return r;
}

}  // namespace

float backfaceShare(const Scene& scene, const RayTracer& tracer, const glm::vec3& p,
                    uint32_t rays) {
  return probeRays(scene, tracer, p, fibonacciDirections(rays)).share;
}

PlacedProbes validateAndRelocate(const Scene& scene, const RayTracer& tracer,
                                 const std::vector<glm::vec3>& candidates, float spacing,
                                 const ValiditySettings& settings) {
  const auto dirs = fibonacciDirections(settings.rays);
  const float step_past = 0.05f * spacing;  // how far beyond the back face the probe lands
  struct Outcome {
    bool keep = false, moved = false;
    glm::vec3 position{0.0f};
  };
  std::vector<Outcome> out(candidates.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 16),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t i = range.begin(); i != range.end(); ++i) {
                        const glm::vec3 p = candidates[i];
                        const Probe here = probeRays(scene, tracer, p, dirs);
                        if (here.share < settings.backface_threshold) {
                          out[i] = {true, false, p};
                          continue;
                        }
                        // Candidates just past each back face, nearest first.
                        std::vector<size_t> order(here.backface_t.size());
                        for (size_t k = 0; k < order.size(); ++k) order[k] = k;
                        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
                          return here.backface_t[a] != here.backface_t[b]
                                     ? here.backface_t[a] < here.backface_t[b]
                                     : a < b;
                        });
                        for (size_t k : order) {
                          const float move = here.backface_t[k] + step_past;
                          if (move > settings.max_move * spacing) break;
                          const glm::vec3 q = p + here.backface_dir[k] * move;
                          if (probeRays(scene, tracer, q, dirs).share < settings.backface_threshold) {
                            out[i] = {true, true, q};
                            break;
                          }
                        }
                      }
                    });
  // Merge relocated probes that land on another probe (in candidate order: deterministic).
  PlacedProbes r;
  const float merge = 0.1f * spacing;
  std::map<std::tuple<int64_t, int64_t, int64_t>, std::vector<glm::vec3>> cells;
  auto key = [&](const glm::vec3& p) {
    return std::make_tuple(int64_t(std::floor(p.x / merge)), int64_t(std::floor(p.y / merge)),
                           int64_t(std::floor(p.z / merge)));
  };
  auto near = [&](const glm::vec3& p) {
    const auto [kx, ky, kz] = key(p);
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = cells.find({kx + dx, ky + dy, kz + dz});
          if (it == cells.end()) continue;
          for (const auto& q : it->second)
            if (glm::length(q - p) < merge) return true;
        }
    return false;
  };
  // Unmoved probes have priority; the output keeps candidate (grid) order.
  for (const auto& o : out)
    if (o.keep && !o.moved) cells[key(o.position)].push_back(o.position);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Outcome& o = out[i];
    if (!o.keep || (o.moved && near(o.position))) {
      r.dropped.push_back(candidates[i]);
      continue;
    }
    if (o.moved) cells[key(o.position)].push_back(o.position);
    r.positions.push_back(o.position);
    r.offsets.push_back(o.position - candidates[i]);
    r.relocated.push_back(o.moved);
  }
  return r;
}

}  // namespace probebake
