// SPDX-License-Identifier: AGPL-3.0-or-later
#include "settings/pipeline_settings.h"

#include "evaluate/end_to_end.h"

namespace probebake {

BakeSettings probeBakeSettings(const PipelineSettings& settings) {
  BakeSettings b = settings.bake;
  if (settings.sh_order != ShOrderMode::kL2) {
    b.high_bands = true;
    b.irradiance_normals = &evaluationNormals();
  }
  return b;
}

PipelineSettings::PipelineSettings() { applyQuality(Quality::kDefault, {}, this); }

double PipelineSettings::endToEndTarget() const {
  if (end_to_end_target) return *end_to_end_target;
  if (!(bake.target_error > 0) || !positions_path.empty() || !reference_path.empty()) return 0;
  return qualityPreset(quality).end_to_end_target;
}

void applyQuality(Quality q, const PresetOverrides& given, PipelineSettings* s) {
  const QualityPreset preset = qualityPreset(q);
  s->quality = q;
  s->placement.grid.divisions = given.divisions.value_or(preset.divisions);
  s->placement.feature_levels = given.feature_levels.value_or(preset.feature_levels);
  s->placement.adaptive_levels = given.adaptive_levels.value_or(preset.adaptive_levels);
  s->placement.adaptive_volumes = given.adaptive_levels.has_value();
  BakeSettings& b = s->bake;
  b.target_error = given.samples ? 0.0f : given.noise_target.value_or(preset.target_error);
  if (given.samples) b.samples = *given.samples;
  b.min_samples = given.min_samples.value_or(preset.min_samples);
  b.max_samples = given.max_samples.value_or(preset.max_samples);
  // Probes read where they sit get the preset's tighter target, unless a noise target or a
  // path cap was given: then every probe has the one given.
  b.authored_target_error = given.noise_target ? 0.0f : preset.authored_noise_target;
  b.authored_max_samples = given.noise_target || given.max_samples ? 0 : preset.authored_max_samples;
  s->visibility_resolution = given.visibility_resolution.value_or(preset.visibility_resolution);
  s->end_to_end_target = given.end_to_end_target;
}

}  // namespace probebake
