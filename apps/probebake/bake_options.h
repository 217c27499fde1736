// SPDX-License-Identifier: AGPL-3.0-or-later
// The bake's command line: every option, its help text and its range, onto PipelineSettings
// (the run and scene groups from option_groups.h). The preset's settings are bound to
// PresetOverrides, so what was given is what is set; applyQuality resolves the rest. Checks
// that need more than one option live in lib/ (validateSettings), where they also hold for
// callers other than this app.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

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

// A bake's identity leaves out the options that say where it writes or how it talks (-o,
// --threads, --progress, -q, -v, --report, --debug-dir, --png, --checkpoint, --if-changed,
// --dry-run). planArgs: the arguments of a parsed bake command line without them, a plan's
// identity (parsed again by bake-shard and merge).
std::vector<std::string> planArgs(const CLI::App& app, int argc, char** argv);
// bakeOptionsText: what settings.options_text holds, each option given (on the command line or in --config)
// that changes what is written, as "--name=value" lines in the options' own order; paths
// are left out too, their files' bytes are what inputs_hash covers.
std::string bakeOptionsText(const CLI::App& app);

}  // namespace probebake
