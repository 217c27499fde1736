// SPDX-License-Identifier: AGPL-3.0-or-later
// `probebake export`: a probe file as an engine's importer wants it (docs/engine_exports.md).
// unity: positions and SphericalHarmonicsL2 coefficients in Unity's frame and convention, for
// scripts/unity/ProbebakeImporter.cs; godot: a LightmapGIData text resource (.tres) holding the
// probes, their SH, the tetrahedra and Godot's BSP over them; json: everything the file holds,
// in probebake's own conventions, for pipelines that do not read the binary.
#pragma once

#include <string>

#include "core/enum_names.h"
#include "probebake/probe_file.h"

namespace probebake {

enum class ExportTarget { kUnity, kGodot, kJson };
inline constexpr EnumName<ExportTarget> kExportTargets[] = {
    {ExportTarget::kUnity, "unity"}, {ExportTarget::kGodot, "godot"}, {ExportTarget::kJson, "json"}};

// The export's text: JSON (schema "probebake.unity/1" or "probebake.export/1") or, for
// Godot, a .tres resource. A Godot export needs tetrahedra (3-D cells).
std::string exportProbeFile(const ProbeFile& file, ExportTarget target);

}  // namespace probebake
