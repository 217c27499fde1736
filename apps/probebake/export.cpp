// SPDX-License-Identifier: AGPL-3.0-or-later
// `probebake export PROBES.bin --to unity|godot|json -o OUT`: the probe file in an engine's
// convention (lib/output/engine_export.h, docs/engine_exports.md).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli_util.h"
#include "option_groups.h"
#include "output/engine_export.h"
#include "verbs.h"

namespace probebake {

int runExportVerb(int argc, char** argv) {
  CLI::App app{"Convert a probe file to an engine's convention.", "probebake export"};
  std::string probes_path, out_path;
  ExportTarget target = ExportTarget::kJson;
  app.add_option("probes", probes_path, "probes.bin to convert")->required();
  // By name only, as every enum option (the mapped numbers were accepted, and the refusal
  // printed the mapping).
  addEnumOption(app, "--to", &target, kExportTargets,
                "unity: SphericalHarmonicsL2 coefficients and positions in Unity's frame (for "
                "scripts/unity/ProbebakeImporter.cs); godot: a LightmapGIData .tres (probes, SH, "
                "tetrahedra, BSP); json: the whole file in glTF conventions")
      ->required()
      ->default_str("");  // no default: it must be given
  app.add_option("-o,--output", out_path, "output file, or - for stdout")->required();
  if (const auto stop = parseCommandLine(app, argc, argv, "export")) return *stop;
  if (out_path == probes_path) return usageError("export", "-o would overwrite the probe file");
  if (const auto stop = checkVerbOutputs("export", {out_path}, {probes_path})) return *stop;
  DecodeResult r;
  int code = 0;
  if (!loadProbeFile(probes_path, &r, nullptr, &code)) return code;
  if (target == ExportTarget::kGodot && r.file.cells.dimension != 3) {
    printError(probes_path + ": a Godot export needs tetrahedra; this file's cells are " +
               std::to_string(r.file.cells.dimension) + "-D");
    return kExitBadInput;
  }
  const Status s = writeOrPrint(out_path, exportProbeFile(r.file, target));
  if (!s.isOk()) {
    printError(s.message());
    return exitCodeFor(s.code());
  }
  return kExitOk;
}

}  // namespace probebake
