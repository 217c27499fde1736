// SPDX-License-Identifier: AGPL-3.0-or-later
// The one place a probe file's per-probe arrays are assembled: positions and cells, then the
// probes' SH, stats (with the relocation flag), SH orders with bands 4 and 6, and exact
// punctual lobes, a slice of baked probes at a time; the depth maps all at once or in two
// passes over slices; the suns' shadow maps at the end. The one-machine bake adds one slice,
// the streamed merge one per shard, the target rounds' measured file its whole set.
// Visibility window, deringing and metadata are the caller's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "bake/sh_order.h"
#include "bake/visibility.h"
#include "cells/tetrahedralize.h"
#include "import/scene.h"
#include "placement/placement.h"
#include "probebake/probe_file.h"

namespace probebake {

// What the file stores for each probe beyond its SH.
struct ProbeFileLayout {
  ShOrderMode sh_order = ShOrderMode::kL2;
  double sh_order_error = 0.01;  // auto order: what L2 may miss before band 4 is kept
  // The normals the order is judged at (the evaluation's); needed unless sh_order is L2.
  const std::vector<glm::vec3>* order_normals = nullptr;
  bool lobes = false;            // exact punctual lobes (PNC0, PNL0) and suns' shadow maps (PSM0)
  uint32_t shadow_map_resolution = 0;
  bool sh_half = false;
  uint32_t visibility_resolution = 0;  // 0: no depth maps
  VisibilityEncoding visibility_encoding = VisibilityEncoding::kFull;
};

class ProbeFileBuilder {
 public:
  // A file of the probes at `positions`, interpolated in `cells` (their own), whose punctual
  // lobes index `lights` (the scene's).
  ProbeFileBuilder(const ProbeFileLayout& layout, const std::vector<glm::vec3>& positions, Cells cells,
                   const std::vector<PunctualLight>& lights);
  ~ProbeFileBuilder();
  ProbeFileBuilder(const ProbeFileBuilder&) = delete;  // the map compactor points into the file
  ProbeFileBuilder& operator=(const ProbeFileBuilder&) = delete;

  // Probes [first, first + baked.size()), in order after the ones before: SH, stats, order and
  // bands 4 and 6, lobes. With `placed`, `records` (the set's, indexed by probe) name each
  // probe's placement record, whose relocation the stats carry.
  void addProbes(size_t first, const std::vector<ProbeBake>& baked,
                 const std::vector<int64_t>* records = nullptr, const Placement* placed = nullptr);

  // Every probe's dense depth maps (computeDepthMoments' layout), compacted when the layout
  // says so.
  void setMaps(Visibility dense);
  // Or a slice at a time (a merge that never holds every map): startMaps with `far`, the
  // largest mean over every map (largestMean); decideMaps for each slice in probe order; then
  // reserveMaps and keepMaps for each slice again. Without compaction decideMaps stores them.
  void startMaps(float far);
  void decideMaps(size_t first, std::vector<float>* maps);
  size_t keptMaps() const;  // maps the file will hold, once every slice is decided
  bool needsSecondPass() const { return compactor_ != nullptr; }
  void reserveMaps();
  void keepMaps(size_t first, std::vector<float>* maps);

  // Ends the orders, lobes and maps and traces the suns' shadow maps: the file.
  ProbeFile finish(const Scene& scene, const RayTracer& tracer);

 private:
  ProbeFileLayout layout_;
  ProbeFile file_;
  std::unique_ptr<VisibilityCompactor> compactor_;
};

}  // namespace probebake
