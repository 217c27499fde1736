// SPDX-License-Identifier: AGPL-3.0-or-later
#include "evaluate/end_to_end.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "bake/sh_order.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "output/godot_bsp.h"
#include "placement/validity.h"
#include "probebake/interpolation.h"
#include "probebake/irradiance_difference.h"
#include "probebake/sh.h"

namespace probebake {
namespace {

constexpr uint64_t kHeldOutSeed = 0x5EE0E7A1ull;  // apart from checkpoints and probe streams
constexpr float kMinClearance = 0.02f;           // of the scene's size
constexpr float kEdgeWeight = 0.05f;             // probes lighter than this do not count
constexpr double kOrderError = 0.01;             // the points' own order choice (sh_order.h)
constexpr uint64_t kStandingSeed = 0x57A4D1C6ull;  // the standing band's own stream
constexpr float kStandingNormalY = 0.7071f;       // within 45 degrees of +Y

std::array<float, 3> arr(const glm::vec3& v) { return {v.x, v.y, v.z}; }

// Distance to the nearest surface along the evaluation normals (infinite in open space).
float clearance(const RayTracer& tracer, const glm::vec3& p) {
  float nearest = INFINITY;
  for (const glm::vec3& d : evaluationNormals()) {
    Hit hit;
    if (tracer.intersect(p, d, 0.0f, INFINITY, &hit)) nearest = std::min(nearest, hit.t);
  }
  return nearest;
}

// Where direct light comes from, for the causes: punctual lights (not directional) and the
// emissive triangles as centroid and radius; and up to 16 points whose visibility from a
// point tells a shadow edge (the positional lights, then the brightest emitters' centroids).
struct LightSites {
  std::vector<glm::vec4> spheres;  // xyz centre, w radius
  std::vector<glm::vec3> probes;   // visibility sample points
  std::vector<glm::vec3> directions;  // directional lights: the way towards the light

  explicit LightSites(const Scene& scene) {
    for (const auto& l : scene.lights) {
      if (l.type == PunctualLight::Type::kDirectional) {
        directions.push_back(-l.direction);
      } else {
        spheres.push_back(glm::vec4(l.position, 0.0f));
        probes.push_back(l.position);
      }
    }
    std::vector<std::pair<float, glm::vec3>> emitters;
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
      const Material& m = scene.materials[scene.triangle_material[t]];
      if (!m.emits()) continue;
      const glm::uvec3 tri = scene.triangles[t];
      const glm::vec3 a = scene.vertices[tri.x], b = scene.vertices[tri.y], c = scene.vertices[tri.z];
      const glm::vec3 centre = (a + b + c) / 3.0f;
      const float r = std::max({glm::length(a - centre), glm::length(b - centre),
                                glm::length(c - centre)});
      spheres.push_back(glm::vec4(centre, r));
      const float power = 0.5f * glm::length(glm::cross(b - a, c - a)) *
                          glm::dot(m.emission, glm::vec3(1.0f));
      emitters.push_back({power, centre});
    }
    std::stable_sort(emitters.begin(), emitters.end(),
                     [](const auto& x, const auto& y) { return x.first > y.first; });
    for (size_t i = 0; i < emitters.size() && probes.size() < 16; ++i)
      probes.push_back(emitters[i].second);
  }

  float distance(const glm::vec3& p) const {
    float d = INFINITY;
    for (const auto& s : spheres) d = std::min(d, std::max(0.0f, glm::length(p - glm::vec3(s)) - s.w));
    return d;
  }

  // Which of the sample points and directional lights `p` sees, as bits.
  uint32_t seen(const RayTracer& tracer, const glm::vec3& p, float far) const {
    uint32_t bits = 0, bit = 1;
    for (const glm::vec3& q : probes) {
      const glm::vec3 d = q - p;
      const float len = glm::length(d);
      if (len > 0 && !tracer.occluded(p, d / len, 0.0f, len * 0.999f)) bits |= bit;
      bit <<= 1;
    }
    for (const glm::vec3& d : directions) {
      if (bit == 0) break;
      if (!tracer.occluded(p, d, 0.0f, far)) bits |= bit;
      bit <<= 1;
    }
    return bits;
  }
};

// E at the evaluation normals of probe 0 of `f`, through its full encoding.
std::vector<glm::vec3> irradianceAt(const ProbeFile& f) {
  std::vector<glm::vec3> e;
  for (const glm::vec3& n : evaluationNormals()) {
    const auto v = probeIrradiance(f, 0, n.x, n.y, n.z);
    e.push_back({v[0], v[1], v[2]});
  }
  return e;
}

// E at the evaluation normals through the file, as the run time reads it, at weights w.
std::vector<glm::vec3> irradianceAt(const ProbeInterpolator& interp, const CellWeights& w) {
  std::vector<glm::vec3> e;
  for (const glm::vec3& n : evaluationNormals()) {
    const auto v = interp.irradiance(w, {n.x, n.y, n.z});
    e.push_back({v[0], v[1], v[2]});
  }
  return e;
}

double rmsOf(const std::vector<glm::vec3>& v, double scale) {
  double s = 0;
  for (const auto& x : v) s += glm::dot(glm::dvec3(x), glm::dvec3(x));
  return std::sqrt(s / double(3 * v.size())) / scale;
}

// The weights restricted to the probes marked in `use`, renormalized.
CellWeights restricted(CellWeights w, const std::vector<bool>& use) {
  double total = 0;
  for (uint32_t k = 0; k < w.count; ++k) total += use[k] ? w.weights[k] : 0.0;
  for (uint32_t k = 0; k < w.count; ++k) w.weights[k] = use[k] ? float(w.weights[k] / total) : 0.0f;
  return w;
}

// How a reader finds a point's probes and weights: probebake's walk (`godot` null), or
// Godot's capture.
struct GodotReading {
  std::vector<GodotBspNode> bsp;
  GodotBounds bounds;
};

CellWeights locateFor(const ProbeInterpolator& interp, const ProbeFile& file, const GodotReading* godot,
                      const glm::vec3& p) {
  CellWeights w = interp.locate(arr(p));
  if (!godot) return w;
  CellWeights g;
  g.inside = w.inside;  // the hull's inside, for the causes
  g.point = w.point;
  if (godotCapture(godot->bsp, godot->bounds, file.positions, file.cells.vertices, arr(p), &g.probes, &g.weights))
    g.count = 4;
  return g;
}

// One point: the terms of its error, and what it is near.
PointError measurePoint(const Scene& scene, const RayTracer& tracer, const ProbeFile& file,
                        const ProbeInterpolator& interp, const GodotReading* godot,
                        const LightSites& sites, const glm::vec3& p, const ProbeBake& direct,
                        double floor) {
  PointError e;
  e.at = p;
  const std::vector<glm::vec3>& exact = direct.irradiance;
  e.peak = peakIrradiance(exact);
  const double peak = std::max(e.peak, floor);
  const CellWeights w = locateFor(interp, file, godot, p);
  e.inside = w.inside;
  std::vector<bool> visible(w.count);
  bool any_visible = false;
  double spacing = 0;
  for (uint32_t k = 0; k < w.count; ++k) {
    const auto& q = file.positions[w.probes[k]];
    const glm::vec3 d = glm::vec3(q[0], q[1], q[2]) - p;
    const float len = glm::length(d);
    spacing += len;
    visible[k] = !(len > 0) || !tracer.occluded(p, d / len, 0.0f, len * 0.999f);
    any_visible = any_visible || (visible[k] && w.weights[k] > 0);
  }
  e.spacing = w.count ? float(spacing / w.count) : 0.0f;
  const std::vector<glm::vec3> e_file = irradianceAt(interp, w);
  // The point's own encoding, as the file would store a probe there: L2, the order the bake
  // would pick (a file with higher bands), the exact punctual lobes (a file with them).
  ProbeFile own;
  own.radiance_sh = {direct.radiance_sh};
  const bool lobes = !file.lobes.empty();
  if (!file.sh_high.empty()) {
    own.sh_order = {chooseShOrder(direct, evaluationNormals(), ShOrderMode::kAuto, kOrderError, lobes)};
    own.sh_high = {direct.high};
    truncateHighBands(own.sh_order[0], &own.sh_high[0]);
  }
  if (lobes) {
    own.lobes = direct.lobes;
    own.lobe_begin = {0, uint32_t(own.lobes.size())};
  }
  const std::vector<glm::vec3> e_l2 = irradianceAt(own);
  const std::vector<glm::vec3> e_vis = any_visible ? irradianceAt(interp, restricted(w, visible)) : e_l2;
  const size_t n = exact.size();
  std::vector<glm::vec3> total(n), representation(n), interpolation(n), leak(n);
  for (size_t i = 0; i < n; ++i) {
    total[i] = e_file[i] - exact[i];
    representation[i] = e_l2[i] - exact[i];
    interpolation[i] = e_vis[i] - e_l2[i];
    leak[i] = e_file[i] - e_vis[i];
    for (int c = 0; c < 3; ++c) e.max = std::max(e.max, std::abs(double(total[i][c])) / peak);
  }
  e.rms = rmsOf(total, peak);
  e.representation = rmsOf(representation, peak);
  e.interpolation = rmsOf(interpolation, peak);
  e.leak = rmsOf(leak, peak);
  e.reference_noise = rmsOf(direct.irradiance_stderr, peak);
  double noise = 0;
  for (uint32_t k = 0; k < w.count; ++k) {
    const double se = double(file.stats.empty() ? 0.0f : file.stats[w.probes[k]].irradiance_error) *
                      peakAxisIrradiance(file.radiance_sh[w.probes[k]]);
    noise += double(w.weights[k]) * w.weights[k] * se * se;
  }
  e.noise = std::sqrt(noise) / peak;

  e.clearance = clearance(tracer, p);
  e.near_wall = e.clearance < 0.5f * e.spacing;
  e.near_emitter = sites.distance(p) < e.spacing;
  const float far = 4.0f * scene.scale();
  const uint32_t here = sites.seen(tracer, p, far);
  for (uint32_t k = 0; k < w.count && !e.shadow_edge; ++k) {
    if (w.weights[k] < kEdgeWeight) continue;
    const auto& q = file.positions[w.probes[k]];
    e.shadow_edge = sites.seen(tracer, glm::vec3(q[0], q[1], q[2]), far) != here;
  }
  const double largest = std::max({e.representation, e.interpolation, e.leak});
  e.exact = exact;
  e.exact_stderr = direct.irradiance_stderr;
  e.file = e_file;
  // At a probe's own position it reads that probe alone: what is left beside the encoding is
  // the two estimates' noise, the probe's and the truth's, not interpolation.
  bool on_probe = false;
  for (uint32_t k = 0; k < w.count; ++k) {
    const auto& q = file.positions[w.probes[k]];
    on_probe = on_probe || (w.weights[k] == 1.0f && glm::vec3(q[0], q[1], q[2]) == p);
  }
  e.cause = largest == e.leak               ? "leak"
            : largest == e.representation   ? "representation"
            : on_probe                      ? "noise, at a probe"
                                            : "interpolation";
  if (!e.inside) e.cause += ", outside the hull";
  if (e.shadow_edge) e.cause += ", shadow edge";
  if (e.near_emitter) e.cause += ", near an emitter";
  if (e.near_wall) e.cause += ", near a wall";
  return e;
}

}  // namespace

const std::vector<glm::vec3>& evaluationNormals() {
  static const std::vector<glm::vec3> normals = [] {
    std::vector<glm::vec3> n = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int a = 0; a < 3; ++a)  // edges: two non-zero components
      for (int sa : {1, -1})
        for (int sb : {1, -1}) {
          glm::vec3 v(0.0f);
          v[a] = float(sa);
          v[(a + 1) % 3] = float(sb);
          n.push_back(glm::normalize(v));
        }
    for (int sx : {1, -1})
      for (int sy : {1, -1})
        for (int sz : {1, -1}) n.push_back(glm::normalize(glm::vec3(sx, sy, sz)));
    return n;
  }();
  return normals;
}

std::vector<glm::vec3> heldOutPoints(const Scene& scene, const RayTracer& tracer, size_t n,
                                     uint64_t seed) {
  std::vector<glm::vec3> out;
  const float min_clearance = kMinClearance * scene.scale();
  for (const glm::vec3& p : checkpointPositions(scene, tracer, 4 * n, seed ^ kHeldOutSeed)) {
    if (out.size() == n) break;
    if (clearance(tracer, p) >= min_clearance) out.push_back(p);
  }
  return out;
}

std::vector<glm::vec3> standingPoints(const Scene& scene, const RayTracer& tracer, size_t n,
                                      uint64_t seed) {
  std::vector<glm::vec3> out;
  const Bounds space = scene.space();
  if (n == 0 || space.empty) return out;
  // Upward-facing triangles (the face a probe can stand above: the front, or either of a
  // double-sided material), by area.
  std::vector<uint32_t> up;
  std::vector<double> cdf;
  double total = 0;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    const glm::uvec3& tri = scene.triangles[t];
    const glm::vec3 a = scene.vertices[tri.x], b = scene.vertices[tri.y], c = scene.vertices[tri.z];
    const glm::vec3 cross = glm::cross(b - a, c - a);
    const float len = glm::length(cross);
    if (!(len > 0)) continue;
    const float ny = cross.y / len;
    const bool two_sided = scene.materials[scene.triangle_material[t]].double_sided;
    if (!(ny >= kStandingNormalY || (two_sided && -ny >= kStandingNormalY))) continue;
    total += 0.5 * double(len);
    up.push_back(t);
    cdf.push_back(total);
  }
  if (up.empty()) return out;
  Rng rng = probeStream(seed ^ kStandingSeed, 0);
  for (size_t tries = 0; out.size() < n && tries < 40 * n; ++tries) {
    const double pick = double(rng.next()) * total;
    const size_t k = size_t(std::lower_bound(cdf.begin(), cdf.end(), pick) - cdf.begin());
    const glm::uvec3& tri = scene.triangles[up[std::min(k, up.size() - 1)]];
    float u = rng.next(), v = rng.next();
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const glm::vec3 a = scene.vertices[tri.x];
    const glm::vec3 s = a + u * (scene.vertices[tri.y] - a) + v * (scene.vertices[tri.z] - a);
    const float h = kStandingMin + (kStandingMax - kStandingMin) * rng.next();
    const glm::vec3 p = s + glm::vec3(0, h, 0);
    const bool inside = glm::all(glm::greaterThanEqual(p, space.min)) && glm::all(glm::lessThanEqual(p, space.max));
    if (!inside || tracer.occluded(s, glm::vec3(0, 1, 0), 1e-4f * scene.scale(), h)) continue;
    if (backfaceShare(scene, tracer, p, 64) < 0.25f) out.push_back(p);
  }
  return out;
}

Status evaluateEndToEnd(const Scene& scene, const RayTracer& tracer, const ProbeFile& file,
                        const std::vector<glm::vec3>& points, const BakeSettings& bake,
                        const EndToEndSettings& settings, EndToEndResult* out) {
  *out = EndToEndResult{};
  if (file.cells.vertices.empty())
    return {ErrorCode::kBadInput, "the probe file has no cells to interpolate in"};
  BakeSettings direct_bake = bake;
  direct_bake.target_error = 0;
  direct_bake.samples = settings.samples;
  direct_bake.seed = settings.seed ^ kHeldOutSeed;
  direct_bake.clamp = 0;
  direct_bake.probe_feedback = false;
  direct_bake.feedback = nullptr;
  direct_bake.cache = nullptr;  // the truth: full paths
  direct_bake.irradiance_normals = &evaluationNormals();
  direct_bake.high_bands = true;  // for the point's own encoding, and a probe made of it
  std::vector<ProbeBake> direct;
  Reporter quiet(Reporter::Mode::kQuiet);
  uint64_t rays = 0;
  PB_RETURN_IF_ERROR(bakeProbes(scene, tracer, points, direct_bake, quiet, &direct, &rays));
  measureEndToEnd(scene, tracer, file, points, std::move(direct), out, settings.reader);
  out->rays = rays;
  return Status::ok();
}

void measureEndToEnd(const Scene& scene, const RayTracer& tracer, const ProbeFile& file,
                     const std::vector<glm::vec3>& points, std::vector<ProbeBake> direct,
                     EndToEndResult* out, Reader reader) {
  *out = EndToEndResult{};

  // A dark point's error is relative to 5% of the median peak, as irradiance_difference.h
  // floors it, so the light that leaks into a dark room counts instead of dividing by 0.
  // (The median over the lit points: in a scene that is mostly dark it would be 0.)
  std::vector<double> lit;
  for (const auto& d : direct)
    if (const double peak = peakIrradiance(d.irradiance); peak > 0) lit.push_back(peak);
  std::sort(lit.begin(), lit.end());
  const double floor = lit.empty() ? 1.0 : 0.05 * lit[lit.size() / 2];
  out->floor = floor;
  ProbeInterpolator interp(file);
  interp.setVisibility(true);
  std::unique_ptr<GodotReading> godot;
  if (reader == Reader::kGodot && file.cells.dimension == 3) {
    godot = std::make_unique<GodotReading>();
    godot->bsp = buildGodotBsp(file.positions, file.cells.vertices);
    godot->bounds = godotBounds(file.positions, file.metadata);
  }
  const LightSites sites(scene);
  out->points.resize(points.size());
  parallelFor(points.size(), 4, [&](size_t begin, size_t end) {
    for (size_t i = begin; i != end; ++i)
      out->points[i] = measurePoint(scene, tracer, file, interp, godot.get(), sites, points[i], direct[i], floor);
  });
  // Totals in point order, so the sums do not depend on the threads. Every point has the same
  // number of values, so the RMS over all of them is the RMS of the points' RMS.
  double sq[4] = {};
  std::vector<double> point_rms, point_max;
  for (size_t i = 0; i < points.size(); ++i) {
    const PointError& e = out->points[i];
    const double terms[4] = {e.rms, e.representation, e.interpolation, e.leak};
    for (int j = 0; j < 4; ++j) sq[j] += terms[j] * terms[j];
    out->noise += e.noise * e.noise;
    out->reference_noise += e.reference_noise * e.reference_noise;
    out->max = std::max(out->max, e.max);
    out->outside_hull += !e.inside;
    point_rms.push_back(e.rms);
    point_max.push_back(e.max);
  }
  if (!points.empty()) {
    const double count = double(points.size());
    out->rms = std::sqrt(sq[0] / count);
    out->representation = std::sqrt(sq[1] / count);
    out->interpolation = std::sqrt(sq[2] / count);
    out->leak = std::sqrt(sq[3] / count);
    out->noise = std::sqrt(out->noise / double(points.size()));
    out->reference_noise = std::sqrt(out->reference_noise / double(points.size()));
  }
  out->point_rms = summarize(point_rms);
  out->point_max = summarize(point_max);
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return out->points[a].max > out->points[b].max;
  });
  order.resize(std::min<size_t>(order.size(), 10));
  out->worst = order;
  out->direct = std::move(direct);
}

ProbeFile readerView(const ProbeFile& file, Reader reader) {
  ProbeFile view = file;
  if (reader == Reader::kProbebake) return view;
  view.visibility = Visibility{};
  view.sh_order.clear();
  view.sh_high.clear();
  view.lobe_begin.clear();
  view.lobes.clear();
  view.punctual_sources.clear();
  view.lobe_source.clear();
  view.shadow_maps.clear();
  return view;
}

void summarizeBands(size_t first_standing, EndToEndResult* out) {
  std::array<std::vector<double>, 2> max;
  std::array<double, 2> sq{};
  for (size_t i = 0; i < out->points.size(); ++i) {
    PointError& e = out->points[i];
    e.band = i >= first_standing ? PointBand::kStanding : PointBand::kFreeAir;
    const size_t b = size_t(e.band);
    sq[b] += e.rms * e.rms;
    max[b].push_back(e.max);
  }
  for (size_t b = 0; b < 2; ++b) {
    out->bands[b].rms = max[b].empty() ? 0 : std::sqrt(sq[b] / double(max[b].size()));
    out->bands[b].point_max = summarize(max[b]);
  }
}

std::vector<glm::vec3> heldOutBands(const Scene& scene, const RayTracer& tracer, size_t free_air,
                                    size_t standing, uint64_t seed, size_t* first_standing) {
  std::vector<glm::vec3> points = heldOutPoints(scene, tracer, free_air, seed);
  *first_standing = points.size();
  for (const glm::vec3& p : standingPoints(scene, tracer, standing, seed)) points.push_back(p);
  return points;
}

SliceGrid endToEndSliceGrid(const Scene& scene, const RayTracer& tracer, float y, int columns) {
  SliceGrid g;
  g.y = y;
  const Bounds space = scene.space();
  const glm::vec3 lo = space.min, ext = space.extent();
  g.width = std::max(2, columns);
  g.height = std::max(2, int(std::lround(float(g.width) * ext.z / std::max(ext.x, 1e-30f))));
  g.height = std::min(g.height, 4 * g.width);
  g.index.assign(size_t(g.width) * size_t(g.height), -1);
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const glm::vec3 p(lo.x + ext.x * (float(c) + 0.5f) / float(g.width), y,
                        lo.z + ext.z * (float(r) + 0.5f) / float(g.height));
      if (backfaceShare(scene, tracer, p, 64) >= 0.25f) continue;
      g.index[size_t(r) * size_t(g.width) + size_t(c)] = int32_t(g.points.size());
      g.points.push_back(p);
    }
  return g;
}

Image endToEndSliceImage(const SliceGrid& grid, const EndToEndResult& result,
                         std::vector<std::pair<std::string, std::string>> attributes) {
  Image img;
  img.width = grid.width;
  img.height = grid.height;
  img.channels = {"R", "G", "B", "representation", "interpolation", "leak", "valid"};
  img.half.assign(img.channels.size(), true);
  img.pixels.assign(size_t(img.width) * size_t(img.height) * img.channels.size(), 0.0f);
  for (size_t px = 0; px < grid.index.size(); ++px) {
    if (grid.index[px] < 0) continue;
    const PointError& e = result.points[size_t(grid.index[px])];
    float* out = &img.pixels[px * img.channels.size()];
    out[0] = out[1] = out[2] = float(e.max);
    out[3] = float(e.representation);
    out[4] = float(e.interpolation);
    out[5] = float(e.leak);
    out[6] = 1.0f;
  }
  attributes.emplace_back("probebake:slice", "end-to-end error at y = " + std::to_string(grid.y) +
                                                 ", x across, z down (top row at the bounds' -z)");
  img.attributes = std::move(attributes);
  return img;
}

}  // namespace probebake
