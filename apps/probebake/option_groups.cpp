// SPDX-License-Identifier: AGPL-3.0-or-later
#include "option_groups.h"

#include <cmath>

#include "cli_util.h"

namespace probebake {

void addRunOptions(CLI::App& app, RunOptions* run) {
  app.add_option("--threads", run->threads, "worker threads (0: all cores); never changes output")
      ->default_val(0)
      ->check(CLI::Range(0, 4096));
  app.add_flag("-q,--quiet", run->quiet, "print nothing but errors");
  app.add_flag("-v,--verbose", run->verbose, "stage lines carry the seconds since the start");
  addEnumOption(app, "--progress", &run->progress, kProgressModes,
                "how progress goes to stderr: auto (a bar on a terminal, else lines), bar, lines, "
                "or json (one JSON object per line: stage, warning and progress events, and an "
                "error event last when the run fails, for pipelines; "
                "docs/schemas/progress.schema.json)");
}

Reporter::Mode reporterMode(const RunOptions& run) {
  if (run.progress == ProgressMode::kJson) setErrorsAsEvents(true);  // (a --config may set it)
  if (run.quiet) return Reporter::Mode::kQuiet;
  switch (run.progress) {
    case ProgressMode::kJson: return Reporter::Mode::kJson;
    case ProgressMode::kBar: return Reporter::Mode::kBar;
    case ProgressMode::kLines: return Reporter::Mode::kLines;
    case ProgressMode::kAuto: break;
  }
  return Reporter::modeForStderr(false);
}

void addSceneOptions(CLI::App& app, PipelineSettings* s, SceneOptions* scene) {
  app.add_option("--scene,--scene-index", s->import.scene_index,
                 "glTF scene N to bake (default: the file's default scene)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--strict", s->import.strict,
               "a texture that cannot be decoded is an error (default: a warning, and the "
               "material's factor alone)");
  app.add_flag("--allow-unsupported-required", s->import.allow_unsupported_required,
               "bake scenes whose extensionsRequired names an extension probebake cannot read "
               "(it is ignored, with a warning)");
  app.add_option("--sky", scene->sky, "constant sky radiance r,g,b in cd/m^2")->default_val(scene->sky);
  app.add_option("--light-bake", scene->light_bake,
                 "what the probes hold of a light, as engines split lights: NAME=MODE, with NAME "
                 "the KHR light's (or its node's) name, its index in KHR_lights_punctual, or * for "
                 "every light, and MODE all (direct and bounced light), indirect (only the light "
                 "after a bounce: the engine draws its direct light, as for Unity's Mixed and "
                 "Godot's Dynamic lights) or none; repeatable, a later rule winning; over the "
                 "lights' extras (docs/scenes_and_placement.md \"Light bake modes\")")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--headroom", s->import.headroom,
                 "in a scene lit from outside (a sky, an environment or a sun), the probe space "
                 "reaches at least this far above the geometry's lowest point (scene units: "
                 "metres in glTF), so that objects above the tallest one are still between probes")
      ->default_val(s->import.headroom)
      ->check(numberIn(0.0, 1e6));
  app.add_option("--env", s->env_path,
                 "equirectangular environment map (EXR/HDR, cd/m^2; +Y top row, image centre "
                 "towards -Z), importance-sampled");
  app.add_option("--env-intensity", s->env_intensity, "scale of the environment map")
      ->default_val(s->env_intensity)
      ->check(numberIn(0.0, 1e30));
  app.add_option("--env-rotation", s->env_rotation, "rotation of the map about +Y, degrees")
      ->default_val(s->env_rotation)
      ->check(numberIn(-36000, 36000));
}

bool finishSceneOptions(const SceneOptions& scene, PipelineSettings* s, std::string* error) {
  float rgb[3];
  const bool ok = parseTriple(scene.sky, rgb);
  if (!ok || !(rgb[0] >= 0 && rgb[1] >= 0 && rgb[2] >= 0) || !std::isfinite(rgb[0] + rgb[1] + rgb[2])) {
    *error = "--sky '" + scene.sky + "': expected three finite numbers >= 0, as r,g,b";
    return false;
  }
  s->import.sky = glm::vec3(rgb[0], rgb[1], rgb[2]);
  s->import.light_bake.clear();
  for (const std::string& text : scene.light_bake) {
    std::pair<std::string, LightBake> rule;
    if (!parseLightBakeRule(text, &rule)) {
      *error = "--light-bake '" + clippedForLine(text) + "': expected NAME=MODE, MODE one of all, indirect, none";
      return false;
    }
    s->import.light_bake.push_back(rule);
  }
  return true;
}

}  // namespace probebake
