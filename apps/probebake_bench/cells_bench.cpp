// SPDX-License-Identifier: AGPL-3.0-or-later
// probebake_bench --cells: tetrahedralization time and memory for 10k / 100k / 1M probes, and
// the run-time query cost with a coherent hint and from a cold start.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "cells/tetrahedralize.h"
#include "probebake/interpolation.h"

namespace probebake {

int runCellsBench(const std::vector<size_t>& sizes) {
  using Clock = std::chrono::steady_clock;
  std::printf("probes   kind    build_s  raw_tetgen_s  build/raw  child_peak_MiB  tetrahedra  coherent_ns/query  cold_ns/query  "
              "cold_steps  grid_build_s  grid_cold_ns/query  grid_cold_steps\n");
  for (size_t n : sizes) {
    for (int kind = 0; kind < 2; ++kind) {  // 0: uniform random, 1: jittered grid
      std::mt19937 rng{uint32_t(n)};
      std::uniform_real_distribution<float> u(0.0f, 1.0f);
      std::vector<glm::vec3> p;
      if (kind == 0) {
        for (size_t i = 0; i < n; ++i) p.push_back({u(rng), u(rng), u(rng)});
      } else {
        const int side = int(std::round(std::cbrt(double(n))));
        for (int k = 0; k < side; ++k)
          for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i)
              p.push_back(glm::vec3(float(i), float(j), float(k)) / float(side));
      }
      Cells cells;
      CellReport report;
      const auto t0 = Clock::now();
      const Status s = buildCells(p, &cells, &report);
      const double build = std::chrono::duration<double>(Clock::now() - t0).count();
      if (!s.isOk()) {
        std::printf("%zu: %s\n", n, s.message().c_str());
        continue;
      }
      // TetGen alone on the same points, in this process, right after (same machine state).
      size_t raw_tets = 0;
      const auto t_raw = Clock::now();
      if (!rawTetgen(p, &raw_tets).isOk()) std::printf("%zu: raw TetGen failed\n", n);
      const double raw = std::chrono::duration<double>(Clock::now() - t_raw).count();
      rusage ru{};
      getrusage(RUSAGE_CHILDREN, &ru);  // peak of any TetGen child so far (KiB)
      ProbeFile f;
      for (const auto& q : p) f.positions.push_back({q.x, q.y, q.z});
      f.radiance_sh.assign(p.size(), ShRgb{});
      f.stats.assign(p.size(), ProbeStats{});
      f.cells = std::move(cells);
      ProbeInterpolator interp(f);
      // Coherent: a point moving in small steps, hint = last cell. Cold: random points, no hint.
      const int queries = 100000;
      int32_t hint = -1;
      double sink = 0;
      auto t1 = Clock::now();
      for (int q = 0; q < queries; ++q) {
        const float t = float(q) / queries;
        const CellWeights w = interp.locate({0.1f + 0.8f * t, 0.5f + 0.3f * std::sin(20 * t), 0.5f}, hint);
        hint = w.cell;
        sink += w.weights[0];
      }
      const double coherent = std::chrono::duration<double>(Clock::now() - t1).count() / queries * 1e9;
      // Cold: random points, no hint (from cell 0), then from the hint grid built at load.
      auto cold = [&](int count, double* mean_steps) {
        uint64_t steps = 0;
        const auto start = Clock::now();
        for (int q = 0; q < count; ++q) {
          const CellWeights w = interp.locate({0.05f + 0.9f * u(rng), 0.05f + 0.9f * u(rng), 0.05f + 0.9f * u(rng)});
          steps += w.steps;
          sink += w.weights[0];
        }
        *mean_steps = double(steps) / count;
        return std::chrono::duration<double>(Clock::now() - start).count() / count * 1e9;
      };
      double cold_steps = 0, grid_steps = 0;
      const double cold_ns = cold(2000, &cold_steps);
      t1 = Clock::now();
      interp.buildHintGrid();
      const double grid_build = std::chrono::duration<double>(Clock::now() - t1).count();
      const double grid_ns = cold(100000, &grid_steps);
      std::printf("%7zu  %-6s  %7.2f  %12.2f  %9.2f  %14.0f  %10zu  %17.0f  %13.0f  %10.0f  %12.3f  %18.0f  %15.2f%s\n",
                  p.size(), kind == 0 ? "random" : "grid", build, raw, build / raw,
                  double(ru.ru_maxrss) / 1024.0,
                  f.cells.vertices.size(), coherent, cold_ns, cold_steps, grid_build, grid_ns,
                  grid_steps, sink < -1 ? " " : "");
    }
  }
  return 0;
}

}  // namespace probebake
