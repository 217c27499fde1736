// SPDX-License-Identifier: AGPL-3.0-or-later
// Embree 3 behind one adapter: the only file that includes rtcore.h.
// Embree aborts on a NaN/Inf ray (docs/DESIGN.md, "traps"), so every ray is checked here first.
#pragma once

#include <memory>
#include <vector>

#include "core/status.h"
#include "import/scene.h"

namespace probebake {

struct Hit {
  uint32_t triangle = 0;
  float t = 0;
  float u = 0, v = 0;  // barycentrics: p = (1 - u - v) a + u b + v c
  // The triangle's Scene::triangle_material and Scene::normals entries, from one record the
  // tracer keeps per Embree primitive: a hit then reads one cache line of scene data, not
  // three scattered ones (measured in probebake_bench: each was a cache miss on zdm2).
  uint32_t material = 0;
  glm::vec3 normal{0.0f};
};

// Embree's BVH build (docs/scale.md "Scale"): its quality (high: spatial splits, the fastest rays
// and the slowest build) and compact nodes (less memory, a little slower). Auto picks by the
// triangle count, as measured with probebake_bench --embree on the generated 10M-triangle hall.
struct BvhOptions {
  enum class Quality { kAuto, kLow, kMedium, kHigh };
  Quality quality = Quality::kAuto;
  int compact = -1;  // -1: auto, 0: off, 1: on
};

class RayTracer {
 public:
  // Builds the BVH over scene.triangles. The scene must outlive the tracer. Triangles with an
  // alpha MASK or BLEND material are tested in an Embree filter: a hit whose coverage fails
  // is skipped by every query, so rays pass through cut-out texels.
  static Status build(const Scene& scene, std::unique_ptr<RayTracer>* out,
                      const BvhOptions& options = {});
  ~RayTracer();
  RayTracer(const RayTracer&) = delete;
  RayTracer& operator=(const RayTracer&) = delete;

  // Closest hit along origin + t dir for t in (t_near, t_far). `dir` need not be unit length;
  // t is in units of |dir|. A non-finite ray returns false (no hit) and is counted.
  bool intersect(const glm::vec3& origin, const glm::vec3& dir, float t_near, float t_far,
                 Hit* hit) const;
  // Any hit in (t_near, t_far)?
  bool occluded(const glm::vec3& origin, const glm::vec3& dir, float t_near, float t_far) const;

  // Benchmark baseline: `rays_per_origin` incoherent closest-hit rays (uniform random
  // directions) from each origin, straight through rtcIntersect1 with no checks or shading,
  // in parallel over origins (TBB). Returns the number of hits, so the work cannot be elided.
  uint64_t rawIntersect(const std::vector<glm::vec3>& origins, uint32_t rays_per_origin,
                        uint64_t seed) const;

  // Benchmark baseline on the bake's own rays: between startRecording() and stopRecording()
  // every valid ray through intersect() and occluded() is logged, per thread, in order.
  // replayRecorded() then traces exactly those rays again (rtcIntersect1 or rtcOccluded1,
  // nothing else), each thread's log in order, split into chunks run in parallel; it returns
  // the number of hits and sets *rays to the number traced. Off by default: one untaken
  // branch per ray. startRecording() drops any earlier log.
  void startRecording();
  void stopRecording();
  uint64_t replayRecorded(uint64_t* rays) const;

  struct Impl;  // Embree handles; defined in ray_tracer.cpp

 private:
  explicit RayTracer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace probebake
