// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/radiance_cache.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "bake/next_event.h"
#include "bake/path.h"
#include "core/parallel.h"
#include "probebake/constants.h"

namespace probebake {
namespace {

constexpr uint64_t kEmpty = ~uint64_t(0);
constexpr float kInvPiF = float(kInvPi);
constexpr uint32_t kAxisBits = 19;
constexpr int64_t kAxisMax = (int64_t(1) << kAxisBits) - 1;
constexpr float kRepresentativeLift = 1e-3f;  // of a cell: the groups' visibility rays start off the surface
// A lookup in an unchecked cell reads it without a visibility ray only on its group's plane:
// within kCoplanar of a cell of the representative's plane, with a normal within ~1 degree.
// At 5% of a cell, and the distance taken along the lookup's normal, a sloped face under a
// ceiling read the dark side of the ceiling's cell (shared zdm2: probes 7% dark at one seed).
constexpr float kCoplanar = 2e-3f;
constexpr float kCoplanarCos = 0.9998f;
// A region lit late (an inner room lit through others) settles by its own, slower decay, and
// is a small share of the cells' total: the total's tail can be below the bound while the
// region still misses far more (shared zdm2 at seed 0: the total's tail first under 0.1% after
// 134 passes, while one room still missed 2.5%). A region's missing light falls as r^n, so
// one k times slower (in ln r) needs k times the passes: the warm-up allows for k = 3.
constexpr size_t kSlowRegion = 3;
// Warm-up passes at least, after it settled: their mean is the averaged passes' first input.
constexpr uint32_t kSettledPasses = 64;

// One of 54 bins: the cube-map face of the normal's largest component, then a 3 x 3 split of
// that face, so the axis directions (walls, floors) sit in the middle of a bin.
uint32_t normalBin(const glm::vec3& n) {
  const glm::vec3 a = glm::abs(n);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  const float m = std::max(a[axis], 1e-30f);
  const auto third = [](float v) { return v < -1.0f / 3.0f ? 0u : (v < 1.0f / 3.0f ? 1u : 2u); };
  const uint32_t face = uint32_t(axis) * 2 + (n[axis] < 0 ? 1 : 0);
  return face * 9 + third(n[(axis + 1) % 3] / m) * 3 + third(n[(axis + 2) % 3] / m);
}

uint64_t packKey(int64_t ix, int64_t iy, int64_t iz, uint32_t bin) {
  return (uint64_t(ix) << (2 * kAxisBits + 6)) | (uint64_t(iy) << (kAxisBits + 6)) |
         (uint64_t(iz) << 6) | bin;
}


}  // namespace

uint64_t RadianceCache::key(const glm::vec3& x, const glm::vec3& ns) const {
  const glm::vec3 g = (x - origin_) * inv_cell_;
  const auto axis = [](float v) {
    return std::clamp<int64_t>(int64_t(std::floor(std::clamp(v, -1.0f, float(kAxisMax)))), 0,
                               kAxisMax);
  };
  return packKey(axis(g.x), axis(g.y), axis(g.z), normalBin(ns));
}

void RadianceCache::index() {
  uint64_t capacity = 16;
  while (capacity < 2 * keys_.size()) capacity *= 2;
  table_.assign(capacity, kEmpty);
  table_cell_.assign(capacity, 0);
  mask_ = capacity - 1;
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (groups_[i] == 0) continue;  // a key's later groups: found through its first cell
    uint64_t slot = mix64(keys_[i]) & mask_;
    while (table_[slot] != kEmpty) slot = (slot + 1) & mask_;
    table_[slot] = keys_[i];
    table_cell_[slot] = uint32_t(i);
  }
}

int64_t RadianceCache::find(uint64_t key) const {
  for (uint64_t slot = mix64(key) & mask_;; slot = (slot + 1) & mask_) {
    if (table_[slot] == key) return table_cell_[slot];
    if (table_[slot] == kEmpty) return -1;
  }
}

namespace {

// Whether two surface points see each other, each lifted off its surface by `lift` (so a
// segment along a floor does not graze it).
bool mutuallyVisible(const RayTracer& tracer, const RadianceCache::Anchor& a,
                     const RadianceCache::Anchor& b, float lift) {
  const glm::vec3 p = a.p + lift * a.ns, q = b.p + lift * b.ns;
  const glm::vec3 d = q - p;
  const float len = glm::length(d);
  if (!(len > 0)) return true;
  Hit hit;
  return !tracer.intersect(p, d / len, 0.0f, len, &hit);
}

}  // namespace

int64_t RadianceCache::groupFor(int64_t cell, const glm::vec3& x, const glm::vec3& ns,
                               bool must_see) const {
  const uint32_t n = groups_[size_t(cell)];
  const Anchor at{x, ns};
  if (!checked_[size_t(cell)] && !must_see) {
    // One group, no surface across it: read it when x lies on its representative's plane
    // with its normal (kCoplanar); else only if x sees the representative (x may be the other
    // side of a thin solid: the inside of a 2 cm wall shares the cell and the normal bin of
    // the wall's outer face on the far side; or a slope under a ceiling, the ceiling's top).
    const Anchor& r = representative_[size_t(cell)];
    const bool coplanar = glm::dot(ns, r.ns) >= kCoplanarCos &&
                          std::abs(glm::dot(x - r.p, r.ns)) <= kCoplanar / inv_cell_;
    if (coplanar || mutuallyVisible(*tracer_, at, r, lift_))
      return cell;
    return -1;
  }
  for (uint32_t g = 0; g < n; ++g)
    if (mutuallyVisible(*tracer_, at, representative_[size_t(cell) + g], lift_)) return cell + g;
  return -1;
}

bool RadianceCache::lookup(const glm::vec3& x, const glm::vec3& ns, glm::vec3* direct,
                           glm::vec3* rest) const {
  if (keys_.empty()) return false;
  const uint64_t k = key(x, ns);
  int64_t cell = find(k);
  if (cell >= 0) {
    // A cell cut by a surface that x sees none of the groups of is not read: the path goes on
    // in full (the unbiased fallback), rather than take light from behind the surface.
    cell = groupFor(cell, x, ns, false);
    if (cell < 0) return false;
    *direct = direct_[size_t(cell)];
    *rest = rest_[size_t(cell)];
    return true;
  }
  // A point whose own cell drew no anchor (a sliver of surface) reads a neighbour with the
  // same normal bin, in a fixed order.
  constexpr uint64_t kAxisMask = uint64_t(kAxisMax);
  const int64_t ix = int64_t((k >> (2 * kAxisBits + 6)) & kAxisMask);
  const int64_t iy = int64_t((k >> (kAxisBits + 6)) & kAxisMask);
  const int64_t iz = int64_t((k >> 6) & kAxisMask);
  for (int d = 0; cell < 0 && d < 27; ++d) {
    const int64_t jx = ix + d % 3 - 1, jy = iy + (d / 3) % 3 - 1, jz = iz + d / 9 - 1;
    if (d == 13 || jx < 0 || jy < 0 || jz < 0 || jx > kAxisMax || jy > kAxisMax || jz > kAxisMax)
      continue;
    cell = find(packKey(jx, jy, jz, uint32_t(k & 63)));
    if (cell >= 0) cell = groupFor(cell, x, ns, true);  // nor through a wall from a neighbour
  }
  if (cell < 0) return false;
  *direct = direct_[size_t(cell)];
  *rest = rest_[size_t(cell)];
  return true;
}

namespace {

// Area of the triangles that reflect light, in scene units squared.
double reflectingArea(const Scene& scene, std::vector<double>* cdf, std::vector<uint32_t>* tris) {
  double area = 0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const Material& m = scene.materials[scene.triangle_material[t]];
    if (!(std::max({m.albedo.x, m.albedo.y, m.albedo.z}) > 0)) continue;
    const glm::uvec3& tri = scene.triangles[t];
    const double a = 0.5 * double(glm::length(glm::cross(scene.vertices[tri.y] - scene.vertices[tri.x],
                                                         scene.vertices[tri.z] - scene.vertices[tri.x])));
    if (!(a > 0)) continue;
    area += a;
    if (cdf) cdf->push_back(area);
    if (tris) tris->push_back(t);
  }
  return area;
}

float cellSize(const Scene& scene, const RadianceCacheSettings& settings) {
  return scene.scale() / float(std::max<uint32_t>(1, settings.resolution));
}

}  // namespace

WarmupTail warmupTail(const std::vector<WarmupPass>& passes, WarmupTail previous) {
  WarmupTail out = previous;
  const size_t n = passes.size();
  if (n < 12) return out;
  // Each pass's noise: the two halves' difference has the total's variance and almost none
  // of its trend, so its changes over the later half of the passes (at most 64) measure
  // sigma. The median, as a few rays per cell make the noise heavy-tailed.
  const size_t m = std::min<size_t>(n / 2, 64);
  std::vector<double> dd;
  for (size_t i = n - m + 1; i < n; ++i) dd.push_back(std::abs(passes[i].split - passes[i - 1].split));
  std::nth_element(dd.begin(), dd.begin() + dd.size() / 2, dd.end());
  const double sigma = 1.4826 * dd[dd.size() / 2] / std::sqrt(2.0);
  // The means of the last three windows of w passes: for totals T_j = T - c r^j they are
  // T - c' r^j too, so their growths a (the later) and b fall by q = r^w, and the missing
  // bounces after the last pass are a w r^(2w-1) (1 - r) / (1 - q)^2.
  const size_t w = n / 3;
  double mean[3] = {0, 0, 0};
  for (size_t k = 0; k < 3; ++k) {
    for (size_t j = n - (3 - k) * w; j < n - (2 - k) * w; ++j) mean[k] += passes[j].total;
    mean[k] /= double(w);
  }
  const double a = mean[2] - mean[1], b = mean[1] - mean[0];
  const double se = sigma * std::sqrt(2.0 / double(w));  // of a growth
  const double total = mean[2];
  if (!(total > 0)) {
    out.missing = 0;
    return out;
  }
  const bool measured = a > 0 && b > 4 * se;
  if (measured) {
    // At their upper bounds (2 standard errors): the rule stops late rather than early.
    out.ratio = std::min(kWarmupMaxRatio, std::pow((a + 2 * se) / (b - 2 * se), 1.0 / double(w)));
  } else if (out.ratio == 0) {
    // No growth above the noise ever: nothing bounces (or all is lost within a bounce).
    out.missing = std::abs(a + b) <= 2 * se ? 0.0 : 1.0;
    return out;
  }
  const double r = out.ratio, q = std::pow(r, double(w));
  const double missing = (std::max(a, 0.0) + 2 * se) * double(w) * std::pow(r, 2.0 * double(w) - 1) *
                         (1 - r) / ((1 - q) * (1 - q));
  out.missing = missing / (passes[n - 1].total + missing);  // of the limit
  return out;
}

uint64_t expectedCacheRays(const Scene& scene, const RadianceCacheSettings& settings) {
  const double cell = cellSize(scene, settings);
  // ~216 rays a cell in warm-up and direct samples, and the averaged passes' gathers.
  const double per_cell = 216.0 + double(settings.accumulate) * settings.rays_per_pass;
  return uint64_t(std::min(1e18, 2 * reflectingArea(scene, nullptr, nullptr) / (cell * cell) * per_cell));
}

Status RadianceCache::build(const Scene& scene, const RayTracer& tracer, const BakeSettings& bake,
                            const RadianceCacheSettings& settings,
                            std::unique_ptr<RadianceCache>* out) {
  std::unique_ptr<RadianceCache> cache(new RadianceCache());
  const float cell = cellSize(scene, settings);
  cache->inv_cell_ = 1.0f / cell;
  // Off the round numbers walls sit at, so a wall does not lie on a cell boundary and split
  // into two layers by rounding.
  cache->origin_ = scene.bounds.min - glm::vec3(0.5371f * cell);
  cache->stats_.cell_size = cell;

  // Area samples over every triangle that reflects light, both sides.
  std::vector<double> cdf;
  std::vector<uint32_t> tris;
  const double area = reflectingArea(scene, &cdf, &tris);
  if (tris.empty()) {
    *out = std::move(cache);
    return Status::ok();
  }
  const uint64_t samples = std::clamp<uint64_t>(
      uint64_t(std::ceil(double(settings.anchor_density) * area / (double(cell) * cell))), 1,
      kRadianceCacheMaxAreaSamples);
  const EmitterTable emitters(scene, tracer);
  std::unique_ptr<EnvironmentSampler> env;
  if (!scene.environment.empty()) env = std::make_unique<EnvironmentSampler>(scene.environment);
  BakeSettings light_settings = bake;
  light_settings.estimator = Estimator::kMis;  // the cache always samples lights, with MIS
  light_settings.cache = cache.get();          // each pass reads the previous one's values
  light_settings.cache_depth = 0;
  const auto context = [&](uint64_t* rays) {
    return PathContext{scene, tracer, emitters, 1e-7f * scene.scale(), light_settings,
                       !emitters.empty(), rays, env.get(), nullptr, false, nullptr};
  };

  struct Keyed {
    uint64_t key;
    uint64_t index;  // sample * 2 + side
    bool operator<(const Keyed& o) const { return key != o.key ? key < o.key : index < o.index; }
  };
  std::vector<Keyed> keyed(2 * samples);
  std::vector<Anchor> points(2 * samples);
  parallelFor(samples, 4096, [&](size_t begin, size_t end) {
    uint64_t unused = 0;
    const PathContext c = context(&unused);
    for (size_t i = begin; i != end; ++i) {
      Rng rng(mix64(settings.seed ^ 0x5ca1ab1eULL), i);
      const double target = double(rng.next()) * area;
      const uint32_t t = tris[pickFromCdf(cdf, target)];
      float u = rng.next(), v = rng.next();
      if (u + v > 1.0f) {
        u = 1.0f - u;
        v = 1.0f - v;
      }
      const glm::uvec3& tri = scene.triangles[t];
      const glm::vec3 x = (1.0f - u - v) * scene.vertices[tri.x] + u * scene.vertices[tri.y] +
                          v * scene.vertices[tri.z];
      for (int side = 0; side < 2; ++side) {
        const glm::vec3 ns = side == 0 ? scene.normals[t] : -scene.normals[t];
        keyed[2 * i + size_t(side)] = {cache->key(x, ns), 2 * i + uint64_t(side)};
        points[2 * i + size_t(side)] = {x + offsetAt(c, x) * ns, ns};
      }
    }
  });
  std::sort(keyed.begin(), keyed.end());
  // A key's samples split into groups that see each other: a cell straddling a thin wall (the
  // floor on both sides of it, same position cell and normal bin) would otherwise light the
  // dark side with the lit side's radiance (the bundled two rooms: 48% RMS end to end against
  // 3.6% without the cache). Each group is a cell of its own, with the key; a lookup in a key
  // of several picks the first group whose representative (its first sample) it sees.
  std::vector<std::pair<size_t, size_t>> ranges;  // per key: [begin, end) in keyed
  for (size_t i = 0; i < keyed.size();) {
    size_t j = i;
    while (j < keyed.size() && keyed[j].key == keyed[i].key) ++j;
    ranges.push_back({i, j});
    i = j;
  }
  const float lift = kRepresentativeLift * cell;
  std::vector<std::vector<std::vector<Anchor>>> groups(ranges.size());
  parallelFor(ranges.size(), 256, [&](size_t begin, size_t end) {
    for (size_t r = begin; r != end; ++r) {
      auto& g = groups[r];
      for (size_t j = ranges[r].first; j < ranges[r].second; ++j) {
        const Anchor& a = points[keyed[j].index];
        size_t k = 0;
        while (k < g.size() && !mutuallyVisible(tracer, a, g[k][0], lift)) ++k;
        if (k == g.size()) g.emplace_back();
        if (g[k].size() < settings.anchors) g[k].push_back(a);
      }
    }
  });
  // A key whose one group is cut by a surface within its cell (a thin wall whose other side
  // drew no sample) is checked too: rays from its representative along the surface, a cell
  // long, four ways.
  std::vector<uint8_t> cut(ranges.size(), 0);
  parallelFor(ranges.size(), 256, [&](size_t begin, size_t end) {
    for (size_t r = begin; r != end; ++r) {
      if (groups[r].size() > 1) {
        cut[r] = 1;
        continue;
      }
      const Anchor& a = groups[r][0][0];
      const glm::vec3 t1 = glm::normalize(std::abs(a.ns.x) > 0.9f ? glm::cross(a.ns, glm::vec3(0, 1, 0))
                                                                 : glm::cross(a.ns, glm::vec3(1, 0, 0)));
      const glm::vec3 t2 = glm::cross(a.ns, t1);
      for (const glm::vec3& d : {t1, -t1, t2, -t2}) {
        Hit hit;
        if (tracer.intersect(a.p + lift * a.ns, d, 0.0f, cell, &hit)) cut[r] = 1;
      }
    }
  });
  std::vector<uint32_t> first;  // per cell: its first anchor in `anchors`
  std::vector<Anchor> anchors;
  for (size_t r = 0; r < ranges.size(); ++r)
    for (size_t k = 0; k < groups[r].size(); ++k) {
      cache->keys_.push_back(keyed[ranges[r].first].key);
      cache->groups_.push_back(k == 0 ? uint32_t(groups[r].size()) : 0u);
      cache->checked_.push_back(k == 0 ? cut[r] : 0);
      cache->representative_.push_back(groups[r][k][0]);
      first.push_back(uint32_t(anchors.size()));
      anchors.insert(anchors.end(), groups[r][k].begin(), groups[r][k].end());
    }
  first.push_back(uint32_t(anchors.size()));
  groups = {};
  ranges = {};
  cache->lift_ = lift;
  cache->tracer_ = &tracer;
  keyed = {};
  points = {};
  cache->index();
  const size_t cells = cache->keys_.size();
  cache->stats_.cells = cells;
  cache->stats_.anchors = anchors.size();

  // The passes.
  uint64_t rays_before = 0;  // per cell, over the passes so far: where each pass's anchors start
  double direct_n = 0;       // direct-light samples per cell so far
  std::vector<glm::dvec3> direct_sum(cells, glm::dvec3(0.0)), rest_sum(cells, glm::dvec3(0.0));
  std::vector<glm::vec3> pass_rest(cells, glm::vec3(0.0f));
  // The settled warm-up passes' mean rest: the averaged passes' first input.
  std::vector<glm::dvec3> settled_sum(cells, glm::dvec3(0.0));
  uint32_t settled_passes = 0;
  cache->direct_.assign(cells, glm::vec3(0.0f));
  cache->rest_.assign(cells, glm::vec3(0.0f));
  std::atomic<uint64_t> rays{0}, reads{0}, misses{0}, continued{0};
  std::vector<WarmupPass> warmup;
  WarmupTail tail;
  size_t settled = 0;  // the pass after which the total's tail was first below `tail`
  bool accumulating = false;
  uint32_t accumulated = 0;
  for (uint32_t pass = 0;; ++pass) {
    // Warm-up passes carry the bounces with one ray a cell; the direct light, which does not
    // change from pass to pass, is sampled in the first `warmup_direct` and in every averaged
    // pass.
    const uint32_t rays_per_pass =
        std::max<uint32_t>(1, accumulating ? settings.rays_per_pass : settings.warmup_rays);
    const bool sample_direct = accumulating || direct_n < settings.warmup_direct;
    parallelFor(cells, 64, [&](size_t begin, size_t end) {
      uint64_t local = 0, local_reads = 0, local_misses = 0, local_continued = 0;
      const PathContext c = context(&local);
      for (size_t ci = begin; ci != end; ++ci) {
        Rng rng(mix64(settings.seed * 0x9e3779b97f4a7c15ULL + pass), ci);
        const SampleDims dims(false, nullptr, 0, rng);
        const uint32_t count = first[ci + 1] - first[ci];
        glm::vec3 direct(0.0f), rest(0.0f);
        for (uint32_t r = 0; r < rays_per_pass; ++r) {
          const Anchor& a = anchors[first[ci] + (rays_before + r) % count];
          // Direct light: light samples and the cosine ray's hits on lights, combined by MIS
          // (a light sample alone has an unbounded tail near an emitter's edge).
          if (sample_direct)
            addDirectLight(c, a.p, a.ns, dims, kDimBounce, true, glm::vec3(1.0f), &direct, false);
          // The gather: the path reads the cache at its first hit, and where a read fails,
          // at each vertex after (path.h); only the bounce cap loses light. Before the reads
          // went on, 15% of shared zdm2's failed and the cache came out 10.7% RMS dark end
          // to end (RadianceCache.AClutteredFurnaceLosesNoLightWhereReadsFail).
          const glm::vec3 dir = cosineHemisphere(rng.next(), rng.next(), a.ns);
          const float pdf = std::max(0.0f, glm::dot(dir, a.ns)) * kInvPiF;
          glm::vec3 first_emission;
          CacheGather g;
          const glm::vec3 l = incomingRadiance(c, a.p, dir, pdf, dims, &first_emission, &g);
          // x pi: radiance from cosine-sampled directions averages to irradiance / pi.
          if (sample_direct) direct += first_emission * float(kPi);
          rest += l * float(kPi);
          local_reads += g.reads;
          local_continued += g.continued;
          local_misses += g.lost;
        }
        direct_sum[ci] += glm::dvec3(direct);
        pass_rest[ci] = rest / float(rays_per_pass);
      }
      rays += local;
      reads += local_reads;
      misses += local_misses;
      continued += local_continued;
    });
    // The next pass's input: direct averaged over all passes, rest from this pass (warm-up)
    // or averaged over the accumulation passes.
    if (accumulating) ++accumulated;
    double total = 0, split = 0;
    rays_before += rays_per_pass;
    if (sample_direct) direct_n += rays_per_pass;
    for (size_t ci = 0; ci < cells; ++ci) {
      cache->direct_[ci] = glm::vec3(direct_sum[ci] / direct_n);
      if (accumulating) {
        rest_sum[ci] += glm::dvec3(pass_rest[ci]);
        cache->rest_[ci] = glm::vec3(rest_sum[ci] / double(accumulated));
      } else {
        cache->rest_[ci] = pass_rest[ci];
      }
      const double l = double(luminance(pass_rest[ci].x, pass_rest[ci].y, pass_rest[ci].z));
      total += l;
      split += (ci & 1) ? -l : l;
    }
    if (accumulating) {
      if (accumulated >= settings.accumulate) break;
      continue;
    }
    warmup.push_back({total, split});
    // Warm-up ends kSlowRegion times the passes after which the bounces still missing (their
    // upper estimate from the passes' own decay) were first below `tail` of the total, or at
    // the pass cap.
    tail = warmupTail(warmup, tail);
    cache->stats_.tail_estimate = float(tail.missing);
    if (settled == 0 && warmup.size() >= 12 && tail.missing <= double(settings.tail))
      settled = warmup.size();
    const bool converged = warmup.size() >= settings.max_passes ||
                           (settled > 0 && warmup.size() >= kSlowRegion * settled &&
                            settled_passes >= kSettledPasses);
    if (settled > 0 && warmup.size() > settled) {
      for (size_t ci = 0; ci < cells; ++ci) settled_sum[ci] += glm::dvec3(pass_rest[ci]);
      ++settled_passes;
    }
    if (converged) {
      accumulating = settings.accumulate > 0;
      if (!accumulating) break;
      // The averaged passes start from the settled warm-up's mean, not its last pass: one ray
      // a cell, whose noise the first averaged pass would carry into every pass after it.
      if (settled_passes > 0)
        for (size_t ci = 0; ci < cells; ++ci) cache->rest_[ci] = glm::vec3(settled_sum[ci] / double(settled_passes));
    }
  }
  cache->stats_.passes = warmup.size() + accumulated;
  cache->stats_.rays = rays.load();
  const auto share = [&](uint64_t n) { return reads.load() > 0 ? float(double(n) / double(reads.load())) : 0.0f; };
  cache->stats_.lost_reads = share(misses.load());
  cache->stats_.continued_reads = share(continued.load());
  *out = std::move(cache);
  return Status::ok();
}

}  // namespace probebake
