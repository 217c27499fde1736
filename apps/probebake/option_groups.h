// SPDX-License-Identifier: AGPL-3.0-or-later
// Option groups the verbs share: each owns its flags, their help and checks, and turns what
// was given into settings. An enum option is bound to its enum through the table that names
// it (core/enum_names.h): the parser checks the name and stores the value.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/enum_names.h"
#include "core/progress.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// A value as an error line echoes it: at most 40 characters.
inline std::string echoed(const std::string& v) { return v.size() <= 40 ? v : v.substr(0, 37) + "..."; }

// A number in [lo, hi] (`positive`: above lo), with the bounds as they are written ("[0, 1e+30]"):
// CLI11's Range prints a float's bounds in fixed point, DBL_MAX in 309 digits.
inline CLI::Validator numberIn(double lo, double hi, bool positive = false) {
  auto g = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return std::string(text);
  };
  const std::string range = (positive ? "(" : "[") + g(lo) + ", " + g(hi) + "]";
  return CLI::Validator(
      [=](std::string& v) -> std::string {
        double x = 0;
        if (!CLI::detail::lexical_cast(v, x)) return "'" + echoed(v) + "' is not a number";
        if (!std::isfinite(x)) return echoed(v) + " is not a finite number";
        if (!(positive ? x > lo : x >= lo) || !(x <= hi)) return echoed(v) + " is not in " + range;
        return "";
      },
      "in " + range);
}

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
  std::vector<std::string> light_bake;  // NAME=MODE rules, in order
};
void addSceneOptions(CLI::App& app, PipelineSettings* s, SceneOptions* scene);
// The sky colour into s->import.sky and the --light-bake rules into s->import.light_bake; false
// with a message naming the option on a bad value.
bool finishSceneOptions(const SceneOptions& scene, PipelineSettings* s, std::string* error);

}  // namespace probebake
