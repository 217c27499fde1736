// SPDX-License-Identifier: MIT
// Run-time probe interpolation over a probe file's cells (standard library only, for
// engines): find the cell that holds a point by walking from a hint through the adjacency,
// weight its probes barycentrically, evaluate the SH.
//
// Outside the hull of a 3-D set the outer cells extrapolate (HullCells: Cupisz 2012),
// continuous with the interior; outside a 1-D or 2-D set, or a file without outer cells, the
// nearest cell's clamped weights are used (finite and bounded, not smooth across the hull).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "probebake/probe_file.h"

namespace probebake {

struct CellWeights {
  int32_t cell = -1;   // -1 only for a file without cells; the inner cell of an outer one
  int32_t outer = -1;  // the hull's outer cell used outside the hull (HullCells), or -1
  uint32_t count = 0;  // probes used: dimension + 1
  std::array<uint32_t, 4> probes{};
  std::array<float, 4> weights{};  // >= 0, sum to 1
  bool inside = false;  // the point lies in the cell (not clamped)
  std::array<float, 3> point{};  // where locate() was asked (point and spot lights, PNL0)
  uint32_t steps = 0;   // cells visited by the walk (diagnostics)
};

// What the probe's stored bands miss of its punctual lights at normal n (chunk PNC0,
// probebake/punctual.h); zero without lobes.
std::array<double, 3> punctualResidualOf(const ProbeFile& file, uint32_t probe, double nx,
                                         double ny, double nz);

// E(n) of one probe through the file's full encoding (L2, plus bands 4 and 6 when stored,
// plus the exact punctual lights when stored).
std::array<float, 3> probeIrradiance(const ProbeFile& file, uint32_t probe, float nx, float ny,
                                     float nz);

// The Chebyshev visibility (SPEC §6.5) of point p from a probe at q through its depth map
// `map` (vis.mapOf(probe)); 1 when the probe has no map.
float depthMapVisibility(const Visibility& vis, const float* map, const std::array<float, 3>& q,
                         const std::array<float, 3>& p);

class ProbeInterpolator {
 public:
  // The file must outlive the interpolator and must have passed decodeProbeFile.
  explicit ProbeInterpolator(const ProbeFile& file);

  // Locates `p`; pass the previous result's cell as `hint` for coherent queries. When the
  // walk reaches the hull, an exhaustive search over all cells finds the nearest one unless
  // `exhaustive` is false, in which case the hull cell the walk reached is used (cheaper, and
  // only approximately the nearest).
  CellWeights locate(const std::array<float, 3>& p, int32_t hint = -1,
                     bool exhaustive = true) const;
  // Point location for cold queries (hint -1), built at load, not stored in the file: a
  // uniform grid over the probes' bounds with about four grid cells per probe (at most 2^24),
  // each holding the cell that contains its centre (or the hull cell the walk reaches), so a
  // cold query walks a few steps from there instead of from cell 0. Deterministic; it changes
  // only where walks start, so inside the hull the weights are the same (SPEC §6.1). At 1M
  // probes: built in 1.4-3.3 s, 64 MB, cold queries ~2 steps, 1.1-1.4 us (README).
  void buildHintGrid();
  bool hasHintGrid() const { return !hint_grid_.empty(); }
  // Visibility (on by default when the file carries depth moments): each probe's barycentric
  // weight is multiplied by its Chebyshev visibility of the point (as DDGI does: 1 while the
  // point is nearer than the mean depth the probe sees in that direction, then
  // (var / (var + (d - mean)^2))^3), and the weights renormalised. A probe behind a wall
  // from the point so drops out, continuously as the point moves.
  void setVisibility(bool on) { visibility_ = on && file_.visibility.resolution > 0; }
  bool visibility() const { return visibility_; }
  // The Chebyshev factor of probe `probe` for point p (1 without depth moments).
  float visibilityOf(uint32_t probe, const std::array<float, 3>& p) const;

  // Several sample points of one object (the source article's fix for large objects): the
  // SH averaged over the points, each located from the previous one's cell.
  ShRgb interpolateMany(const std::vector<std::array<float, 3>>& points) const;
  ShRgb interpolate(const CellWeights& w) const;
  // Bands 4 and 6 with the same weights (a probe without them adds zeros; all zero for an
  // L2 file). Irradiance through the full encoding: irradianceFromRadianceSh of interpolate()
  // plus irradianceFromHighBands of this.
  ShHighRgb interpolateHigh(const CellWeights& w) const;
  // E(n) through the file's full encoding at a located point. With chunk PNL0 a lobe that
  // names its light is read at w.point instead (probebake/punctual.h, SPEC §6.6).
  std::array<float, 3> irradiance(const CellWeights& w, const std::array<float, 3>& n) const;

 private:
  // Barycentric coordinates of p in cell c (projected onto the cell's span for 1-D and 2-D).
  std::array<double, 4> barycentric(uint32_t c, const std::array<double, 3>& p) const;
  CellWeights weightsFor(uint32_t c, const std::array<double, 4>& b, bool inside) const;

  void applyVisibility(CellWeights* w, const std::array<double, 3>& p) const;
  CellWeights locateGeometric(const std::array<float, 3>& p, int32_t hint, bool exhaustive) const;
  // Weights of p in outer cell o, or false when p is not in it (b: barycentrics, t: sweep).
  bool outerWeights(uint32_t o, const std::array<double, 3>& p, std::array<double, 3>* b) const;
  bool locateOuter(int32_t start, const std::array<double, 3>& p, bool exhaustive,
                   CellWeights* w) const;
  int32_t hintFor(const std::array<float, 3>& p) const;
  std::vector<int32_t> outer_of_;  // [cell * 4 + slot] -> outer cell on that hull facet
  std::vector<const ShadowMap*> shadow_map_of_;  // per punctual source: its PSM0 map, or null
  std::vector<int32_t> hint_grid_;  // [z][y][x] -> cell
  std::array<uint32_t, 3> hint_dims_{};
  std::array<double, 3> hint_origin_{}, hint_scale_{};  // grid index = (p - origin) * scale

  const ProbeFile& file_;
  bool visibility_ = false;
};

}  // namespace probebake
