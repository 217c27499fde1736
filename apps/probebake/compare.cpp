// `probebake compare a.bin b.bin`: regression of probe files with idiff's thresholds and exit
// codes (OpenImageIO idiff: 0 match, 1 warning, 2 failure, 3 not comparable, 4 read error).
//
// The difference of probe p is max over the 6 axis normals and 3 channels of
// |E_a(n) - E_b(n)| / max(E_max_a, E_max_b), with E_max the probe's largest axis irradiance:
// a relative irradiance difference, so thresholds mean the same in any scene's units.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>

#include "cli_util.h"
#include "probebake/sh.h"
#include "verbs.h"

namespace probebake {
namespace {

constexpr int kCompareWarn = 1, kCompareFail = 2, kCompareMismatch = 3, kCompareReadError = 4;

double probeDifference(const ShRgb& a, const ShRgb& b) {
  double worst = 0, scale = 0;
  for (const auto& n : kAxisNormals) {
    const auto ea = irradianceFromRadianceSh(a, n[0], n[1], n[2]);
    const auto eb = irradianceFromRadianceSh(b, n[0], n[1], n[2]);
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(ea[size_t(c)]) - double(eb[size_t(c)])));
      scale = std::max({scale, double(ea[size_t(c)]), double(eb[size_t(c)])});
    }
  }
  if (worst == 0) return 0;
  return scale > 0 ? worst / scale : INFINITY;
}

}  // namespace

int runCompareVerb(int argc, char** argv) {
  CLI::App app{"Compare two probe files, with idiff's thresholds and exit codes.",
               "probebake compare"};
  std::string a_path, b_path;
  double fail = 1e-6, fail_percent = 0, hard_fail = INFINITY, warn = 1e-6, warn_percent = 0;
  int show = 10;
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return usageError("compare", e.what());
  }
  DecodeResult a, b;
  int code = 0;
  if (!loadProbeFile(a_path, &a, nullptr, &code) || !loadProbeFile(b_path, &b, nullptr, &code))
    return kCompareReadError;
  const auto& fa = a.file;
  const auto& fb = b.file;
  if (fa.positions.size() != fb.positions.size()) {
    std::printf("FAILURE: %s has %zu probes, %s has %zu: not comparable\n", a_path.c_str(),
                fa.positions.size(), b_path.c_str(), fb.positions.size());
    return kCompareMismatch;
  }
  for (size_t i = 0; i < fa.positions.size(); ++i)
    if (fa.positions[i] != fb.positions[i]) {
      std::printf("FAILURE: probe %zu is at %g,%g,%g in %s but %g,%g,%g in %s: not comparable\n",
                  i, fa.positions[i][0], fa.positions[i][1], fa.positions[i][2], a_path.c_str(),
                  fb.positions[i][0], fb.positions[i][1], fb.positions[i][2], b_path.c_str());
      return kCompareMismatch;
    }
  std::vector<std::pair<double, size_t>> diffs;
  size_t over_fail = 0, over_warn = 0, over_hard = 0;
  for (size_t i = 0; i < fa.positions.size(); ++i) {
    const double d = probeDifference(fa.radiance_sh[i], fb.radiance_sh[i]);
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
  if (over_hard > 0 || fail_pct > fail_percent) {
    std::printf("FAILURE\n");
    return kCompareFail;
  }
  if (warn_pct > warn_percent) {
    std::printf("WARNING\n");
    return kCompareWarn;
  }
  std::printf("PASS\n");
  return kExitOk;
}

}  // namespace probebake
