// SPDX-License-Identifier: AGPL-3.0-or-later
// A radiance cache shared by every probe of a bake: the irradiance arriving at the scene's
// surfaces, in a world-space hash grid of cells (position at a fixed cell size x the side's
// normal in one of 54 cube-map bins), built once before the probes.
//
// Each cell gathers from up to `anchors` surface points inside it (area-sampled, both sides of
// every triangle). Per cell it holds
//   direct: what next-event estimation finds of the emitters and an environment map,
//           averaged over every pass. Not the punctual lights: a reader adds their light at
//           its own point, exactly (addPunctualLight). Their hard shadows are what a cell's
//           mean over its few fixed anchors gets wrong: a cell across a sunlit patch's edge
//           holds whatever share of its anchors fell in the light, the same for every probe,
//           so the patch's whole reflected light came out a few percent off from one seed
//           to the next (the bundled window room: the mean irradiance at 7 points in shade
//           -1.3% to +2.8% against full paths over 4 seeds, +2% to +7.7% with cells twice
//           as large; with the punctual light exact at each read, -0.8% to +0.2%);
//   rest:   everything else: light reflected at least once, and a constant sky.
// Passes are a Jacobi iteration over bounces: pass k gathers, from each anchor, one cosine ray
// whose hit returns its albedo x the previous pass's direct + rest there; pass 0 gives the sky
// alone. Warm-up passes trace one ray a cell (the iteration stays unbiased: each pass draws
// fresh rays) and sample the direct light only in the first few (it does not change from pass
// to pass). Warm-up ends 3 times the passes after which the bounces still missing (warmupTail:
// the geometric tail of the passes' totals, at its upper bound) were first below `tail` of
// them (a region lit late settles slower than the total), or after `max_passes`; then
// `accumulate` more passes are averaged (their input is the running mean, and at first the
// mean of the warm-up passes since it settled: the sun through a hole, 16 seeds, one cache's
// noise 0.93% of the peak with 8 passes from the last warm-up pass, 0.48% with 16 from the
// settled mean; RadianceCache.ASunlitPatchThroughAHoleHasNoBiasBesideItOrFarFromIt). Every cell draws
// from its own stream per pass and reads only the previous pass: the cache is the same bytes
// for any thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "core/status.h"
#include "import/scene.h"

namespace probebake {

// Where the probes' paths read the cache (BakeSettings::cache_depth 0 or 1); auto: bounce
// when the cache is expected to cost no more rays than the probes' expected paths
// (radianceCacheWorthIt), else off.
enum class RadianceCacheMode { kAuto, kOff, kBounce, kHit };
inline constexpr EnumName<RadianceCacheMode> kRadianceCacheModes[] = {
    {RadianceCacheMode::kAuto, "auto"},
    {RadianceCacheMode::kOff, "off"},
    {RadianceCacheMode::kBounce, "bounce"},
    {RadianceCacheMode::kHit, "hit"}};

struct RadianceCacheSettings {
  uint32_t resolution = 32;    // cells along the scene's longest extent
  uint32_t anchors = 8;        // surface points per cell, at most
  float anchor_density = 6;    // area samples per cell face (cell size squared) of surface
  uint32_t rays_per_pass = 8;  // per cell, in the averaged passes
  uint32_t warmup_rays = 1;    // per cell, in the warm-up passes
  uint32_t warmup_direct = 8;  // direct-light samples per cell drawn in the warm-up
  uint32_t max_passes = 1024;  // warm-up passes at most
  uint32_t accumulate = 16;    // passes averaged after warm-up
  float tail = 1e-3f;          // warm-up ends 3x the passes after the missing bounces are below this
  uint64_t seed = 0;
};

// The area samples a cache draws at most (both sides of each become an anchor candidate): its
// build's peak memory is 2 x this x (key, index, anchor) = 80 bytes a sample.
inline constexpr uint64_t kRadianceCacheMaxAreaSamples = uint64_t(1) << 21;
inline constexpr uint64_t kRadianceCacheBuildBytes = kRadianceCacheMaxAreaSamples * 80;

struct RadianceCacheStats {
  uint64_t cells = 0, anchors = 0, passes = 0, rays = 0;
  float cell_size = 0;      // scene units
  float tail_estimate = 0;  // the estimated missing fraction when warm-up ended
  // Of the gather rays that hit a surface, the share that found no cell there (or none the
  // hit sees) within the bounces a read goes on for: the light they would bring is missing.
  float lost_reads = 0;
  // Of those, the share that found none at first and went on to further bounces.
  float continued_reads = 0;
  // Auto mode's bias check (bake/cache_check.h): probes checked (0: none), paths each, the
  // mean relative difference of their irradiance through the cache and its standard error.
  uint32_t check_probes = 0, check_paths = 0;
  float check_difference = 0, check_error = 0;
};

// The rays a cache over `scene` is expected to trace (its cells, about two per cell face of
// reflecting surface, each ~280 rays over a typical schedule), against the rays of `paths`
// paths per probe (~4 rays each, ending one bounce after the first hit): worth it when no more.
uint64_t expectedCacheRays(const Scene& scene, const RadianceCacheSettings& settings);
inline bool radianceCacheWorthIt(uint64_t cache_rays, uint64_t probes, uint64_t paths) {
  return cache_rays <= probes * paths * 4;
}

// A warm-up pass: its cells' total (luminance) and the difference of its even and odd cells'.
struct WarmupPass {
  double total = 0, split = 0;
};
// The bounces a warm-up still misses (`missing`, a fraction of the limit of the cells' total)
// from its passes so far, pass k carrying k + 1 bounces. The means of the totals over the
// last three windows of w = passes / 3 passes grew by b, then a; where b stands above the
// passes' noise (4 standard errors of a growth, sigma from the changes of `split`), the
// increments fall by ratio = ((a + 2 se) / (b - 2 se))^(1/w) a pass (at most
// kWarmupMaxRatio), and the tail after the last pass is (a + 2 se) w r^(2w-1) (1 - r) /
// (1 - r^w)^2: both at their upper bounds, so the rule stops late rather than early. Where b
// does not, the last ratio measured stands. Never measured and no growth above the noise: 0
// (nothing bounces). `previous` is the last pass's estimate (its ratio). Exposed for tests.
struct WarmupTail {
  double missing = 1.0;
  double ratio = 0;  // 0: not yet measured
};
inline constexpr double kWarmupMaxRatio = 0.9999;
WarmupTail warmupTail(const std::vector<WarmupPass>& passes, WarmupTail previous);

class RadianceCache {
 public:
  // Builds the cache over `scene` with the bake's light sampling (`bake`'s environment and
  // emitters; its estimator is not used: the cache always samples lights). Runs in parallel.
  static Status build(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                      const RadianceCacheSettings& settings, std::unique_ptr<RadianceCache>* out);

  // The cached irradiance (lux, RGB) at surface point x on the side with unit normal ns: the
  // direct part and the rest. False when no cell is there or next to it.
  bool lookup(const glm::vec3& x, const glm::vec3& ns, glm::vec3* direct, glm::vec3* rest) const;

  const RadianceCacheStats& stats() const { return stats_; }
  // Cell values in cell order (tests: bytes for any thread count).
  const std::vector<glm::vec3>& direct() const { return direct_; }
  const std::vector<glm::vec3>& rest() const { return rest_; }

  // Cell key of a point and side (exposed for tests).
  uint64_t key(const glm::vec3& x, const glm::vec3& ns) const;

  struct Anchor {
    glm::vec3 p;   // offset off the surface along ns
    glm::vec3 ns;  // the side's unit normal
  };

 private:
  RadianceCache() = default;
  int64_t find(uint64_t key) const;  // the key's first cell
  // Of the cells sharing `cell`'s key (groups that do not see each other), the first whose
  // representative x sees; `cell` itself when the key is not checked (one group, no surface
  // through its cell) and x lies on its plane, unless `must_see` (a neighbour's cell); -1 when
  // x sees none.
  int64_t groupFor(int64_t cell, const glm::vec3& x, const glm::vec3& ns, bool must_see) const;
  void index();  // builds the hash table over keys_

  glm::vec3 origin_{0.0f};
  float inv_cell_ = 1.0f;
  std::vector<uint64_t> keys_;           // sorted, one per cell (a key's groups in a row)
  std::vector<uint32_t> groups_;         // per cell: at a key's first cell its group count, else 0
  std::vector<uint8_t> checked_;         // per cell: at a key's first cell, 1 when a lookup must see a group
  std::vector<Anchor> representative_;   // per cell: its group's first sample
  float lift_ = 0;
  const RayTracer* tracer_ = nullptr;    // the scene's, for the groups' visibility
  std::vector<uint64_t> table_;          // open addressing: key, or kEmpty
  std::vector<uint32_t> table_cell_;
  uint64_t mask_ = 0;
  std::vector<glm::vec3> direct_, rest_;
  RadianceCacheStats stats_;
};

}  // namespace probebake
