// SPDX-License-Identifier: AGPL-3.0-or-later
// `probebake evaluate PROBES.bin SCENE`: the error an engine shows with this probe file, at
// held-out free-air points (or the user's own), against exact irradiance estimated there
// (lib/evaluate/end_to_end.h). Prints a summary; --json and --csv write the details.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>

#include "cli_util.h"
#include "core/json_text.h"
#include "option_groups.h"
#include "core/atomic_file.h"
#include "core/image_io.h"
#include "exit_codes.h"
#include "output/evaluation_report.h"
#include "pipeline/evaluate_file.h"
#include "verbs.h"

namespace probebake {
int runEvaluateVerb(int argc, char** argv) {
  CLI::App app{"Measure a probe file as an engine reads it, against exact irradiance at points "
               "where no probe sits.",
               "probebake evaluate"};
  EvaluateRequest r;
  std::string json_path, csv_path;
  SceneOptions scene;
  RunOptions run;
  bool all_points = false;
  app.add_option("probes", r.probes_path, "probes.bin to measure")->required();
  app.add_option("scene", r.scene.scene_path, "the glTF scene it was baked from")->required();
  app.add_option("--points", r.points_path,
                 "JSON positions file of points to measure at (default: held-out free-air points)");
  app.add_flag("--at-probes", r.at_probes,
               "measure at the file's own probe positions: each point reads its own probe, so "
               "the error is the probe's encoding and noise (markers, --positions)")
      ->excludes("--points");
  app.add_option("--count", r.end_to_end.points,
                 "held-out points in free air when --points is not given (at least 2% of the "
                 "scene's size from any surface)")
      ->default_val(r.end_to_end.points)->check(CLI::Range(size_t(1), size_t(1) << 20));
  addEnumOption(app, "--reader", &r.reader, kReaders,
                "whose reading of the file is scored: probebake (what sample gives: visibility, "
                "bands 4 and 6, exact punctual lights, sun shadow maps), l2 (an engine's: bands "
                "0-2, plain barycentric weights, none of the rest; what the Godot and Unity "
                "exports carry) or godot (Godot 4's reading of export --to godot: its BSP's "
                "tetrahedron, each barycentric clamped to [0, 1], nothing outside its bounds)");
  app.add_option("--standing", r.end_to_end.standing,
                 "and held-out points where objects stand, 5-50 cm above upward-facing surfaces "
                 "(reported apart as the standing band); 0: none")
      ->default_val(r.end_to_end.standing)->check(CLI::Range(size_t(0), size_t(1) << 20));
  CLI::Option* samples =
      app.add_option("--samples", r.end_to_end.samples,
                     "paths per point for its exact irradiance (with --at-probes: 131072, for a "
                     "truth less noisy than probes baked to 0.5%)")
          ->default_val(r.end_to_end.samples)->check(CLI::Range(1u, 1u << 24));
  app.add_option("--seed", r.end_to_end.seed, "seed of the held-out points and their bakes")
      ->default_val(r.end_to_end.seed);
  addSceneOptions(app, &r.scene, &scene);
  addRunOptions(app, &run);
  app.add_option("--json", json_path, "write the evaluation as JSON to this file ('-': stdout)");
  app.add_option("--csv", csv_path, "write one row per point to this CSV file ('-': stdout)");
  std::string slice_path;
  app.add_option("--slice", slice_path,
                 "also write an EXR slice of the error at --slice-y (R = G = B = each point's max "
                 "error; representation, interpolation, leak channels)");
  app.add_option("--slice-y", r.slice_y, "height of the slice (default: the middle of the bounds)");
  app.add_option("--slice-columns", r.slice_columns, "slice width in points")
      ->default_val(64)->check(CLI::Range(2, 1024));
  app.add_flag("--all-points", all_points, "list every point in the JSON, not just the worst");
  if (const auto stop = parseCommandLine(app, argc, argv, "evaluate")) return *stop;
  if (r.at_probes && samples->count() == 0) r.end_to_end.samples = 131072;
  std::string error;
  if (!finishSceneOptions(scene, &r.scene, &error)) return usageError("evaluate", error);
  r.scene.threads = run.threads;
  if (!json_path.empty() && json_path == csv_path)
    return usageError("evaluate", "--json and --csv name the same file");
  if (const auto stop = checkVerbOutputs("evaluate", {json_path, csv_path, slice_path},
                                         {r.probes_path, r.scene.scene_path, r.points_path, r.scene.env_path}))
    return *stop;
  if (slice_path.empty()) r.slice_columns = 0;
  if (slice_path == kStdout) return usageError("evaluate", "--slice -: the slice is an EXR file, not stdout");
  if (!std::isnan(r.slice_y) && !std::isfinite(r.slice_y))
    return usageError("evaluate", "--slice-y: expected a finite height");
  Reporter reporter(reporterMode(run), run.verbose);
  EndToEndResult result;
  Image slice;
  Status s = runEvaluation(r, reporter, &result, &slice);
  if (s.isOk() && !slice_path.empty())
    s = writeAtomically(slice_path, [&](const std::string& tmp) {
      return writeExrTemporary(slice, tmp, slice_path);
    });
  if (s.isOk() && !json_path.empty()) {
    nlohmann::ordered_json j = endToEndJson(result, r.end_to_end, all_points);
    j["reader"] = nameOf(kReaders, r.reader);
    s = writeOrPrint(json_path, jsonText(j, 1) + "\n");
  }
  if (s.isOk() && !csv_path.empty()) s = writeOrPrint(csv_path, endToEndCsv(result));
  if (!s.isOk()) {
    printError(s.message());
    return exitCodeFor(s.code());
  }
  if (!run.quiet && json_path != "-" && csv_path != "-") {
    std::printf("%s: %zu points (%zu outside the hull): end-to-end RMS %.2f%%, max %.2f%% of the "
                "point's peak; per point p95 of the max %.2f%%\n",
                r.probes_path.c_str(), result.points.size(), result.outside_hull, 100 * result.rms,
                100 * result.max, 100 * result.point_max.p95);
    std::printf("  split (RMS): representation %.2f%%, interpolation %.2f%% (probe noise ~%.2f%%), "
                "leak %.2f%%; reference noise %.2f%%\n",
                100 * result.representation, 100 * result.interpolation, 100 * result.noise,
                100 * result.leak, 100 * result.reference_noise);
    for (size_t b = 0; b < result.bands.size(); ++b)
      if (result.bands[b].point_max.count > 0)
        std::printf("  %s: %zu points, RMS %.2f%%, per point p95 of the max %.2f%%, max %.2f%%\n",
                    kPointBandNames[b], result.bands[b].point_max.count, 100 * result.bands[b].rms,
                    100 * result.bands[b].point_max.p95, 100 * result.bands[b].point_max.max);
    for (size_t k = 0; k < std::min<size_t>(3, result.worst.size()); ++k) {
      const PointError& e = result.points[result.worst[k]];
      std::printf("  worst: %.4g,%.4g,%.4g max %.1f%% (%s)\n", e.at.x, e.at.y, e.at.z,
                  100 * e.max, e.cause.c_str());
    }
  }
  return kExitOk;
}

}  // namespace probebake
