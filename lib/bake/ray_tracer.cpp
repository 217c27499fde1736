// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/ray_tracer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "core/parallel.h"
#include "core/sampling.h"

namespace probebake {

namespace {
struct RecordedRay {
  glm::vec3 origin, dir;
  float t_near, t_far;
  bool occluded;
};
}  // namespace

struct RayTracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string first_error;
  bool out_of_memory = false;  // the first error was Embree's RTC_ERROR_OUT_OF_MEMORY
  // Geometry 0 holds the opaque triangles, geometry 1 the alpha-tested ones (only it runs
  // the filter); prims[g][primID] is the Scene's triangle, with what a hit needs of it.
  struct Prim {
    glm::vec3 normal;
    uint32_t triangle, material;
  };
  std::vector<Prim> prims[2];
  const Scene* source = nullptr;
  // The benchmark's ray log (startRecording): one vector per thread, found through a
  // thread-local pointer tagged with the recording's generation.
  std::atomic<bool> recording{false};
  uint64_t generation = 0;
  std::mutex log_mutex;
  std::vector<std::unique_ptr<std::vector<RecordedRay>>> logs;
  void record(const RecordedRay& r) {
    thread_local const Impl* owner = nullptr;
    thread_local uint64_t owner_generation = 0;
    thread_local std::vector<RecordedRay>* log = nullptr;
    if (owner != this || owner_generation != generation) {
      const std::lock_guard<std::mutex> lock(log_mutex);
      logs.push_back(std::make_unique<std::vector<RecordedRay>>());
      log = logs.back().get();
      owner = this;
      owner_generation = generation;
    }
    log->push_back(r);
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void onEmbreeError(void* user, RTCError code, const char* message) {
  auto* impl = static_cast<RayTracer::Impl*>(user);
  if (impl->first_error.empty()) {
    impl->first_error = "Embree error " + std::to_string(int(code)) + ": " +
                        (message ? message : "(no message)");
    impl->out_of_memory = code == RTC_ERROR_OUT_OF_MEMORY;
  }
}

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Embree asserts (and so aborts) unless |origin| and |direction| components are below its
// FLT_LARGE (1.844e18) and 0 <= t_near <= t_far: such rays are refused here, as misses.
bool traceable(const glm::vec3& v) {
  return std::abs(v.x) < kMaxTraceableCoordinate && std::abs(v.y) < kMaxTraceableCoordinate &&
         std::abs(v.z) < kMaxTraceableCoordinate;
}

bool validRay(const glm::vec3& o, const glm::vec3& d, float t_near, float t_far) {
  return finite(o) && finite(d) && traceable(o) && traceable(d) && std::isfinite(t_near) &&
         t_near >= 0 && !std::isnan(t_far) && t_near <= t_far && (d.x != 0 || d.y != 0 || d.z != 0);
}

RTCRay makeRay(const glm::vec3& o, const glm::vec3& d, float t_near, float t_far) {
  RTCRay r{};
  r.org_x = o.x;
  r.org_y = o.y;
  r.org_z = o.z;
  r.dir_x = d.x;
  r.dir_y = d.y;
  r.dir_z = d.z;
  r.tnear = t_near;
  r.tfar = t_far;
  r.mask = 0xFFFFFFFFu;
  r.flags = 0;
  return r;
}

// Embree's closest hit along a ray: geomID is RTC_INVALID_GEOMETRY_ID where there is none.
RTCRayHit closestHit(RTCScene scene, RTCIntersectContext* ctx, const glm::vec3& o,
                     const glm::vec3& d, float t_near, float t_far) {
  RTCRayHit rh{};
  rh.ray = makeRay(o, d, t_near, t_far);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, ctx, &rh);
  return rh;
}

// Any hit in (t_near, t_far)?
bool anyHit(RTCScene scene, RTCIntersectContext* ctx, const glm::vec3& o, const glm::vec3& d,
            float t_near, float t_far) {
  RTCRay r = makeRay(o, d, t_near, t_far);
  rtcOccluded1(scene, ctx, &r);
  return r.tfar < 0;  // Embree sets tfar = -inf on a hit
}

// Embree filter for alpha-tested triangles (MASK and BLEND materials): rejects a hit whose
// coverage fails. BLEND coverage is compared against a hash of the ray and the triangle, so
// the same ray always makes the same choice (deterministic for any thread count).
void alphaFilter(const RTCFilterFunctionNArguments* args) {
  const auto* impl = static_cast<const RayTracer::Impl*>(args->geometryUserPtr);
  const Scene* scene = impl->source;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const RayTracer::Impl::Prim& rec = impl->prims[1][RTCHitN_primID(args->hit, args->N, i)];
    const unsigned prim = rec.triangle;
    const Material& m = scene->materials[rec.material];
    const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
    const float a = scene->coverage(prim, u, v);
    bool keep;
    if (m.alpha_mode == AlphaMode::kMask) {
      keep = a >= m.alpha_cutoff;
    } else {
      const float f[6] = {RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                          RTCRayN_org_z(args->ray, args->N, i), RTCRayN_dir_x(args->ray, args->N, i),
                          RTCRayN_dir_y(args->ray, args->N, i), RTCRayN_dir_z(args->ray, args->N, i)};
      uint64_t h = 0x9E3779B97F4A7C15ull ^ prim;
      for (float x : f) {
        uint32_t bits;
        std::memcpy(&bits, &x, 4);
        h = (h ^ bits) * 0xBF58476D1CE4E5B9ull;
        h ^= h >> 31;
      }
      keep = float(h >> 40) * (1.0f / 16777216.0f) < a;
    }
    if (!keep) args->valid[i] = 0;
  }
}

// Above this many triangles the BVH is built at medium quality, not compact. Measured with
// probebake_bench --embree/--compact on the generated 10M-triangle hall (2 threads, 576
// probes, 256 paths each; docs/scale.md "Scale"): high builds in 4.3 s to a 2.40 GB peak and bakes
// 1.64 Mrays/s; medium builds in 3.5 s, 2.26 GB, 1.71 Mrays/s; compact saves 0.6-0.7 GB and
// costs ~18% of the ray rate (1.35 and 1.32 Mrays/s), which a 24 GB machine need not pay.
constexpr size_t kLargeSceneTriangles = 2000000;
constexpr BvhOptions::Quality kLargeSceneQuality = BvhOptions::Quality::kMedium;
constexpr bool kLargeSceneCompact = false;

}  // namespace

RayTracer::RayTracer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayTracer::~RayTracer() = default;

Status RayTracer::build(const Scene& scene, std::unique_ptr<RayTracer>* out,
                        const BvhOptions& options) {
  auto impl = std::make_unique<Impl>();
  // Embree's "verbose=0" keeps it silent; the error callback keeps the first error.
  impl->device = rtcNewDevice("verbose=0");
  if (!impl->device) {
    // Out of memory is what a memory limit gives (ulimit -v: error 4), not a fault of ours.
    const RTCError e = rtcGetDeviceError(nullptr);
    return {e == RTC_ERROR_OUT_OF_MEMORY ? ErrorCode::kNoMemory : ErrorCode::kInternal,
            "Embree: cannot create a device (error " + std::to_string(int(e)) +
                (e == RTC_ERROR_OUT_OF_MEMORY ? ": out of memory)" : ")")};
  }
  rtcSetDeviceErrorFunction(impl->device, &onEmbreeError, impl.get());
  impl->scene = rtcNewScene(impl->device);
  const bool large = scene.triangles.size() > kLargeSceneTriangles;
  BvhOptions::Quality q = options.quality;
  if (q == BvhOptions::Quality::kAuto) q = large ? kLargeSceneQuality : BvhOptions::Quality::kHigh;
  rtcSetSceneBuildQuality(impl->scene, q == BvhOptions::Quality::kHigh     ? RTC_BUILD_QUALITY_HIGH
                                       : q == BvhOptions::Quality::kMedium ? RTC_BUILD_QUALITY_MEDIUM
                                                                           : RTC_BUILD_QUALITY_LOW);
  if (options.compact > 0 || (options.compact < 0 && large && kLargeSceneCompact))
    rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_COMPACT);
  impl->source = &scene;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const uint32_t m = scene.triangle_material[t];
    impl->prims[scene.materials[m].cutout() ? 1 : 0].push_back({scene.normals[t], t, m});
  }
  for (unsigned g = 0; g < 2; ++g) {
    const std::vector<Impl::Prim>& tris = impl->prims[g];
    if (tris.empty()) continue;
    RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree-owned buffers (it pads them for its 16-byte vertex loads); the Scene is copied.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 12,
                                                          scene.vertices.size()));
    auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, tris.size()));
    if (!v || !idx) {
      rtcReleaseGeometry(geom);
      return {impl->out_of_memory ? ErrorCode::kNoMemory : ErrorCode::kInternal,
              "Embree: cannot allocate geometry buffers: " + impl->first_error};
    }
    for (size_t i = 0; i < scene.vertices.size(); ++i) {
      v[3 * i + 0] = scene.vertices[i].x;
      v[3 * i + 1] = scene.vertices[i].y;
      v[3 * i + 2] = scene.vertices[i].z;
    }
    // Embree does not check index buffers: Scene guarantees indices are in range.
    for (size_t i = 0; i < tris.size(); ++i) {
      idx[3 * i + 0] = scene.triangles[tris[i].triangle].x;
      idx[3 * i + 1] = scene.triangles[tris[i].triangle].y;
      idx[3 * i + 2] = scene.triangles[tris[i].triangle].z;
    }
    if (g == 1) {
      rtcSetGeometryUserData(geom, impl.get());
      rtcSetGeometryIntersectFilterFunction(geom, &alphaFilter);
      rtcSetGeometryOccludedFilterFunction(geom, &alphaFilter);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(impl->scene, geom, g);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl->scene);
  if (!impl->first_error.empty())
    return {impl->out_of_memory ? ErrorCode::kNoMemory : ErrorCode::kInternal, impl->first_error};
  out->reset(new RayTracer(std::move(impl)));
  return Status::ok();
}

bool RayTracer::intersect(const glm::vec3& o, const glm::vec3& d, float t_near, float t_far,
                          Hit* hit) const {
  if (!validRay(o, d, t_near, t_far)) return false;
  if (impl_->recording.load(std::memory_order_relaxed)) impl_->record({o, d, t_near, t_far, false});
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const RTCRayHit rh = closestHit(impl_->scene, &ctx, o, d, t_near, t_far);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  const Impl::Prim& prim = impl_->prims[rh.hit.geomID][rh.hit.primID];
  hit->triangle = prim.triangle;
  hit->material = prim.material;
  hit->normal = prim.normal;
  hit->t = rh.ray.tfar;
  hit->u = rh.hit.u;
  hit->v = rh.hit.v;
  return true;
}

bool RayTracer::occluded(const glm::vec3& o, const glm::vec3& d, float t_near,
                         float t_far) const {
  if (!validRay(o, d, t_near, t_far)) return false;
  if (impl_->recording.load(std::memory_order_relaxed)) impl_->record({o, d, t_near, t_far, true});
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  return anyHit(impl_->scene, &ctx, o, d, t_near, t_far);
}

}  // namespace probebake

namespace probebake {

uint64_t RayTracer::rawIntersect(const std::vector<glm::vec3>& origins, uint32_t rays_per_origin,
                                 uint64_t seed) const {
  RTCScene scene = impl_->scene;
  return parallelSum(origins.size(), 1, [&](size_t begin, size_t end) {
        uint64_t hits = 0;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (size_t i = begin; i != end; ++i) {
          Rng rng = probeStream(seed, i);
          for (uint32_t k = 0; k < rays_per_origin; ++k) {
            const glm::vec3 d = uniformSphere(rng.next(), rng.next());
            hits += closestHit(scene, &ctx, origins[i], d, 0.0f, INFINITY).hit.geomID !=
                    RTC_INVALID_GEOMETRY_ID;
          }
        }
        return hits;
      });
}

void RayTracer::startRecording() {
  const std::lock_guard<std::mutex> lock(impl_->log_mutex);
  impl_->logs.clear();
  ++impl_->generation;
  impl_->recording = true;
}

void RayTracer::stopRecording() { impl_->recording = false; }

uint64_t RayTracer::replayRecorded(uint64_t* rays) const {
  constexpr size_t kChunk = 4096;
  struct Chunk {
    const RecordedRay* begin;
    size_t count;
  };
  std::vector<Chunk> chunks;
  uint64_t total = 0;
  for (const auto& log : impl_->logs) {
    for (size_t i = 0; i < log->size(); i += kChunk)
      chunks.push_back({log->data() + i, std::min(kChunk, log->size() - i)});
    total += log->size();
  }
  *rays = total;
  RTCScene scene = impl_->scene;
  return parallelSum(chunks.size(), 1, [&](size_t begin, size_t end) {
    uint64_t hits = 0;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t c = begin; c != end; ++c) {
      for (size_t k = 0; k < chunks[c].count; ++k) {
        const RecordedRay& r = chunks[c].begin[k];
        hits += r.occluded ? anyHit(scene, &ctx, r.origin, r.dir, r.t_near, r.t_far)
                           : closestHit(scene, &ctx, r.origin, r.dir, r.t_near, r.t_far).hit.geomID !=
                                 RTC_INVALID_GEOMETRY_ID;
      }
    }
    return hits;
  });
}

}  // namespace probebake
