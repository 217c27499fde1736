// SPDX-License-Identifier: AGPL-3.0-or-later
#include "placement/probe_file_builder.h"

#include <utility>

#include "bake/shadow_map.h"

namespace probebake {

ProbeFileBuilder::ProbeFileBuilder(const ProbeFileLayout& layout, const std::vector<glm::vec3>& positions,
                                   Cells cells, const std::vector<PunctualLight>& lights)
    : layout_(layout) {
  const size_t n = positions.size();
  file_.sh_half = layout.sh_half;
  file_.positions.reserve(n);
  for (const glm::vec3& p : positions) file_.positions.push_back({p.x, p.y, p.z});
  file_.cells = std::move(cells);
  file_.radiance_sh.reserve(n);
  file_.stats.reserve(n);
  file_.sh_order.reserve(n);
  file_.sh_high.reserve(n);
  if (layout.lobes) startPunctualLobes(lights, &file_);
}

ProbeFileBuilder::~ProbeFileBuilder() = default;

void ProbeFileBuilder::addProbes(size_t first, const std::vector<ProbeBake>& baked,
                                 const std::vector<int64_t>* records, const Placement* placed) {
  for (size_t k = 0; k < baked.size(); ++k) {
    file_.radiance_sh.push_back(baked[k].radiance_sh);
    file_.stats.push_back(baked[k].stats);
    if (!records || !placed) continue;
    const PlacedProbe& record = placed->probes[size_t((*records)[first + k])];
    if (record.status == ProbeStatus::kRelocated) {
      const glm::vec3 offset = record.position - record.candidate;
      file_.stats.back().flags |= kProbeRelocated;
      file_.stats.back().offset = {offset.x, offset.y, offset.z};
    }
  }
  static const std::vector<glm::vec3> kNone;
  appendShOrders(baked, layout_.order_normals ? *layout_.order_normals : kNone, layout_.sh_order, layout_.sh_order_error, layout_.lobes,
                 &file_.sh_order, &file_.sh_high);
  if (layout_.lobes) appendPunctualLobes(baked, &file_);
}

void ProbeFileBuilder::setMaps(Visibility dense) {
  if (layout_.visibility_resolution == 0) return;
  file_.visibility = layout_.visibility_encoding == VisibilityEncoding::kCompact
                         ? compactVisibility(std::move(dense), file_.positions, file_.cells)
                         : std::move(dense);
}

void ProbeFileBuilder::startMaps(float far) {
  const uint32_t r = layout_.visibility_resolution;
  if (r == 0) return;
  if (layout_.visibility_encoding == VisibilityEncoding::kCompact) {
    compactor_ = std::make_unique<VisibilityCompactor>(r, far, file_.positions, file_.cells);
    return;
  }
  file_.visibility.resolution = r;
  file_.visibility.moments.reserve(file_.positions.size() * file_.visibility.floatsPerMap());
}

void ProbeFileBuilder::decideMaps(size_t first, std::vector<float>* maps) {
  if (compactor_)
    compactor_->decide(first, maps);
  else if (layout_.visibility_resolution > 0)
    file_.visibility.moments.insert(file_.visibility.moments.end(), maps->begin(), maps->end());
}

size_t ProbeFileBuilder::keptMaps() const {
  return compactor_ ? compactor_->kept() : file_.visibility.maps();
}

void ProbeFileBuilder::reserveMaps() {
  if (compactor_) compactor_->reserve(compactor_->kept());
}

void ProbeFileBuilder::keepMaps(size_t first, std::vector<float>* maps) {
  if (compactor_) compactor_->keep(first, maps);
}

ProbeFile ProbeFileBuilder::finish(const Scene& scene, const RayTracer& tracer) {
  endShOrders(&file_.sh_order, &file_.sh_high);
  if (layout_.lobes) {
    endPunctualLobes(&file_);
    shadowMapsOf(scene, tracer, layout_.shadow_map_resolution, &file_);
  }
  if (compactor_) {
    file_.visibility = compactor_->finish();
    compactor_.reset();
  }
  return std::move(file_);
}

}  // namespace probebake
