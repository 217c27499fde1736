// SPDX-License-Identifier: AGPL-3.0-or-later
// `probebake compare a.bin b.bin`: regression of probe files with idiff's thresholds and exit
// codes (OpenImageIO idiff: 0 match, 1 warning, 2 failure, 3 not comparable, 4 read error).
//
// The difference of probe p is irradianceDifference (probebake/irradiance_difference.h) of b
// against the reference a, each through its file's full encoding (L2, plus the bands 4 and 6
// it stores): max over the 6 axis normals and 3 channels of |E_b - E_a|, over
// a's peak axis irradiance, floored at 5% of the median peak of a's probes -- the measure
// probe priority and the held-out evaluation use, so thresholds mean the same in any scene's
// units and near-black probes do not dominate.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "core/json_text.h"
#include "probebake/irradiance_difference.h"
#include "verbs.h"

namespace probebake {
namespace {

constexpr int kCompareWarn = 1, kCompareFail = 2, kCompareMismatch = 3, kCompareReadError = 4;

// --json: the verdict and its numbers as one document (schema probebake.compare/1) on stdout.
int printJson(nlohmann::ordered_json j, const char* verdict, int code) {
  j["verdict"] = verdict;
  j["exit_code"] = code;
  std::printf("%s\n", jsonText(j, 1).c_str());
  return code;
}

}  // namespace

int runCompareVerb(int argc, char** argv) {
  CLI::App app{"Compare two probe files, with idiff's thresholds and exit codes.",
               "probebake compare"};
  std::string a_path, b_path;
  double fail = 1e-6, fail_percent = 0, hard_fail = INFINITY, warn = 1e-6, warn_percent = 0;
  int show = 10;
  bool json = false;
  app.add_option("a", a_path, "reference probe file")->required();
  app.add_option("b", b_path, "probe file to test")->required();
  app.add_option("--fail", fail, "a probe fails above this relative irradiance difference")
      ->default_val(fail);
  app.add_option("--failpercent", fail_percent, "allow this percentage of failing probes")
      ->default_val(fail_percent);
  app.add_option("--hardfail", hard_fail, "fail if any probe differs by more than this");
  app.add_option("--warn", warn, "a probe warns above this difference")->default_val(warn);
  app.add_option("--warnpercent", warn_percent, "allow this percentage of warning probes")
      ->default_val(warn_percent);
  app.add_option("--show", show, "list at most this many differing probes")->default_val(show);
  app.add_flag("--json", json, "print the verdict and its numbers as JSON (schema probebake.compare/1)");
  if (const auto stop = parseCommandLine(app, argc, argv, "compare")) return *stop;
  for (double v : {fail, fail_percent, hard_fail, warn, warn_percent})
    if (!(v >= 0))
      return usageError("compare", "a threshold is negative or NaN; thresholds are numbers >= 0");
  DecodeResult a, b;
  int code = 0;
  if (!loadProbeFile(a_path, &a, nullptr, &code) || !loadProbeFile(b_path, &b, nullptr, &code))
    return kCompareReadError;
  const auto& fa = a.file;
  const auto& fb = b.file;
  nlohmann::ordered_json j{{"schema", "probebake.compare/1"}, {"a", a_path}, {"b", b_path},
                           {"probes", fa.positions.size()},
                           {"thresholds", {{"fail", fail}, {"failpercent", fail_percent},
                                           {"hardfail", std::isinf(hard_fail) ? nlohmann::ordered_json() : nlohmann::ordered_json(hard_fail)},
                                           {"warn", warn}, {"warnpercent", warn_percent}}}};
  if (fa.positions.size() != fb.positions.size()) {
    if (json) {
      j["reason"] = "probe counts differ (" + std::to_string(fa.positions.size()) + " vs " +
                    std::to_string(fb.positions.size()) + ")";
      return printJson(j, "NOT COMPARABLE", kCompareMismatch);
    }
    std::printf("FAILURE: %s has %zu probes, %s has %zu: not comparable\n", a_path.c_str(),
                fa.positions.size(), b_path.c_str(), fb.positions.size());
    return kCompareMismatch;
  }
  for (size_t i = 0; i < fa.positions.size(); ++i)
    if (fa.positions[i] != fb.positions[i]) {
      if (json) {
        j["reason"] = "probe " + std::to_string(i) + " is at different positions";
        return printJson(j, "NOT COMPARABLE", kCompareMismatch);
      }
      std::printf("FAILURE: probe %zu is at %g,%g,%g in %s but %g,%g,%g in %s: not comparable\n",
                  i, fa.positions[i][0], fa.positions[i][1], fa.positions[i][2], a_path.c_str(),
                  fb.positions[i][0], fb.positions[i][1], fb.positions[i][2], b_path.c_str());
      return kCompareMismatch;
    }
  std::vector<std::pair<double, size_t>> diffs;
  size_t over_fail = 0, over_warn = 0, over_hard = 0;
  std::vector<AxisIrradiance> ea, eb;
  for (uint32_t i = 0; i < fa.positions.size(); ++i) {
    ea.push_back(axisIrradiance(fa, i));
    eb.push_back(axisIrradiance(fb, i));
  }
  const double floor = irradianceDifferenceFloor(ea);
  for (size_t i = 0; i < fa.positions.size(); ++i) {
    const double d = irradianceDifference(eb[i], ea[i], floor);
    over_fail += d > fail;
    over_warn += d > warn;
    over_hard += d > hard_fail;
    if (d > 0) diffs.push_back({d, i});
  }
  std::sort(diffs.begin(), diffs.end(), [](const auto& x, const auto& y) {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  });
  const double n = double(std::max<size_t>(1, fa.positions.size()));
  const double fail_pct = 100.0 * double(over_fail) / n, warn_pct = 100.0 * double(over_warn) / n;
  const bool failed = over_hard > 0 || fail_pct > fail_percent;
  const bool warned = !failed && warn_pct > warn_percent;
  if (json) {
    j["worst"] = diffs.empty() ? nlohmann::ordered_json()
                               : nlohmann::ordered_json{{"probe", diffs[0].second},
                                                        {"difference", diffs[0].first}};
    j["over_fail"] = over_fail;
    j["over_warn"] = over_warn;
    j["over_hardfail"] = over_hard;
    j["fail_percent"] = fail_pct;
    j["warn_percent"] = warn_pct;
    auto listed = nlohmann::ordered_json::array();
    for (size_t k = 0; k < diffs.size() && int(k) < show; ++k)
      listed.push_back({{"probe", diffs[k].second},
                        {"position", fa.positions[diffs[k].second]},
                        {"difference", diffs[k].first}});
    j["differing"] = listed;
    j["cells_differ"] = fa.cells.vertices != fb.cells.vertices;
    return failed ? printJson(j, "FAILURE", kCompareFail)
                  : warned ? printJson(j, "WARNING", kCompareWarn) : printJson(j, "PASS", kExitOk);
  }
  std::printf("Comparing %s and %s: %zu probes\n", a_path.c_str(), b_path.c_str(),
              fa.positions.size());
  if (!diffs.empty())
    std::printf("  worst difference %.6g at probe %zu; %zu probes (%.3g%%) over --fail %g, %zu "
                "(%.3g%%) over --warn %g\n",
                diffs[0].first, diffs[0].second, over_fail, fail_pct, fail, over_warn, warn_pct,
                warn);
  for (size_t k = 0; k < diffs.size() && int(k) < show; ++k) {
    const size_t i = diffs[k].second;
    std::printf("  probe %zu at %g,%g,%g differs by %.6g\n", i, fa.positions[i][0],
                fa.positions[i][1], fa.positions[i][2], diffs[k].first);
  }
  if (fa.cells.vertices != fb.cells.vertices)
    std::printf("  note: the cells differ (%zu vs %zu)\n", fa.cells.vertices.size(),
                fb.cells.vertices.size());
  if (failed) {
    std::printf("FAILURE\n");
    return kCompareFail;
  }
  if (warned) {
    std::printf("WARNING\n");
    return kCompareWarn;
  }
  std::printf("PASS\n");
  return kExitOk;
}

}  // namespace probebake
