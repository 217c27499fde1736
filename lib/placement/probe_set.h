// SPDX-License-Identifier: AGPL-3.0-or-later
// The probes as one value from placement, through the bake and probe priority, to the probe
// file: parallel vectors indexed by probe id.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "placement/placement.h"

namespace probebake {

struct ProbeSet {
  std::vector<glm::vec3> positions;
  std::vector<ProbeBake> baked;   // empty before the bake, then one per probe
  std::vector<int64_t> records;   // index into Placement::probes; -1: added by refinement and
                                  // not yet recorded (recordPriority)

  size_t size() const { return positions.size(); }
  std::vector<ShRgb> radianceSh() const;
  // Keeps the probes whose `keep` entry is non-zero, in order.
  void keepOnly(const std::vector<char>& keep);
  void append(const glm::vec3& position, const ProbeBake& bake, int64_t record);
};

// The kept candidates of a placement, in record order.
ProbeSet keptProbes(const Placement& placed);

// Per probe, whether its value is read where it sits (BakeSettings::authored): placed at a
// point the user chose (a marker, a given position), or, with `fixed_set` (no stage after the
// bake adds probes), any probe of an authored placement (markers, volumes, positions).
std::vector<uint8_t> authoredProbes(const ProbeSet& probes, const Placement& placed, bool fixed_set);

// After probe priority: marks the `pruned` records and gives each probe added by refinement
// a record of its own (source refined).
void recordPriority(const std::vector<int64_t>& pruned, Placement* placed, ProbeSet* probes);

}  // namespace probebake
