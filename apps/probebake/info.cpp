#include "info.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "exit_codes.h"
#include "probebake/probe_file.h"

namespace probebake {

int runInfo(const std::string& path, bool json) {
  std::vector<uint8_t> bytes;
  const Status read = readFile(path, &bytes);
  if (!read.isOk()) {
    std::fprintf(stderr, "error: %s\n", read.message().c_str());
    return exitCodeFor(read.code());
  }
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  if (!r.ok) {
    std::fprintf(stderr, "error: %s: %s\n", path.c_str(), r.error.c_str());
    return kExitBadInput;
  }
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
                f.version_major, f.version_minor, bytes.size());
    std::printf("  conventions: glTF world (+Y up, metres); radiance SH L2 (9 x RGB), ACN order, "
                "orthonormal, no Condon-Shortley phase; linear Rec.709; cd/m^2; window none\n");
    std::printf("  probes: %zu\n", f.positions.size());
    std::printf("  cells: %zu %s\n", f.cells.vertices.size(), dims[f.cells.dimension]);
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
    return kExitOk;
  }
  nlohmann::ordered_json j;
  j["file"] = path;
  j["version"] = {f.version_major, f.version_minor};
  j["conventions"] = {{"space", "gltf"},           {"sh_order", 2},
                      {"sh_ordering", "acn"},      {"sh_normalization", "orthonormal"},
                      {"condon_shortley", false},  {"quantity", "radiance"},
                      {"colour", "linear-rec709"}, {"units", "cd/m2"},
                      {"window", "none"}};
  j["probe_count"] = f.positions.size();
  j["cells"] = {{"dimension", f.cells.dimension}, {"count", f.cells.vertices.size()}};
  j["irradiance_error"] = {{"mean", mean}, {"worst", worst}};
  j["metadata"] = f.metadata;
  j["skipped_chunks"] = r.skipped_chunks;
  auto& probes = j["probes"] = nlohmann::ordered_json::array();
  for (size_t i = 0; i < f.positions.size(); ++i) {
    nlohmann::ordered_json p;
    p["id"] = i;
    p["position"] = f.positions[i];
    p["flags"] = f.stats[i].flags;
    p["samples"] = f.stats[i].samples;
    p["irradiance_error"] = f.stats[i].irradiance_error;
    auto& sh = p["radiance_sh"] = nlohmann::ordered_json::array();
    for (int k = 0; k < kShCoefficients; ++k)
      sh.push_back({f.radiance_sh[i][size_t(k * 3)], f.radiance_sh[i][size_t(k * 3 + 1)],
                    f.radiance_sh[i][size_t(k * 3 + 2)]});
    probes.push_back(std::move(p));
  }
  std::printf("%s\n", j.dump(1).c_str());
  return kExitOk;
}

}  // namespace probebake
