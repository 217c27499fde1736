// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/engine_export.h"
#include "core/json_text.h"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "output/godot_bsp.h"
#include "output/provenance.h"
#include "output/sh_json.h"
#include "probebake/engine_sh.h"

namespace probebake {
namespace {

using Json = nlohmann::ordered_json;


// What the probes hold of the scene's lights, as the file records it (META light_bake: one
// mode per light in scene order), for the engine side: a light baked `indirect` must be
// real-time there (Unity Mixed or Realtime, Godot Dynamic), or its direct light is missing.
std::string lightBakeOf(const ProbeFile& f) {
  const std::string modes = metadataValue(f.metadata, "light_bake");
  return modes.empty() ? "all" : modes;
}

// Unity's JsonUtility reads flat arrays of numbers, not nested ones: positions as x, y, z per
// probe, coefficients as 27 floats per probe (sh[channel, k] at channel * 9 + k).
Json unityExport(const ProbeFile& f) {
  Json positions = Json::array(), coefficients = Json::array();
  for (size_t i = 0; i < f.positions.size(); ++i) {
    for (float v : unityFromGltf(f.positions[i])) positions.push_back(v);
    for (float v : unityShFromRadianceSh(f.radiance_sh[i])) coefficients.push_back(v);
  }
  return Json{{"schema", "probebake.unity/1"},
              {"frame", "Unity: left-handed, +Y up, metres; glTF (x, y, z) -> (-x, y, z)"},
              {"convention", "SphericalHarmonicsL2 sh[channel, k] = coefficients[probe * 27 + "
                             "channel * 9 + k]; premultiplied; evaluates to E/pi"},
              {"units", "E/pi in cd/m^2 (outgoing radiance of a white Lambertian surface)"},
              {"lights", lightBakeOf(f)},
              {"count", f.positions.size()},
              {"positions", positions},
              {"coefficients", coefficients}};
}

Json jsonExport(const ProbeFile& f) {
  Json probes = Json::array();
  for (size_t i = 0; i < f.positions.size(); ++i) {
    Json p{{"position", f.positions[i]}, {"sh", shRowsJson(f.radiance_sh[i])}};
    if (i < f.stats.size()) {
      const ProbeStats& s = f.stats[i];
      p["valid"] = (s.flags & kProbeValid) != 0;
      p["relocated"] = (s.flags & kProbeRelocated) != 0;
      p["samples"] = s.samples;
      p["irradiance_error"] = s.irradiance_error;
      p["offset"] = s.offset;
      p["window"] = s.window;
    }
    if (!f.sh_order.empty()) p["sh_order"] = f.sh_order[i];
    probes.push_back(std::move(p));
  }
  const char* kinds[] = {"single probe", "segments", "triangles", "tetrahedra"};
  Json cells{{"dimension", f.cells.dimension}, {"kind", kinds[f.cells.dimension & 3]}};
  Json vertices = Json::array(), neighbours = Json::array();
  const size_t corners = size_t(f.cells.dimension) + 1;
  for (size_t c = 0; c < f.cells.vertices.size(); ++c) {
    vertices.push_back(std::vector<uint32_t>(f.cells.vertices[c].begin(),
                                             f.cells.vertices[c].begin() + long(corners)));
    neighbours.push_back(std::vector<int32_t>(f.cells.neighbours[c].begin(),
                                              f.cells.neighbours[c].begin() + long(corners)));
  }
  cells["vertices"] = vertices;
  cells["neighbours"] = neighbours;
  return Json{{"schema", "probebake.export/1"},
              {"file_version", std::to_string(f.version_major) + "." + std::to_string(f.version_minor)},
              {"frame", "glTF: right-handed, +Y up, metres"},
              {"convention", "radiance SH L2, real orthonormal, ACN order, no Condon-Shortley "
                             "phase; sh[k] = [R, G, B]; E(n) = sum A_l sh[k] Y_k(n), "
                             "A = (pi, 2pi/3, pi/4)"},
              {"units", "radiance cd/m^2, linear Rec.709"},
              {"window", f.window == ShWindow::kNone ? "none" : "per-probe gaussian"},
              {"count", f.positions.size()},
              {"probes", probes},
              {"cells", cells},
              {"metadata", f.metadata}};
}

// One of Godot's packed arrays, "Name(a, b, c)"; floats as 9 significant digits, which
// round-trip exactly.
class Packed {
 public:
  Packed(std::ostringstream& o, const char* key, const char* type) : o_(o) {
    o_ << "\"" << key << "\": " << type << "(";
  }
  ~Packed() { o_ << ")"; }
  Packed& operator<<(float v) { return item(formatFloat(v)); }
  Packed& operator<<(int64_t v) { return item(std::to_string(v)); }

 private:
  Packed& item(const std::string& text) {
    o_ << (first_ ? "" : ", ") << text;
    first_ = false;
    return *this;
  }
  std::ostringstream& o_;
  bool first_ = true;
};

// LightmapGIData's probe data (its _set_probe_data keys, in its order): bounds, the BSP,
// points, 9 Colors a probe (radiance SH / pi, alpha 0 as Godot's lightmapper leaves it),
// tetrahedra. Needs 3-D cells (so at least four probes).
std::string godotExport(const ProbeFile& f) {
  std::ostringstream o;
  o << "[gd_resource type=\"LightmapGIData\" format=3]\n\n"
    << "; probebake export --to godot: " << f.positions.size() << " probes, "
    << f.cells.vertices.size() << " tetrahedra (docs/engine_exports.md); lights baked: "
    << lightBakeOf(f) << "\n\n"
    << "[resource]\nprobe_data = {\n\"baked_exposure\": 1.0,\n";
  // Godot lights no object whose centre lies outside `bounds`: the scene's space, where
  // objects move (META space; the probes sit inside walls by a few centimetres, and their own
  // box left every object near a wall, floor or ceiling unlit), with the probes.
  const GodotBounds b = godotBounds(f.positions, f.metadata);
  const std::array<float, 3>& lo = b.lo;
  const std::array<float, 3>& hi = b.hi;
  {
    Packed bounds(o, "bounds", "AABB");
    bounds << lo[0] << lo[1] << lo[2] << hi[0] - lo[0] << hi[1] - lo[1] << hi[2] - lo[2];
  }
  o << ",\n";
  {
    Packed bsp(o, "bsp", "PackedInt32Array");
    for (const GodotBspNode& n : buildGodotBsp(f.positions, f.cells.vertices)) {
      for (float v : n.plane) {
        int32_t bits;
        std::memcpy(&bits, &v, 4);
        bsp << int64_t(bits);
      }
      bsp << int64_t(n.over) << int64_t(n.under);
    }
  }
  o << ",\n\"interior\": false,\n";
  {
    Packed points(o, "points", "PackedVector3Array");
    for (const auto& p : f.positions) points << p[0] << p[1] << p[2];
  }
  o << ",\n";
  {
    Packed sh(o, "sh", "PackedColorArray");
    for (const ShRgb& l : f.radiance_sh) {
      const auto g = godotShFromRadianceSh(l);
      for (size_t k = 0; k < 27; k += 3) sh << g[k] << g[k + 1] << g[k + 2] << 0.0f;
    }
  }
  o << ",\n";
  {
    Packed tets(o, "tetrahedra", "PackedInt32Array");
    for (const auto& c : f.cells.vertices)
      for (uint32_t v : c) tets << int64_t(v);
  }
  o << "\n}\n";
  return o.str();
}

}  // namespace

std::string exportProbeFile(const ProbeFile& file, ExportTarget target) {
  if (target == ExportTarget::kGodot) return godotExport(file);
  const Json j = target == ExportTarget::kUnity ? unityExport(file) : jsonExport(file);
  return jsonText(j, 1) + "\n";
}

}  // namespace probebake
