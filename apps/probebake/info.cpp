// SPDX-License-Identifier: AGPL-3.0-or-later
#include <CLI/CLI.hpp>

#include "verbs.h"
#include "core/json_text.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "output/sh_json.h"
#include "core/atomic_file.h"
#include "exit_codes.h"
#include "probebake/probe_file.h"

namespace probebake {

bool loadProbeFile(const std::string& path, DecodeResult* out, size_t* size, int* exit_code) {
  std::vector<uint8_t> bytes;
  // The magic first: a file of another kind is refused before the rest of it is read.
  const Status read = readFile(path, &bytes, kProbeFileHeadSize, probeFileHeadError);
  if (!read.isOk()) {
    printError(read.message());
    *exit_code = exitCodeFor(read.code());
    return false;
  }
  *out = decodeProbeFile(bytes.data(), bytes.size());
  if (size) *size = bytes.size();
  if (!out->ok) {
    printError(path + ": " + out->error);
    *exit_code = kExitBadInput;
    return false;
  }
  return true;
}

namespace {

// What the file encodes beyond L2: probes per SH order, punctual lobes, depth maps.
struct EncodingSummary {
  std::array<size_t, 5> orders{};  // orders 0, 1, 2, 4, 6
  size_t lobes = 0, maps = 0;
};

EncodingSummary encodingOf(const ProbeFile& f) {
  EncodingSummary e;
  e.orders = shOrderCounts(f.sh_order, f.positions.size());
  e.lobes = f.lobes.size();
  e.maps = f.visibility.maps();
  return e;
}

int runInfo(const std::string& path, bool json, bool list_probes) {
  DecodeResult r;
  size_t size = 0;
  int code = 0;
  if (!loadProbeFile(path, &r, &size, &code)) return code;
  const ProbeFile& f = r.file;
  const char* dims[] = {"single probe", "segments", "triangles", "tetrahedra"};
  float worst = 0, mean = 0;
  for (const auto& s : f.stats) {
    worst = std::max(worst, s.irradiance_error);
    mean += s.irradiance_error;
  }
  if (!f.stats.empty()) mean /= float(f.stats.size());
  if (!json) {
    std::printf("%s: probes.bin v%u.%u, %zu bytes, checksums ok\n", path.c_str(),
                f.version_major, f.version_minor, size);
    std::printf("  conventions: glTF world (+Y up, metres); radiance SH L2 (9 x RGB), ACN order, "
                "orthonormal, no Condon-Shortley phase; linear Rec.709; cd/m^2; window %s\n",
                f.window == ShWindow::kNone ? "none" : "per-probe Gaussian (deringed)");
    std::printf("  probes: %zu (SH stored as %s)\n", f.positions.size(),
                f.sh_half ? "float16" : "float32");
    std::printf("  cells: %zu %s\n", f.cells.vertices.size(), dims[f.cells.dimension]);
    const EncodingSummary e = encodingOf(f);
    std::printf("  SH orders: %zu L0, %zu L1, %zu L2, %zu + band 4, %zu + bands 4 and 6; %zu exact "
                "punctual lights\n", e.orders[0], e.orders[1], e.orders[2], e.orders[3], e.orders[4],
                e.lobes);
    if (!f.punctual_sources.empty()) {
      std::printf("  lights read at the point (PNL0): %zu", f.punctual_sources.size());
      for (const auto& m : f.shadow_maps)
        std::printf("; light %u's shadow map %u x %u (PSM0)", m.source, m.width, m.height);
      std::printf("\n");
    }
    if (f.visibility.resolution > 0)
      std::printf("  visibility: %u x %u depth maps for %zu of %zu probes (%s)\n",
                  f.visibility.resolution, f.visibility.resolution, e.maps, f.positions.size(),
                  f.visibility.half ? "float16, VIS1" : "float32, VIS0");
    std::printf("  irradiance error (relative std. error): mean %.4g, worst %.4g\n", mean, worst);
    for (const auto& s : r.skipped_chunks) std::printf("  skipped unknown chunk %s\n", s.c_str());
    std::printf("  metadata:\n");
    size_t start = 0;
    while (start < f.metadata.size()) {
      size_t end = f.metadata.find('\n', start);
      if (end == std::string::npos) end = f.metadata.size();
      std::printf("    %s\n", f.metadata.substr(start, end - start).c_str());
      start = end + 1;
    }
    if (list_probes) {
      std::printf("  id  position  flags  samples  error  radiance_sh[coefficient][R G B]\n");
      for (size_t i = 0; i < f.positions.size(); ++i) {
        std::printf("  %zu  %.9g %.9g %.9g  %u  %u  %.4g ", i, f.positions[i][0],
                    f.positions[i][1], f.positions[i][2], f.stats[i].flags, f.stats[i].samples,
                    f.stats[i].irradiance_error);
        for (int k = 0; k < kShFloats; ++k) std::printf(" %.9g", f.radiance_sh[i][size_t(k)]);
        std::printf("\n");
      }
    }
    return kExitOk;
  }
  nlohmann::ordered_json j;
  j["schema"] = "probebake.info/1";  // docs/schemas/info.schema.json
  j["file"] = path;
  j["version"] = {f.version_major, f.version_minor};
  j["conventions"] = {{"space", "gltf"},           {"sh_order", 2},
                      {"sh_ordering", "acn"},      {"sh_normalization", "orthonormal"},
                      {"condon_shortley", false},  {"quantity", "radiance"},
                      {"colour", "linear-rec709"}, {"units", "cd/m2"},
                      {"window", f.window == ShWindow::kNone ? "none" : "per-probe-gaussian"}};
  j["probe_count"] = f.positions.size();
  j["cells"] = {{"dimension", f.cells.dimension}, {"count", f.cells.vertices.size()}};
  j["irradiance_error"] = {{"mean", mean}, {"worst", worst}};
  j["metadata"] = f.metadata;
  j["skipped_chunks"] = r.skipped_chunks;
  j["sh_storage"] = f.sh_half ? "float16" : "float32";
  const EncodingSummary e = encodingOf(f);
  j["sh_orders"] = {{"0", e.orders[0]}, {"1", e.orders[1]}, {"2", e.orders[2]},
                    {"4", e.orders[3]}, {"6", e.orders[4]}};
  j["punctual_lobes"] = e.lobes;
  j["visibility"] = {{"resolution", f.visibility.resolution},
                     {"maps", e.maps},
                     {"storage", f.visibility.resolution == 0 ? "none" : f.visibility.half ? "float16" : "float32"}};
  j["bytes"] = size;
  auto& probes = j["probes"] = nlohmann::ordered_json::array();
  for (size_t i = 0; i < f.positions.size(); ++i) {
    nlohmann::ordered_json p;
    p["id"] = i;
    p["position"] = f.positions[i];
    p["flags"] = f.stats[i].flags;
    p["samples"] = f.stats[i].samples;
    p["irradiance_error"] = f.stats[i].irradiance_error;
    p["offset"] = f.stats[i].offset;
    p["window"] = f.stats[i].window;
    p["radiance_sh"] = shRowsJson(f.radiance_sh[i]);
    probes.push_back(std::move(p));
  }
  std::printf("%s\n", jsonText(j, 1).c_str());
  return kExitOk;
}

}  // namespace

int runInfoVerb(int argc, char** argv) {
  CLI::App app{"Print what a probe file holds: header, conventions, counts, error summary.",
               "probebake info"};
  std::string path;
  bool json = false, probes = false;
  app.add_option("file", path, "probes.bin to read")->required();
  app.add_flag("--json", json, "machine-readable output, every probe included");
  app.add_flag("--probes", probes,
               "text output lists every probe: position, flags, sample count, error, SH");
  if (const auto stop = parseCommandLine(app, argc, argv, "info")) return *stop;
  return runInfo(path, json, probes);
}

}  // namespace probebake
