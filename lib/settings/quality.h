// SPDX-License-Identifier: AGPL-3.0-or-later
// Quality presets: one word for a build pipeline to trade bake time for end-to-end error
// (docs/accuracy.md gives each one's measured error and time), and what a user gave of the
// settings a preset sets.
#pragma once

#include <cstdint>
#include <optional>

#include "core/enum_names.h"

namespace probebake {

// A preset sets the grid's divisions and levels, the per-probe noise target and sample
// range, the depth-map resolution and the end-to-end target; a given setting of any wins.
enum class Quality { kDraft, kDefault, kFinal };
inline constexpr EnumName<Quality> kQualities[] = {
    {Quality::kDraft, "draft"}, {Quality::kDefault, "default"}, {Quality::kFinal, "final"}};

struct QualityPreset {
  uint32_t divisions;  // grid cells along the scene's longest axis (the finest, when adaptive)
  uint32_t adaptive_levels;  // octree levels of the scene grid (0: uniform)
  uint32_t feature_levels;   // and more where planes meet (PlacementSettings::feature_levels)
  float target_error;  // per-probe relative noise target
  uint32_t min_samples, max_samples;
  uint32_t visibility_resolution;  // depth-moment map per probe, texels per side
  float end_to_end_target;         // p95 of the per-point max error; 0: no target rounds
  // Probes read where they sit (authored at a point, or a fixed set: BakeSettings::authored):
  // their noise target, the noise share of the end-to-end target, and their path cap.
  float authored_noise_target;
  uint32_t authored_max_samples;
};
QualityPreset qualityPreset(Quality q);

// The preset's settings a user gave (unset: the preset's).
struct PresetOverrides {
  std::optional<uint32_t> divisions, adaptive_levels, feature_levels;
  std::optional<float> noise_target;
  std::optional<uint32_t> samples;  // a fixed path count (the noise target off)
  std::optional<uint32_t> min_samples, max_samples;
  std::optional<uint32_t> visibility_resolution;
  std::optional<double> end_to_end_target;
};

}  // namespace probebake
