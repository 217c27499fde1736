// SPDX-License-Identifier: AGPL-3.0-or-later
// Option groups the verbs share: each owns its flags, their help and checks, and turns what
// was given into settings. An enum option is bound to its enum through the table that names
// it (core/enum_names.h): the parser checks the name and stores the value.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "core/enum_names.h"
#include "core/progress.h"
#include "settings/pipeline_settings.h"

namespace probebake {

template <typename E, size_t N>
CLI::Option* addEnumOption(CLI::App& app, const std::string& flags, E* field,
                           const EnumName<E> (&table)[N], const std::string& help) {
  return app
      .add_option_function<std::string>(
          flags, [field, &table](const std::string& v) { parseName(table, v, field); }, help)
      ->check(CLI::IsMember(namesOf(table)))
      ->default_str(nameOf(table, *field));
}

// How a run talks and how many threads it uses: nothing of what it bakes, and no part of a
// plan's identity.
enum class ProgressMode { kAuto, kBar, kLines, kJson };
inline constexpr EnumName<ProgressMode> kProgressModes[] = {
    {ProgressMode::kAuto, "auto"}, {ProgressMode::kBar, "bar"}, {ProgressMode::kLines, "lines"},
    {ProgressMode::kJson, "json"}};
struct RunOptions {
  int threads = 0;
  bool quiet = false, verbose = false;
  ProgressMode progress = ProgressMode::kAuto;
};
void addRunOptions(CLI::App& app, RunOptions* run);
Reporter::Mode reporterMode(const RunOptions& run);

// The scene and its lighting as a bake reads them: which glTF scene, how strict the import
// is, the sky or the environment map. Evaluate takes them to light the scene as it was baked.
struct SceneOptions {
  std::string sky = "0,0,0";
};
void addSceneOptions(CLI::App& app, PipelineSettings* s, SceneOptions* scene);
// The sky colour into s->import.sky; false with a message naming --sky on a bad value.
bool finishSceneOptions(const SceneOptions& scene, PipelineSettings* s, std::string* error);

}  // namespace probebake
