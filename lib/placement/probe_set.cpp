// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/probe_set.h"

#include <utility>

namespace probebake {

std::vector<ShRgb> ProbeSet::radianceSh() const {
  std::vector<ShRgb> sh;
  sh.reserve(baked.size());
  for (const auto& b : baked) sh.push_back(b.radiance_sh);
  return sh;
}

void ProbeSet::keepOnly(const std::vector<char>& keep) {
  size_t n = 0;
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!keep[i]) continue;
    positions[n] = positions[i];
    records[n] = records[i];
    if (!baked.empty()) baked[n] = std::move(baked[i]);
    ++n;
  }
  positions.resize(n);
  records.resize(n);
  if (!baked.empty()) baked.resize(n);
}

void ProbeSet::append(const glm::vec3& position, const ProbeBake& bake, int64_t record) {
  positions.push_back(position);
  baked.push_back(bake);
  records.push_back(record);
}

ProbeSet keptProbes(const Placement& placed) {
  ProbeSet set;
  for (size_t i = 0; i < placed.probes.size(); ++i) {
    if (!placed.probes[i].kept()) continue;
    set.positions.push_back(placed.probes[i].position);
    set.records.push_back(int64_t(i));
  }
  return set;
}

std::vector<uint8_t> authoredProbes(const ProbeSet& probes, const Placement& placed, bool fixed_set) {
  const bool authored_mode = placed.mode == PlacementMode::kMarkers ||
                             placed.mode == PlacementMode::kVolumes ||
                             placed.mode == PlacementMode::kPositions;
  std::vector<uint8_t> out(probes.size(), 0);
  for (size_t i = 0; i < probes.size(); ++i) {
    const int64_t r = probes.records[i];
    const ProbeSource source = r >= 0 ? placed.probes[size_t(r)].source : ProbeSource::kRefined;
    out[i] = source == ProbeSource::kMarker || source == ProbeSource::kPositions ||
             (fixed_set && authored_mode && source != ProbeSource::kRefined);
  }
  return out;
}

void recordPriority(const std::vector<int64_t>& pruned, Placement* placed, ProbeSet* probes) {
  for (int64_t r : pruned) placed->probes[size_t(r)].status = ProbeStatus::kPruned;
  for (size_t i = 0; i < probes->size(); ++i) {
    if (probes->records[i] >= 0) continue;
    PlacedProbe added;
    added.candidate = added.position = probes->positions[i];
    added.source = ProbeSource::kRefined;
    placed->probes.push_back(added);
    probes->records[i] = int64_t(placed->probes.size() - 1);
  }
}

}  // namespace probebake
