// SPDX-License-Identifier: AGPL-3.0-or-later
// The probe-file verbs of the command line: info, sample, compare, evaluate, export.
#pragma once

#include <string>
#include <vector>

#include "probebake/probe_file.h"

namespace probebake {

// Reads and decodes `path`; on failure prints one error line and returns false with the exit
// code in *exit_code.
bool loadProbeFile(const std::string& path, DecodeResult* out, size_t* bytes, int* exit_code);

int runInfoVerb(int argc, char** argv);
int runSampleVerb(int argc, char** argv);
int runCompareVerb(int argc, char** argv);
int runEvaluateVerb(int argc, char** argv);
int runExportVerb(int argc, char** argv);
int runPlanVerb(int argc, char** argv);
int runBakeShardVerb(int argc, char** argv);
int runMergeVerb(int argc, char** argv);

}  // namespace probebake
