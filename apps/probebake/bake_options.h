// SPDX-License-Identifier: AGPL-3.0-or-later
// The bake's command line: every option, its help text and its range, onto PipelineSettings.
// Checks that need more than one option live in lib/ (validateSettings), where they also
// hold for callers other than this app.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "core/progress.h"
#include "settings/pipeline_settings.h"

namespace probebake {

struct BakeCommandLine {
  PipelineSettings settings;
  std::string placement = "auto", view = "camera", estimator = "mis", sky = "0,0,0";
  std::string radiance_cache = "auto";
  std::string denoise = "auto";
  std::string visibility_encoding = "compact";
  std::string punctual = "exact";
  size_t max_probes = PlacementSettings{}.grid.max_probes;
  bool no_validity = false, quiet = false, verbose = false, dry_run = false;
  std::string progress = "auto";
  std::string quality = "default", sh_order = "auto";
  CLI::Option* samples = nullptr;
  CLI::Option *target_error = nullptr, *min_samples = nullptr, *max_samples = nullptr,
              *divisions = nullptr, *visibility = nullptr, *adaptive = nullptr, *features = nullptr,
              *end_to_end = nullptr;
};

void addBakeOptions(CLI::App& app, BakeCommandLine* cl);

// -q, --progress: how the bake talks on stderr.
Reporter::Mode reporterMode(const BakeCommandLine& cl);

// After parsing: names to enums, the sky colour, options that set several settings. Returns
// false with a message naming the option on a value the parser could not check.
bool finishBakeOptions(BakeCommandLine* cl, std::string* error);

}  // namespace probebake
