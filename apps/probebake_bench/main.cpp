// SPDX-License-Identifier: AGPL-3.0-or-later
// probebake_bench: the bake's ray rate against raw Embree rtcIntersect1 on the same scene,
// the same probes and the same thread count, measured in one run (a ratio, not a time).
//
//   probebake_bench scene.gltf [--threads N] [--samples N] [--spacing S] [--repeat R]
//   probebake_bench --cells [--sizes 10000 100000 1000000]
//
// Prints one line per thread count: bake Mrays/s (all rays: paths, shadow rays); two raw
// Embree baselines, each with nothing else around the calls: rtcIntersect1 in uniform random
// directions from the probes (and the share of them that hit), and the bake's own rays,
// recorded and traced again (rtcIntersect1 / rtcOccluded1 as the bake called them); the
// bake's rate over each; and for threads > 1 the speedup of the bake over one thread.
#include <CLI/CLI.hpp>

#include "core/parallel.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "bake/bake.h"
#include "bake/radiance_cache.h"
#include "core/memory_budget.h"
#include "import/gltf_import.h"
#include "placement/placement.h"

namespace probebake {
int runCellsBench(const std::vector<size_t>& sizes);
}

int main(int argc, char** argv) {
  using namespace probebake;
  using Clock = std::chrono::steady_clock;
  CLI::App app{"Ray rate of the bake against raw Embree on the same scene and threads."};
  std::string scene_path;
  std::vector<int> threads = {1, 2};
  BakeSettings bake;
  bake.samples = 512;
  GridSettings grid;
  int repeat = 3;
  app.add_option("scene", scene_path, "glTF scene");
  app.add_option("--threads", threads, "thread counts to measure")->default_val(threads);
  app.add_option("--samples", bake.samples, "paths per probe")->default_val(bake.samples);
  app.add_option("--spacing", grid.spacing, "grid spacing (default: extent / 8)");
  app.add_option("--repeat", repeat, "repetitions; the best is kept")->default_val(repeat);
  bool with_cache = false;
  app.add_flag("--radiance-cache", with_cache,
               "bake with the radiance cache after one bounce (its build's rays and time count)");
  bool fixed = false;
  app.add_flag("--fixed", fixed, "exactly --samples paths per probe (default: the noise target)");
  std::vector<float> sky;
  app.add_option("--sky", sky, "uniform sky radiance R G B (default: the scene's, black)")->expected(3);
  bool bake_only = false;
  app.add_flag("--bake-only", bake_only, "only the bake, no baselines (to run under perf)");
  bool cells_bench = false;
  std::vector<size_t> sizes = {10000, 100000, 1000000};
  app.add_flag("--cells", cells_bench,
               "instead: tetrahedralization time/memory and query cost for --sizes probes");
  app.add_option("--sizes", sizes, "probe counts for --cells")->default_val(sizes);
  std::string embree_quality = "auto";
  int compact = -1;
  app.add_option("--embree", embree_quality, "BVH build quality: auto, low, medium, high")
      ->check(CLI::IsMember({"auto", "low", "medium", "high"}));
  app.add_option("--compact", compact, "compact BVH nodes: -1 auto, 0 off, 1 on")->check(CLI::Range(-1, 1));
  CLI11_PARSE(app, argc, argv);
  BvhOptions bvh;
  bvh.quality = embree_quality == "low"      ? BvhOptions::Quality::kLow
                : embree_quality == "medium" ? BvhOptions::Quality::kMedium
                : embree_quality == "high"   ? BvhOptions::Quality::kHigh
                                             : BvhOptions::Quality::kAuto;
  bvh.compact = compact;
  if (cells_bench) return runCellsBench(sizes);
  if (fixed) bake.target_error = 0;
  if (scene_path.empty()) {
    std::fprintf(stderr, "error: a scene is required (or --cells)\n");
    return 64;
  }

  Reporter quiet(Reporter::Mode::kQuiet);
  Scene scene;
  Status s = importGltf(scene_path, {}, quiet, &scene);
  if (sky.size() == 3) scene.sky = {sky[0], sky[1], sky[2]};
  std::vector<glm::vec3> probes;
  if (s.isOk()) s = placeGrid(scene.bounds, grid, &probes, nullptr);
  std::unique_ptr<RayTracer> tracer;
  const auto build_start = Clock::now();
  if (s.isOk()) s = RayTracer::build(scene, &tracer, bvh);
  const double build_seconds = std::chrono::duration<double>(Clock::now() - build_start).count();
  const double peak_gb = double(peakResidentBytes()) * 1e-9;
  if (!s.isOk()) {
    std::fprintf(stderr, "error: %s\n", s.message().c_str());
    return 65;
  }
  std::printf("scene %s: %zu triangles, %zu probes, %u samples/probe; BVH (%s, compact %d) built "
              "in %.2f s, peak %.2f GB\n", scene_path.c_str(), scene.triangles.size(), probes.size(),
              bake.samples, embree_quality.c_str(), compact, build_seconds, peak_gb);
  std::printf("threads  bake_Mrays/s  random_Mrays/s  bake/random  random_hit%%  same_rays_Mrays/s  "
              "bake/same  bake_speedup_vs_1\n");
  double one_thread_rate = 0;
  for (int t : threads) {
    const ThreadLimit limit(t);
    double best_bake = 0, best_raw = 0, best_same = 0, hit_share = 0;
    auto bakeOnce = [&](uint64_t* rays) {
      std::unique_ptr<RadianceCache> cache;
      BakeSettings b = bake;
      if (with_cache) {
        (void)RadianceCache::build(scene, *tracer, bake, RadianceCacheSettings{}, &cache);
        b.cache = cache.get();
        *rays += cache->stats().rays;
      }
      std::vector<ProbeBake> out;
      uint64_t probe_rays = 0;
      (void)bakeProbes(scene, *tracer, probes, b, quiet, &out, &probe_rays);
      *rays += probe_rays;
    };
    for (int r = 0; r < repeat; ++r) {
      uint64_t rays = 0;
      auto t0 = Clock::now();
      bakeOnce(&rays);
      const double bake_s = std::chrono::duration<double>(Clock::now() - t0).count();
      best_bake = std::max(best_bake, double(rays) / bake_s);
      if (bake_only) continue;
      // Baseline 1: as many rays as the bake traced, in uniform random directions from the
      // probes (cheap where probes see the sky or stand outside the walls).
      const uint32_t per_probe = uint32_t(std::max<uint64_t>(1, rays / probes.size()));
      t0 = Clock::now();
      const uint64_t hits = tracer->rawIntersect(probes, per_probe, uint64_t(r));
      const double raw_s = std::chrono::duration<double>(Clock::now() - t0).count();
      best_raw = std::max(best_raw, double(per_probe) * double(probes.size()) / raw_s);
      hit_share = double(hits) / (double(per_probe) * double(probes.size()));
      // Baseline 2: the bake's own rays, recorded from a second (identical) bake and traced
      // again with nothing else: what Embree alone needs for the bake's work.
      uint64_t again = 0;
      tracer->startRecording();
      bakeOnce(&again);
      tracer->stopRecording();
      uint64_t replayed = 0;
      t0 = Clock::now();
      (void)tracer->replayRecorded(&replayed);
      const double same_s = std::chrono::duration<double>(Clock::now() - t0).count();
      // The bake's rate counts the same rays (its counter includes refused, untraced rays).
      best_same = std::max(best_same, double(rays) / same_s);
    }
    if (t == 1) one_thread_rate = best_bake;
    std::printf("%7d  %12.2f  %14.2f  %11.3f  %11.1f  %17.2f  %9.3f  %17s\n", t, best_bake * 1e-6,
                best_raw * 1e-6, best_bake / best_raw, 100 * hit_share, best_same * 1e-6,
                best_bake / best_same,
                one_thread_rate > 0 && t > 1
                    ? std::to_string(best_bake / one_thread_rate).substr(0, 5).c_str()
                    : "-");
  }
  return 0;
}
