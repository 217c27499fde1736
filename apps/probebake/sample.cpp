// SPDX-License-Identifier: AGPL-3.0-or-later
// `probebake sample probes.bin --at x,y,z [--normal nx,ny,nz] [--json]`: what the run-time
// interpolation (formats/) gives at a point: the cell, its probes and weights, the SH and the
// irradiance.
#include <CLI/CLI.hpp>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "core/json_text.h"
#include "output/sh_json.h"
#include "probebake/interpolation.h"
#include "probebake/sh.h"
#include "probebake/sh_high.h"
#include "verbs.h"

namespace probebake {

int runSampleVerb(int argc, char** argv) {
  CLI::App app{"Interpolate a probe file at a point, as an engine would.", "probebake sample"};
  std::string path, at, normal;
  bool json = false, no_visibility = false;
  app.add_option("file", path, "probes.bin to read")->required();
  app.add_flag("--no-visibility", no_visibility,
               "ignore the file's depth moments (plain barycentric weights)");
  app.add_option("--at", at, "point x,y,z in scene space")->required();
  app.add_option("--normal", normal, "surface normal nx,ny,nz (default: the 6 axes)");
  app.add_flag("--json", json, "machine-readable output");
  if (const auto stop = parseCommandLine(app, argc, argv, "sample")) return *stop;
  float p[3], n[3] = {0, 0, 0};
  if (!parseTriple(at, p) || !std::isfinite(p[0] + p[1] + p[2]))
    return usageError("sample", "--at '" + at + "': expected three finite numbers x,y,z");
  std::vector<std::pair<std::string, std::array<float, 3>>> normals;
  if (!normal.empty()) {
    const bool ok = parseTriple(normal, n);
    // In double: the squares of 1e30 or 1e-30 leave a float's range, the direction does not.
    const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
    if (!ok || !(len > 0) || !std::isfinite(len))
      return usageError("sample", "--normal '" + normal + "': expected a finite non-zero direction");
    normals.push_back({"n", {float(n[0] / len), float(n[1] / len), float(n[2] / len)}});
  } else {
    normals = {{"+X", {1, 0, 0}}, {"-X", {-1, 0, 0}}, {"+Y", {0, 1, 0}},
               {"-Y", {0, -1, 0}}, {"+Z", {0, 0, 1}}, {"-Z", {0, 0, -1}}};
  }
  DecodeResult r;
  int code = 0;
  if (!loadProbeFile(path, &r, nullptr, &code)) return code;
  ProbeInterpolator interp(r.file);
  if (no_visibility) interp.setVisibility(false);
  const CellWeights w = interp.locate({p[0], p[1], p[2]});
  if (w.cell < 0) {
    printError(path + ": the file has no cells to interpolate in");
    return kExitBadInput;
  }
  const ShRgb sh = interp.interpolate(w);
  nlohmann::ordered_json j;
  j["at"] = {p[0], p[1], p[2]};
  j["cell"] = w.cell;
  j["dimension"] = r.file.cells.dimension;
  j["inside"] = w.inside;
  j["outer_cell"] = w.outer;
  j["visibility"] = interp.visibility();
  auto& jw = j["weights"] = nlohmann::ordered_json::array();
  for (uint32_t k = 0; k < w.count; ++k) jw.push_back({{"probe", w.probes[k]}, {"weight", w.weights[k]}});
  j["radiance_sh"] = shRowsJson(sh);
  if (!r.file.sh_high.empty()) j["radiance_sh_bands_4_6"] = shRowsJson(interp.interpolateHigh(w));
  // Irradiance through the file's full encoding (L2, plus bands 4 and 6 where stored).
  auto& je = j["irradiance"] = nlohmann::ordered_json::object();
  for (const auto& [name, d] : normals) {
    const auto e = interp.irradiance(w, d);
    je[name] = {{"normal", d}, {"lux", {e[0], e[1], e[2]}}};
  }
  if (json) {
    std::printf("%s\n", jsonText(j, 1).c_str());
    return kExitOk;
  }
  std::printf("%s at %g,%g,%g: cell %d (%s), %s\n", path.c_str(), p[0], p[1], p[2], w.cell,
              r.file.cells.dimension == 3 ? "tetrahedron"
              : r.file.cells.dimension == 2 ? "triangle"
              : r.file.cells.dimension == 1 ? "segment"
                                            : "single probe",
              w.inside         ? "inside"
              : w.outer >= 0   ? ("outside the hull: extrapolated in outer cell " +
                                std::to_string(w.outer)).c_str()
                               : "outside the hull: clamped to the nearest cell");
  for (uint32_t k = 0; k < w.count; ++k)
    std::printf("  probe %u weight %.6f\n", w.probes[k], w.weights[k]);
  for (const auto& [name, d] : normals) {
    const auto e = interp.irradiance(w, d);
    std::printf("  E(%s = %g,%g,%g) = %.6g %.6g %.6g lux\n", name.c_str(), d[0], d[1], d[2], e[0],
                e[1], e[2]);
  }
  return kExitOk;
}

}  // namespace probebake
