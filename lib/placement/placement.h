// SPDX-License-Identifier: AGPL-3.0-or-later
// Where probes go (docs/DESIGN.md "Data flow", placement): a light grid over the scene bounds or over each
// authored volume, authored markers, optional geometry-adaptive refinement, then validity
// (relocate or drop probes inside geometry) and merging of near-duplicates. Every candidate
// keeps a record of what happened to it, for the report and the debug output.
#pragma once

#include <string>
#include <vector>

#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "core/progress.h"
#include "core/status.h"
#include "import/scene.h"
#include "placement/validity.h"

namespace probebake {

struct GridSettings {
  float spacing = 0.0f;         // scene units; <= 0 picks longest extent / divisions
  uint32_t divisions = 8;       // cells along the longest axis when spacing is not given
  uint64_t max_probes = 200000;  // refuse grids larger than this
};

// Probes at the centres of cells of size ~spacing tiling the bounds, at least 2 per axis so
// the set is never coplanar or collinear (the interpolation needs volume). Points are in
// x-fastest, then y, then z order; probe ids follow that order.
Status placeGrid(const Bounds& bounds, const GridSettings& settings, std::vector<glm::vec3>* out,
                 float* spacing_used);

enum class PlacementMode { kAuto, kGrid, kMarkers, kVolumes, kPositions };
enum class ProbeSource : uint8_t { kGrid, kVolume, kMarker, kPositions, kRefined, kLight, kWall };

inline constexpr EnumName<PlacementMode> kPlacementModes[] = {
    {PlacementMode::kAuto, "auto"},       {PlacementMode::kGrid, "grid"},
    {PlacementMode::kMarkers, "markers"}, {PlacementMode::kVolumes, "volumes"},
    {PlacementMode::kPositions, "positions"}};
inline constexpr EnumName<ProbeSource> kProbeSources[] = {
    {ProbeSource::kGrid, "grid"},           {ProbeSource::kVolume, "volume"},
    {ProbeSource::kMarker, "marker"},       {ProbeSource::kPositions, "positions"},
    {ProbeSource::kRefined, "refined"},     {ProbeSource::kLight, "light"},
    {ProbeSource::kWall, "wall"}};
inline constexpr EnumName<ProbeStatus> kProbeStatuses[] = {
    {ProbeStatus::kValid, "valid"},
    {ProbeStatus::kRelocated, "relocated"},
    {ProbeStatus::kInside, "dropped_inside_geometry"},
    {ProbeStatus::kBelowGround, "dropped_below_ground"},
    {ProbeStatus::kMerged, "dropped_merged"},
    {ProbeStatus::kPruned, "dropped_pruned"}};

inline const char* placementModeName(PlacementMode m) { return nameOf(kPlacementModes, m); }
inline const char* probeSourceName(ProbeSource s) { return nameOf(kProbeSources, s); }
inline const char* probeStatusName(ProbeStatus s) { return nameOf(kProbeStatuses, s); }

struct PlacementSettings {
  PlacementMode mode = PlacementMode::kAuto;
  GridSettings grid;
  // Geometry-adaptive density, for the scene grid and inside each authored volume: 0 = a
  // uniform grid. L > 0 starts from cells 2^L x spacing and halves the cells that geometry
  // passes near, L times, so the finest spacing (near surfaces) is at most the spacing and
  // empty space is 2^L times coarser.
  uint32_t adaptive_levels = 0;
  // Past those, F more levels on the scene grid where two planes meet (edges, corners, an
  // object standing on a floor), so that a small object in a large space gets probes at its
  // own scale without the floor around it getting them too.
  uint32_t feature_levels = 0;
  bool adaptive_volumes = true;  // the levels apply inside authored volumes too
  // Density around point and spot lights on the scene grid (placeAroundLights), where their
  // 1/r^2 falloff and the pool of light they cast change faster than the grid's spacing.
  bool around_lights = true;
  // Probes on both faces of thin walls (placeBesideThinWalls), for readers without visibility.
  bool wall_probes = false;
  bool validity = true;  // relocate or drop grid and volume probes inside geometry
  ValiditySettings validity_settings;
};

// One candidate and what became of it.
struct PlacedProbe {
  glm::vec3 candidate{0.0f};
  glm::vec3 position{0.0f};  // after relocation
  float spacing = 0;         // local spacing (0 for markers and given positions)
  // Scene grid and light lattices: the step whose gridBox over the space its lattice's outer
  // layer spans, which it stays inside when validity moves it (0: anywhere).
  float box_step = 0;
  ProbeSource source = ProbeSource::kGrid;
  ProbeStatus status = ProbeStatus::kValid;
  float backface_share = 0;
  uint32_t origin = 0;  // volume index, marker node, or position index
  bool kept() const { return status == ProbeStatus::kValid || status == ProbeStatus::kRelocated; }
};

struct Placement {
  PlacementMode mode = PlacementMode::kGrid;  // what kAuto resolved to
  float spacing = 0;                          // the grid spacing (finest level)
  std::vector<PlacedProbe> probes;            // every candidate, in a deterministic order
  std::vector<Warning> warnings;  // in the scene, file not set (markers inside geometry)
  size_t count(ProbeStatus s) const;
};

// Grid, volume and lattice candidates (not markers or given positions) are moved by up to
// kGeneralPosition of their local spacing along each axis, deterministically (a hash of the
// candidate point), before validity judges them: a lattice has five points on one sphere in every cube and four on one
// plane on every face, so its Delaunay tetrahedralization is not unique, and an engine that
// builds its own from the positions (Unity) could pick other cells than the file's. Moved off
// the lattice, it is unique (tests/placement_test.cpp checks every cell's sphere is empty with
// a margin). A centimetre at a half-metre spacing: nothing an interpolated field shows.
inline constexpr float kGeneralPosition = 0.02f;
// A probe on the outer layer of its lattice (gridBox(space, box_step)) moves only within it.
void toGeneralPosition(const Bounds& space, std::vector<PlacedProbe>* probes);

// Probes on both faces of every thin wall. A reader without visibility (Godot, Unity: plain
// barycentric weights) interpolates across a wall wherever a cell has probes on both sides,
// and the probes nearest a wall sit half a cell from it: a point up to that far behind a lit
// wall read the lit side (bundled two rooms, --reader l2: 14% of the lit side 5 cm behind the
// wall, 26% at 3 cm). So each kept grid or volume probe looks along the six axes; where a
// front face lies within its spacing and the surface's back face within the spacing past it
// (a wall, not a room's shell), a probe goes kWallOffset of the spacing in front of the face.
// Both sides' probes do it, so the wall gets a layer on each face and the cells across it
// are the thin ones between the layers. Each is moved off its layer's plane by up to
// kGeneralPosition of the spacing along the axis (in the plane it is where its parent is).
// Off by default (--wall-probes): probebake's own reader has visibility, and a probe this near
// a wall has a coarse depth map there, so its light can reach a point behind the wall (the
// shared zdm2: one standing point read 254% of its floor-relative peak).
inline constexpr float kWallOffset = 0.05f;
void placeBesideThinWalls(const RayTracer& tracer, std::vector<PlacedProbe>* probes);

// auto: `positions` if given; else the scene's markers and volumes if it has any; else a grid.
// Markers and given positions are kept exactly where they are (no validity move). Probes
// closer than a tenth of the local spacing to an earlier one (markers first, then unmoved,
// then relocated probes) are merged.
// `positions`: given probe positions (placement positions, and auto when not empty).
Status placeProbes(const Scene& scene, const RayTracer& tracer, const PlacementSettings& settings,
                   const std::vector<glm::vec3>& positions, Placement* out);

}  // namespace probebake
