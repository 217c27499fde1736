// SPDX-License-Identifier: AGPL-3.0-or-later
// The bake's command line: every option, its help text and its range, onto PipelineSettings
// (the run and scene groups from option_groups.h). The preset's settings are bound to
// PresetOverrides, so what was given is what is set; applyQuality resolves the rest. Checks
// that need more than one option live in lib/ (validateSettings), where they also hold for
// callers other than this app.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "option_groups.h"
#include "settings/pipeline_settings.h"

namespace probebake {

struct BakeCommandLine {
  PipelineSettings settings;
  Quality quality = Quality::kDefault;
  PresetOverrides given;
  RunOptions run;
  SceneOptions scene;
  size_t max_probes = PlacementSettings{}.grid.max_probes;
  bool no_validity = false, dry_run = false, if_changed = false;
};

void addBakeOptions(CLI::App& app, BakeCommandLine* cl);

// After parsing: the preset with what was given, the options that set several settings, the
// sky colour. Returns false with a message naming the option on a value the parser could not
// check.
bool finishBakeOptions(BakeCommandLine* cl, std::string* error);

}  // namespace probebake
