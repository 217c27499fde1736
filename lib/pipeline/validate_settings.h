// SPDX-License-Identifier: AGPL-3.0-or-later
// The checks of a bake's settings before any work starts, and the one that needs the final
// probe count.
#pragma once

#include <cstddef>

#include "core/status.h"
#include "settings/pipeline_settings.h"

namespace probebake {

// Every check that needs no scene: conflicting settings (kUsage), inputs that are missing or
// not regular files (kIo), outputs that would overwrite an input, each other, or something
// that is not a regular file (kUsage). Messages speak of settings, not of command-line flags.
Status validateSettings(const PipelineSettings& settings);

// The checks that need the final probe count: debug probe ids (kUsage).
Status validateProbeCount(const PipelineSettings& settings, size_t probes);

}  // namespace probebake
