// SPDX-License-Identifier: AGPL-3.0-or-later
// The error an engine shows (docs/DESIGN.md "How accuracy is judged"): a probe file read as the
// run time reads it (formats/ interpolation, visibility weighted when the file has depth
// moments) at points where no probe sits, against the exact cosine-weighted irradiance there,
// estimated directly (not through the SH) by a bake at the point itself.
//
// At each point p, over the evaluation normals n and the 3 channels, with E_exact(p, n) the
// direct estimate and peak(p) its largest value:
//
//   total          = E_file(p, n)    - E_exact(p, n)
//                  = representation + interpolation + leak, exactly, where
//   representation = E_L2(p, n)      - E_exact(p, n)    what the encoding misses at p itself
//   interpolation  = E_visible(p, n) - E_L2(p, n)       the probes that see p, against p's own L2
//   leak           = E_file(p, n)    - E_visible(p, n)  what the probes p cannot see add
//
// A point darker than 5% of the median peak over the lit points is measured against that floor
// instead (the floor of irradiance_difference.h), so light leaking into a dark room counts.
// E_L2 is the direct bake's own encoding: its L2 SH, plus the bands 4 and 6 its measured error
// asks for when the file stores higher bands (bake/sh_order.h). E_visible is the file's weights
// restricted to probes with
// a clear line to p (renormalized; E_L2 when none has). Every term is divided by peak(p).
// Noise, the probes' own standard errors carried through the weights, is part of the
// interpolation term and is reported beside it as an estimate.
#pragma once

#include <array>

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "core/image_io.h"
#include "core/status.h"
#include "import/scene.h"
#include "placement/evaluation.h"
#include "probebake/probe_file.h"

namespace probebake {

// The normals E(n) is compared at: the 6 axes (first, in the order +X -X +Y -Y +Z -Z), then
// the 12 cube-edge and the 8 cube-corner directions.
const std::vector<glm::vec3>& evaluationNormals();

// Whose reading of the file a measurement scores: probebake's (formats/, what `sample`
// gives: visibility, bands 4 and 6, exact punctual lights and sun shadow maps), an L2-only
// engine's (bands 0-2 with plain barycentric weights in the file's cells: no visibility, no
// higher bands, no punctual lobes or shadow maps; what the Godot and Unity exports carry), or
// Godot 4's own (the L2 of its export read as its light storage does: the tetrahedron its BSP
// leads to, barycentrics clamped to [0, 1] one by one, nothing outside its `bounds`;
// output/godot_bsp.h godotCapture).
enum class Reader { kProbebake, kL2, kGodot };
inline constexpr EnumName<Reader> kReaders[] = {
    {Reader::kProbebake, "probebake"}, {Reader::kL2, "l2"}, {Reader::kGodot, "godot"}};

struct EndToEndSettings {
  size_t points = 256;       // held-out points in free air when none are given
  size_t standing = 128;     // and where objects stand (standingPoints)
  uint32_t samples = 16384;  // paths per point for its exact irradiance
  uint64_t seed = 0;         // of the held-out points and their bakes (not the file's seed)
  Reader reader = Reader::kProbebake;  // how the file is read (its readerView is the caller's)
};

// n deterministic held-out points in free air: inside the scene bounds, outside geometry, and
// at least 2% of the scene's size from any surface. The same for any bake settings.
std::vector<glm::vec3> heldOutPoints(const Scene& scene, const RayTracer& tracer, size_t n,
                                     uint64_t seed);

// Where objects stand: n deterministic points kStandingMin to kStandingMax (scene units,
// metres) above upward-facing surfaces (within 45 degrees of +Y), by area, inside the scene's
// probe space, with nothing between the surface and the point, outside geometry.
inline constexpr float kStandingMin = 0.05f, kStandingMax = 0.50f;
std::vector<glm::vec3> standingPoints(const Scene& scene, const RayTracer& tracer, size_t n,
                                      uint64_t seed);

// The file as `reader` reads it (a copy without what that reader ignores).
ProbeFile readerView(const ProbeFile& file, Reader reader);

// The bands a measurement reports apart: free air (heldOutPoints) and where objects stand
// (standingPoints).
enum class PointBand : uint8_t { kFreeAir, kStanding };
inline constexpr const char* kPointBandNames[] = {"free_air", "standing"};

struct PointError {
  glm::vec3 at{0.0f};
  double peak = 0;                     // largest exact E over normals and channels (lux)
  double rms = 0, max = 0;             // |total| / max(peak, floor) over normals x channels
  double representation = 0, interpolation = 0, leak = 0;  // RMS of each term / peak
  double noise = 0;            // estimated probe noise through the weights / peak
  double reference_noise = 0;  // the exact estimate's own standard error (RMS) / peak
  bool inside = false;         // within the probes' hull
  float clearance = 0;         // distance to the nearest surface (scene units)
  float spacing = 0;           // mean distance to the probes it interpolates
  bool near_emitter = false, near_wall = false, shadow_edge = false;
  PointBand band = PointBand::kFreeAir;
  std::string cause;  // the largest term, then what the point is near
  // E_exact at evaluationNormals() (RGB, lux), its standard error, and what the file gives.
  std::vector<glm::vec3> exact, exact_stderr, file;
};

struct EndToEndResult {
  std::vector<PointError> points;
  // Over every point, normal and channel: RMS and max of |total| / peak, and the RMS of each
  // term; and the per-point RMS and max errors summarized over points.
  double rms = 0, max = 0;
  double representation = 0, interpolation = 0, leak = 0, noise = 0, reference_noise = 0;
  ErrorSummary point_rms, point_max;
  // The same per band (PointBand order): RMS over its points, normals and channels, and the
  // per-point max summarized (count 0: no point of that band).
  struct Band {
    double rms = 0;
    ErrorSummary point_max;
  };
  std::array<Band, 2> bands;
  size_t outside_hull = 0;
  double floor = 0;  // lux: a point's errors are relative to max(its peak, floor)
  uint64_t rays = 0;
  std::vector<size_t> worst;  // indices of the points with the largest max, worst first (<= 10)
  std::vector<ProbeBake> direct;  // the direct bake at each point (a full probe bake, all bands)
};

// Measures `file` at `points` in `scene`. The direct bakes use `bake` with a fixed sample
// count (settings.samples) and their own seed.
Status evaluateEndToEnd(const Scene& scene, const RayTracer& tracer, const ProbeFile& file,
                        const std::vector<glm::vec3>& points, const BakeSettings& bake,
                        const EndToEndSettings& settings, EndToEndResult* out);
// The same measurement against direct bakes already made at `points` (a result's `direct`):
// another file compared at the very same truth. `file` must have cells.
void measureEndToEnd(const Scene& scene, const RayTracer& tracer, const ProbeFile& file,
                     const std::vector<glm::vec3>& points, std::vector<ProbeBake> direct,
                     EndToEndResult* out, Reader reader = Reader::kProbebake);

// The held-out points of both bands: `free_air` heldOutPoints, then `standing` standingPoints
// from index *first_standing on.
std::vector<glm::vec3> heldOutBands(const Scene& scene, const RayTracer& tracer, size_t free_air,
                                    size_t standing, uint64_t seed, size_t* first_standing);
// Each point's band (points from `first_standing` on stand above surfaces) and the bands'
// summaries, into a measured result.
void summarizeBands(size_t first_standing, EndToEndResult* out);

// A slice of the end-to-end error for artists: `columns` x rows points over the scene bounds
// (x across, z down the image, top row at -z) at height y. Points inside geometry are left
// out; `index[pixel]` is the point's index in `points`, or -1.
struct SliceGrid {
  int width = 0, height = 0;
  float y = 0;
  std::vector<glm::vec3> points;
  std::vector<int32_t> index;
};
SliceGrid endToEndSliceGrid(const Scene& scene, const RayTracer& tracer, float y, int columns);

// The slice as an image: channels R, G, B = the point's max error (1 = 100% of its peak),
// representation, interpolation, leak (RMS each), valid (0 inside geometry).
Image endToEndSliceImage(const SliceGrid& grid, const EndToEndResult& result,
                         std::vector<std::pair<std::string, std::string>> attributes);

}  // namespace probebake
