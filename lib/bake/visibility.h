// SPDX-License-Identifier: AGPL-3.0-or-later
// Per-probe depth moments for visibility-aware interpolation (formats/ Visibility):
// from each probe, rays through every texel of an octahedral map record the distance to the
// first surface; the map keeps the mean and mean square per texel, so the run time can tell,
// without ray tracing, whether a point lies behind a wall from a probe (Chebyshev test).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "import/scene.h"
#include "probebake/probe_file.h"

namespace probebake {

// The distance a visibility ray that escapes the scene records: 4 x the scene's scale (far
// beyond any wall, so an open direction never looks occluded).
inline float visibilityDistance(const Scene& scene) { return 4.0f * scene.scale(); }

// `resolution` x `resolution` texels per probe, 2 x 2 stratified rays per texel; rays that
// escape count as `max_distance`. Deterministic (fixed directions), parallel over probes.
Visibility computeDepthMoments(const RayTracer& tracer, const std::vector<glm::vec3>& positions,
                               uint32_t resolution, float max_distance);

// The file's maps (chunk VIS1): `dense` (one float map of mean and mean square per probe,
// as computed above) rounded to float16 mean and deviation, and kept only for the probes
// whose maps change their weights somewhere in their cells. A probe's map is dropped when,
// at every sample of its cells (the barycentric lattice of step 1/4 in each tetrahedron and
// in each outer cell swept out to one facet edge beyond the hull) where its weight b is at
// least 1/4, b x (1 - its visibility) stays below kVisibilityMapNeed. Cells of dimension
// below 3 keep every map (a point off their plane or line can be anywhere). Deterministic.
inline constexpr double kVisibilityMapNeed = 0.005;

// How the file stores the maps: compact (chunk VIS1, above) or full (chunk VIS0, float32,
// every probe: what a reader of file version 1.1 understands).
enum class VisibilityEncoding { kCompact, kFull };
inline constexpr EnumName<VisibilityEncoding> kVisibilityEncodings[] = {
    {VisibilityEncoding::kCompact, "compact"}, {VisibilityEncoding::kFull, "full"}};
Visibility compactVisibility(Visibility dense, const std::vector<std::array<float, 3>>& positions,
                             const Cells& cells);

// The largest mean among `floats` floats of dense maps (what sets VIS1's scale).
float largestMean(const float* moments, size_t floats);

struct Incidence;

// compactVisibility for maps that arrive a slice at a time (a merge of shard files, which
// never holds every map): `far` is largestMean over all of them. Two passes over the slices,
// in probe order: decide() says which maps are kept, keep() stores them (so the store is
// allocated once, at its size, after reserve(kept)). decide() alone over every map, then
// finish(), with the maps decide left as the moments, is compactVisibility.
class VisibilityCompactor {
 public:
  VisibilityCompactor(uint32_t resolution, float far, const std::vector<std::array<float, 3>>& positions,
                      const Cells& cells);
  ~VisibilityCompactor();
  // The dense maps of probes [first, first + maps->size() / floats per map): rounded, and
  // left holding the kept ones in order; returns how many.
  size_t decide(size_t first, std::vector<float>* maps);
  size_t kept() const { return kept_; }
  // Ends the decisions (their cell incidence is freed): room for `maps` kept maps.
  void reserve(size_t maps);
  // The same slice's dense maps again: the kept ones appended to the store.
  void keep(size_t first, std::vector<float>* maps);
  Visibility finish();

 private:
  void round(std::vector<float>* maps) const;
  const std::vector<std::array<float, 3>>& positions_;
  const Cells& cells_;
  std::unique_ptr<Incidence> incidence_;
  Visibility vis_;
  uint32_t kept_ = 0;
};

// Depth moments by probe position, each map traced once: target rounds, probe priority and
// the file ask for the same probes' maps round after round, and a sharded bake's merge starts
// from the maps its shards traced. A map depends on its position alone, so a cached map is
// the map the tracer would give.
class DepthMomentCache {
 public:
  DepthMomentCache(const RayTracer& tracer, uint32_t resolution, float max_distance)
      : tracer_(tracer), resolution_(resolution), max_distance_(max_distance) {}
  uint32_t resolution() const { return resolution_; }
  size_t floatsPerMap() const { return size_t(resolution_) * resolution_ * 2; }
  // Maps traced elsewhere (a shard's): floatsPerMap() floats per position, in order.
  void add(const std::vector<glm::vec3>& positions, const float* maps);
  // The maps of `positions` in order, tracing those not cached yet.
  Visibility of(const std::vector<glm::vec3>& positions);
  // The same, taking `maps` over without a copy when the cache is empty (a one-machine bake's
  // single slice); else as add.
  void add(const std::vector<glm::vec3>& positions, std::vector<float>&& maps);
  // Room for `maps` maps in all, so that adding them does not reallocate (and briefly hold
  // twice) the store.
  void reserve(size_t maps) { maps_.reserve(maps * floatsPerMap()); }
  // Frees every map (the cache is empty afterwards).
  void clear() {
    decltype(index_)().swap(index_);
    std::vector<float>().swap(maps_);
  }

 private:
  using Key = std::array<uint32_t, 3>;  // the position's bits
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return size_t((uint64_t(k[0]) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(k[1]) * 0xC2B2AE3D27D4EB4Full) ^
                    (uint64_t(k[2]) * 0x165667B19E3779F9ull));
    }
  };
  static Key keyOf(const glm::vec3& p);
  const RayTracer& tracer_;
  uint32_t resolution_;
  float max_distance_;
  std::unordered_map<Key, size_t, KeyHash> index_;  // position -> map number in maps_
  std::vector<float> maps_;
};

}  // namespace probebake
