// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/validity.h"


#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "probebake/constants.h"

namespace probebake {
namespace {

std::vector<glm::vec3> fibonacciDirections(uint32_t n) {
  std::vector<glm::vec3> d;
  const float golden = float(kPi) * (3.0f - std::sqrt(5.0f));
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

// A surface within `distance` of p along an axis (rays from p's other side across it, so a
// point exactly on a plane, which rays from p itself may miss, is found): its triangle.
bool surfaceWithin(const RayTracer& tracer, const glm::vec3& p, float distance, uint32_t* triangle) {
  for (int a = 0; a < 3; ++a)
    for (float sign : {1.0f, -1.0f}) {
      glm::vec3 d(0.0f);
      d[a] = sign;
      Hit hit;
      if (tracer.intersect(p - distance * d, d, 0.0f, 2.0f * distance, &hit)) {
        *triangle = hit.triangle;
        return true;
      }
    }
  return false;
}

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

namespace {

// belowGround, also giving the distance up to the ground's back face: nothing below, and
// going up, past any closed solid in the way (e.g. a pillar under the ground), a back face
// that faces up.
bool belowGroundAt(const Scene& scene, const RayTracer& tracer, const glm::vec3& p, float* up_t) {
  Hit down;
  if (tracer.intersect(p, {0.0f, -1.0f, 0.0f}, 0.0f, INFINITY, &down)) return false;
  // Solids entered on the way up (their front faces) are left by their back faces; a back
  // face met outside any of them is a ground seen from below.
  float t = 0.0f;
  int inside = 0;
  for (int crossings = 0; crossings < 16; ++crossings) {
    Hit up;
    if (!tracer.intersect(p, {0.0f, 1.0f, 0.0f}, t, INFINITY, &up)) return false;
    const Material& m = scene.materials[scene.triangle_material[up.triangle]];
    if (m.double_sided) return false;
    if (scene.normals[up.triangle].y < 0.0f) {
      ++inside;
    } else if (inside > 0) {
      --inside;
    } else {
      *up_t = up.t;
      return true;
    }
    t = up.t * (1.0f + 1e-6f) + 1e-6f * scene.scale();
  }
  return false;
}

}  // namespace

Bounds gridBox(const Bounds& space, float spacing) {
  Bounds box = space;
  if (space.empty) return box;
  const glm::vec3 extent = space.extent();
  const float longest = std::max({extent.x, extent.y, extent.z});
  const float flat_step = longest > 0 ? std::min(spacing, longest) : spacing;
  for (int a = 0; a < 3; ++a) {
    if (extent[a] == 0.0f) {
      box.min[a] = space.min[a] - 0.5f * flat_step;
      box.max[a] = space.min[a] + 0.5f * flat_step;
      continue;
    }
    const float in = std::min(0.25f * spacing, 0.25f * extent[a]);
    box.min[a] = space.min[a] + in;
    box.max[a] = box.min[a] + (extent[a] - 2.0f * in);
  }
  return box;
}

float nearestSurface(const RayTracer& tracer, const glm::vec3& p, uint32_t rays) {
  float nearest = INFINITY;
  for (const glm::vec3& d : fibonacciDirections(rays)) {
    Hit h;
    if (tracer.intersect(p, d, 0.0f, nearest, &h)) nearest = std::min(nearest, h.t);
  }
  return nearest;
}

bool belowGround(const Scene& scene, const RayTracer& tracer, const glm::vec3& p) {
  float up_t;
  return belowGroundAt(scene, tracer, p, &up_t);
}

std::vector<Validated> validateCandidates(const Scene& scene, const RayTracer& tracer,
                                          const std::vector<glm::vec3>& candidates,
                                          const std::vector<float>& spacing,
                                          const ValiditySettings& settings, const Bounds& space,
                                          const std::vector<float>& box_step) {
  const auto dirs = fibonacciDirections(settings.rays);
  std::vector<Validated> out(candidates.size());
  parallelFor(candidates.size(), 16, [&](size_t begin, size_t end) {
                      for (size_t i = begin; i != end; ++i) {
                        const glm::vec3 p = candidates[i];
                        const float step = i < box_step.size() ? box_step[i] : 0.0f;
                        const Bounds box = space.empty || !(step > 0) ? Bounds{} : gridBox(space, step);
                        auto within = [&](const glm::vec3& q) {
                          return box.empty ? q : glm::clamp(q, box.min, box.max);
                        };
                        Probe here = probeRays(scene, tracer, p, dirs);
                        out[i] = {ProbeStatus::kInside, p, here.share};
                        float up_t = 0;
                        const bool below = belowGroundAt(scene, tracer, p, &up_t);
                        const float step_past = 0.05f * spacing[i];  // beyond the back face
                        if (here.share < settings.backface_threshold && !below) {
                          out[i].status = ProbeStatus::kValid;
                          // On a surface (a grid layer on a wall or the ground): off it to its
                          // front side, or the other side if that one is inside.
                          uint32_t surface = 0;
                          if (surfaceWithin(tracer, p, 1e-3f * spacing[i], &surface)) {
                            const glm::vec3 n = scene.normals[surface];
                            for (const glm::vec3 q : {within(p + n * step_past), within(p - n * step_past)})
                              if (probeRays(scene, tracer, q, dirs).share < settings.backface_threshold &&
                                  !belowGround(scene, tracer, q)) {
                                out[i].status = ProbeStatus::kRelocated;
                                out[i].position = q;
                                break;
                              }
                          }
                          continue;
                        }
                        if (below) {
                          out[i].status = ProbeStatus::kBelowGround;
                          // The way out is up, through the ground's back face.
                          here.backface_t.push_back(up_t);
                          here.backface_dir.push_back({0.0f, 1.0f, 0.0f});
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
                          if (move > settings.max_move * spacing[i]) break;
                          const glm::vec3 q = within(p + here.backface_dir[k] * move);
                          if (probeRays(scene, tracer, q, dirs).share < settings.backface_threshold &&
                              !belowGround(scene, tracer, q)) {
                            out[i].status = ProbeStatus::kRelocated;
                            out[i].position = q;
                            break;
                          }
                        }
                      }
                    });
  return out;
}

}  // namespace probebake
