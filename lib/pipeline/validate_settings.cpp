// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/validate_settings.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/atomic_file.h"
#include "output/outputs.h"

namespace probebake {
namespace {

namespace fs = std::filesystem;

// An input must be a regular file (a FIFO or a device would block or never end).
Status checkInput(const std::string& what, const std::string& path) {
  if (path.empty()) return Status::ok();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return {ErrorCode::kIo, path + ": cannot open " + what + ": " + std::strerror(errno)};
  if (!S_ISREG(st.st_mode))
    return {ErrorCode::kIo, path + ": the " + what + " is not a regular file"};
  return Status::ok();
}

// Settings that contradict each other, or numbers that are not finite.
Status checkConflicts(const PipelineSettings& s) {
  if (s.scene_path.empty()) return {ErrorCode::kUsage, "no scene given"};
  const std::pair<const char*, float> numbers[] = {
      {"spacing", s.placement.grid.spacing},    {"target error", s.bake.target_error},
      {"clamp", s.bake.clamp},                  {"environment intensity", s.env_intensity},
      {"environment rotation", s.env_rotation}, {"prune error", s.priority.prune_error},
      {"refine error", s.priority.refine_error},
      {"end-to-end target", float(s.end_to_end_target.value_or(0))},
      {"authored noise target", s.bake.authored_target_error},
      {"SH-order error", float(s.sh_order_error)}};
  for (const auto& [what, v] : numbers)
    if (!std::isfinite(v)) return {ErrorCode::kUsage, std::string("the ") + what + " is not a finite number"};
  if (s.output_path.empty()) return {ErrorCode::kUsage, "no output probe file given"};
  const PlacementMode mode = s.placement.mode;
  if (!s.positions_path.empty() && mode != PlacementMode::kAuto && mode != PlacementMode::kPositions)
    return {ErrorCode::kUsage, std::string("a positions file conflicts with placement '") +
                                   placementModeName(mode) + "'"};
  if (mode == PlacementMode::kPositions && s.positions_path.empty())
    return {ErrorCode::kUsage, "placement 'positions' needs a positions file"};
  if (s.prioritized() && s.feedback_passes > 0)
    return {ErrorCode::kUsage, "probe priority (prune or refine) does not combine with probe "
                               "feedback passes"};
  if (s.bake.target_error > 0 && s.bake.min_samples > s.bake.max_samples)
    return {ErrorCode::kUsage, "the minimum sample count exceeds the maximum"};
  if (!s.env_path.empty() && s.import.sky != glm::vec3(0.0f))
    return {ErrorCode::kUsage, "an environment map and a sky colour both give the environment; "
                               "use one"};
  if (s.debug_dir.empty() && (!s.debug_probes.empty() || !s.reference_path.empty() || s.png))
    return {ErrorCode::kUsage, "debug probe maps, a reference atlas and PNG previews need a "
                               "debug folder"};
  if (s.endToEndTarget() > 0 && !s.reference_path.empty())
    return {ErrorCode::kUsage, "an end-to-end target adds probes, so the set cannot match a "
                               "reference probe file; turn the target off"};
  if (s.endToEndTarget() > 0 && s.feedback_passes > 0)
    return {ErrorCode::kUsage, "an end-to-end target does not combine with probe feedback passes"};
  if ((s.radiance_cache == RadianceCacheMode::kBounce || s.radiance_cache == RadianceCacheMode::kHit) &&
      s.feedback_passes > 0)
    return {ErrorCode::kUsage, "a radiance cache does not combine with probe feedback passes"};
  if (!s.checkpoint_dir.empty() && s.feedback_passes > 0)
    return {ErrorCode::kUsage, "probe feedback passes read every probe at once: a checkpointed "
                               "bake, which bakes slices, cannot use them"};

  return Status::ok();
}

}  // namespace

Status validateSettings(const PipelineSettings& s) {
  PB_RETURN_IF_ERROR(checkConflicts(s));
  PB_RETURN_IF_ERROR(checkInput("scene", s.scene_path));
  PB_RETURN_IF_ERROR(checkInput("positions file", s.positions_path));
  PB_RETURN_IF_ERROR(checkInput("environment map", s.env_path));
  PB_RETURN_IF_ERROR(checkInput("reference probe file", s.reference_path));

  if (!s.debug_dir.empty()) {
    std::error_code ec;
    if (fs::exists(s.debug_dir, ec) && !fs::is_directory(s.debug_dir, ec))
      return {ErrorCode::kUsage, s.debug_dir + ": the debug folder is not a folder"};
  }
  if (s.output_path == kStdout && s.report_path == kStdout)
    return {ErrorCode::kUsage, "the probe file and the report cannot both go to stdout (-)"};
  std::vector<std::string> inputs = {s.scene_path, s.positions_path, s.env_path, s.reference_path};
  inputs.insert(inputs.end(), s.plan_inputs.begin(), s.plan_inputs.end());  // --config
  return checkOutputFiles(outputPaths(s), inputs, s.debug_dir);
}

Status validateProbeCount(const PipelineSettings& s, size_t probes) {
  for (uint32_t id : s.debug_probes)
    if (id >= probes)
      return {ErrorCode::kUsage, "debug probe " + std::to_string(id) + ": there are " +
                                     std::to_string(probes) + " probes"};
  return Status::ok();
}

}  // namespace probebake
