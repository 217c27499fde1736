// SPDX-License-Identifier: AGPL-3.0-or-later
// Everything one bake is asked to do, checked in one place before any work starts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bake/bake.h"
#include "bake/probe_denoise.h"
#include "bake/radiance_cache.h"
#include "bake/sh_order.h"
#include "bake/visibility.h"
#include "core/enum_names.h"
#include "core/status.h"
#include "evaluate/fit_to_samples.h"
#include "import/gltf_import.h"
#include "placement/placement.h"
#include "placement/priority.h"
#include "settings/quality.h"

namespace probebake {

// Where view.exr looks from: the scene's first glTF camera (the automatic view when it has
// none), or always the automatic view.
enum class ViewFrom { kSceneCamera, kAutomatic };
inline constexpr EnumName<ViewFrom> kViewFroms[] = {{ViewFrom::kSceneCamera, "camera"},
                                                    {ViewFrom::kAutomatic, "auto"}};

// Punctual lights a probe sees: also stored exactly beside the SH (chunk PNC0,
// probebake/punctual.h), or only in the SH.
enum class PunctualStorage { kExact, kSh };
inline constexpr EnumName<PunctualStorage> kPunctualStorages[] = {{PunctualStorage::kExact, "exact"},
                                                                  {PunctualStorage::kSh, "sh"}};


// PipelineSettings{} is the default preset's bake; applyQuality sets another preset, with
// what a user gave of the preset's settings. The command line only overrides.
struct PipelineSettings {
  PipelineSettings();
  Quality quality = Quality::kDefault;  // the preset the settings below were resolved from
  std::string scene_path;
  std::string output_path;
  std::string debug_dir;       // empty: no debug images
  std::string report_path;     // empty: no JSON report
  bool png = false;            // PNG previews beside the debug EXRs
  ViewFrom view = ViewFrom::kSceneCamera;
  std::vector<uint32_t> debug_probes;  // irradiance maps probe_<id>.exr for these probes
  std::string reference_path;  // a reference probes.bin at the same positions: error_atlas.exr
  std::string positions_path;  // JSON positions file (placement "positions"; auto picks it)
  std::string env_path;        // equirectangular environment map (replaces the sky colour)
  float env_intensity = 1.0f;
  float env_rotation = 0.0f;   // degrees about +Y
  ImportOptions import;
  PlacementSettings placement;  // its positions come from positions_path
  PrioritySettings priority;    // prune / refine after the coarse bake (lib/priority.h)
  size_t evaluate_points = 0;   // held-out checkpoints for the report's interpolation error
  BakeSettings bake;
  int threads = 0;  // 0: all cores. Never changes the output bytes.
  bool sh_half = false;  // store SH as float16
  // Per-probe SH order (lib/bake/sh_order.h): auto keeps bands 4 and 6 where L2 misses the
  // probe's exact irradiance by more than sh_order_error of its peak.
  ShOrderMode sh_order = ShOrderMode::kAuto;
  double sh_order_error = 0.01;
  // End-to-end target (lib/evaluate/refine_to_target.h): after the bake, rounds of held-out
  // measurement that add probes where the p95 of the per-point max error misses it. 0: off.
  // Unset: the preset's, except 0 when the probe set is the user's (fixed path counts, given
  // positions, a reference to match). endToEndTarget() resolves it.
  std::optional<double> end_to_end_target;
  double endToEndTarget() const;
  uint32_t end_to_end_rounds = 4;
  DenoiseMode denoise = DenoiseMode::kAuto;  // shrink probes towards their neighbours (lib/bake/probe_denoise.h)
  // Probe values fitted to what the reader interpolates (lib/evaluate/fit_to_samples.h).
  FitMode fit = FitMode::kAuto;
  FitSettings fit_settings;
  bool dering = false;   // per-probe window to non-negative irradiance (lib/dering.h)
  // Store the punctual lights each probe sees exactly beside the SH (chunk PNC0,
  // probebake/punctual.h). Never with dering (a window would not apply to them).
  PunctualStorage punctual = PunctualStorage::kExact;
  bool storesLobes() const { return punctual == PunctualStorage::kExact && !dering; }
  uint32_t visibility_resolution = 16;  // depth-moment map per probe (lib/visibility.h); 0: none
  uint64_t visibilityTexels() const { return uint64_t(visibility_resolution) * visibility_resolution; }
  // Texels along the longer side of each sun's shadow map (chunk PSM0, lib/bake/shadow_map.h),
  // stored with the exact punctual lights; 0: none (the sun's shadow is interpolated).
  uint32_t shadow_map_resolution = 1024;
  VisibilityEncoding visibility_encoding = VisibilityEncoding::kCompact;
  // Probe feedback passes (indirect-noise reduction): 0 = off (full path tracing). K > 0 bakes
  // K + 1 passes of one-segment paths, each reading the previous pass's probes.
  uint32_t feedback_passes = 0;
  // Radiance cache (lib/bake/radiance_cache.h) shared by the probes' paths: auto (bounce when
  // it is expected to cost no more rays than the probes' paths), off, `bounce`
  // (paths end at their second vertex, one cosine bounce after the probe's first hit) or
  // `hit` (at the first hit, direct light included).
  RadianceCacheMode radiance_cache = RadianceCacheMode::kAuto;
  RadianceCacheSettings cache;
  // A checkpointed bake (docs/scale.md "Sharded bakes"): the plan and the baked slices are written to
  // this folder as they finish, and the same bake started again takes them up. Empty: none.
  std::string checkpoint_dir;
  // A plan's identity (sharded bakes and checkpoints): the bake's options as given, and input
  // files beyond the scene, positions, environment and reference (a --config file).
  std::vector<std::string> plan_args;
  std::vector<std::string> plan_inputs;
  // The options that change the bytes, however they were given (the command line or a
  // --config file), in one canonical text without paths: what META's inputs_hash covers.
  std::string options_text;

  bool prioritized() const { return priority.prune_error > 0 || priority.refine_error > 0; }
  // No stage after the bake adds probes: the placed set is the file's.
  bool fixedSet() const { return !prioritized() && !(endToEndTarget() > 0); }
};

// The bake settings of the probes themselves: settings.bake, plus the exact irradiance and
// bands 4 and 6 when the SH order is not fixed at L2.
BakeSettings probeBakeSettings(const PipelineSettings& settings);


}  // namespace probebake

namespace probebake {

// Preset `q`'s values into *s, but for the ones in `given`: grid divisions, octree and feature
// levels, noise target and sample range, the authored probes' target and cap (none when a
// noise target or a path cap is given), depth-map resolution, end-to-end target. Fixed
// `samples` turn the noise target off. An authored volume's grid stays as authored unless
// the octree levels are given.
void applyQuality(Quality q, const PresetOverrides& given, PipelineSettings* s);

}  // namespace probebake
