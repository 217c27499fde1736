// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/evaluation_report.h"

#include <cstdio>

namespace probebake {
namespace {

nlohmann::ordered_json vectors(const std::vector<glm::vec3>& v) {
  auto out = nlohmann::ordered_json::array();
  for (const auto& x : v) out.push_back({x.x, x.y, x.z});
  return out;
}

nlohmann::ordered_json pointJson(const PointError& e, bool irradiance) {
  nlohmann::ordered_json j = {{"at", {e.at.x, e.at.y, e.at.z}},
          {"peak_lux", e.peak},
          {"rms", e.rms},
          {"max", e.max},
          {"representation", e.representation},
          {"interpolation", e.interpolation},
          {"leak", e.leak},
          {"noise", e.noise},
          {"reference_noise", e.reference_noise},
          {"inside_hull", e.inside},
          {"clearance", e.clearance},
          {"probe_distance", e.spacing},
          {"band", kPointBandNames[size_t(e.band)]},
          {"cause", e.cause}};
  if (irradiance) {
    j["irradiance_exact"] = vectors(e.exact);
    j["irradiance_exact_stderr"] = vectors(e.exact_stderr);
    j["irradiance_file"] = vectors(e.file);
  }
  return j;
}

nlohmann::ordered_json summaryJson(const ErrorSummary& s) {
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"mean", s.mean}};
}

}  // namespace

nlohmann::ordered_json endToEndJson(const EndToEndResult& r, const EndToEndSettings& settings,
                                    bool points) {
  nlohmann::ordered_json j;
  j["schema"] = "probebake.evaluate/1";
  j["metric"] =
      "|E_file(n) - E_exact(n)| / peak over the 26 evaluation normals and RGB at each point, "
      "E_exact the direct cosine-weighted irradiance, peak its largest value at the point";
  auto& normals = j["normals"] = nlohmann::ordered_json::array();
  for (const auto& n : evaluationNormals()) normals.push_back({n.x, n.y, n.z});
  j["points"] = r.points.size();
  j["floor_lux"] = r.floor;
  j["samples_per_point"] = settings.samples;
  j["outside_hull"] = r.outside_hull;
  j["rms"] = r.rms;
  j["max"] = r.max;
  j["per_point_rms"] = summaryJson(r.point_rms);
  j["per_point_max"] = summaryJson(r.point_max);
  auto& bands = j["bands"] = nlohmann::ordered_json::object();
  for (size_t b = 0; b < r.bands.size(); ++b)
    bands[kPointBandNames[b]] = {{"points", r.bands[b].point_max.count},
                                 {"rms", r.bands[b].rms},
                                 {"per_point_max", summaryJson(r.bands[b].point_max)}};
  j["split_rms"] = {{"representation", r.representation},
                    {"interpolation", r.interpolation},
                    {"leak", r.leak},
                    {"probe_noise_estimate", r.noise},
                    {"reference_noise", r.reference_noise}};
  auto& worst = j["worst"] = nlohmann::ordered_json::array();
  for (size_t i : r.worst) worst.push_back(pointJson(r.points[i], false));
  if (points) {
    auto& all = j["all_points"] = nlohmann::ordered_json::array();
    for (const auto& e : r.points) all.push_back(pointJson(e, true));
  }
  return j;
}

std::string endToEndCsv(const EndToEndResult& r) {
  std::string out =
      "x,y,z,peak_lux,rms,max,representation,interpolation,leak,noise,reference_noise,"
      "inside_hull,clearance,probe_distance,cause\n";
  char line[512];
  for (const auto& e : r.points) {
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%.6g,%.6g,\"%s\"\n",
                  e.at.x, e.at.y, e.at.z, e.peak, e.rms, e.max, e.representation,
                  e.interpolation, e.leak, e.noise, e.reference_noise, int(e.inside),
                  e.clearance, e.spacing, e.cause.c_str());
    out += line;
  }
  return out;
}

}  // namespace probebake
