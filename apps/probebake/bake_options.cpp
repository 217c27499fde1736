// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake_options.h"

#include <set>

#include "option_groups.h"

namespace probebake {

void addBakeOptions(CLI::App& app, BakeCommandLine* cl) {
  PipelineSettings& s = cl->settings;
  PresetOverrides& given = cl->given;
  app.add_option("scene", s.scene_path, "glTF 2.0 scene (.gltf or .glb)")->required();
  app.add_option("-o,--output", s.output_path,
                 "probe file to write, replaced atomically; '-' writes it to stdout after every "
                 "other output is committed")->required();
  app.add_option("--spacing", s.placement.grid.spacing,
                 "light-grid spacing in scene units (default: longest extent / --grid-divisions); the finest "
                 "spacing with --adaptive-levels; volumes without their own spacing use it")
      ->check(numberIn(0, 1e18, true));
  addEnumOption(app, "--placement", &s.placement.mode, kPlacementModes,
                "where probes go: grid (over the scene bounds), markers (authored probe nodes), "
                "volumes (authored volume grids + markers), positions (--positions); auto = "
                "positions if given, else the scene's volumes and markers if it has any, else grid");
  app.add_option("--adaptive-levels", given.adaptive_levels,
                                "grid placement: L octree levels, probes at --spacing near surfaces "
                                "and up to 2^L x coarser in empty space (0 = uniform grid; default: "
                                "the quality preset's, on the scene grid only; given, also inside "
                                "authored volumes)")
                     ->check(CLI::Range(0u, 8u));
  app.add_option("--feature-levels", given.feature_levels,
                                "grid placement with --adaptive-levels: F more octree levels where "
                                "surfaces meet (edges, corners, objects on a floor) and beside "
                                "lights (emissive surfaces), down to --spacing / 2^F there "
                                "(default: the quality preset's)")
                     ->check(CLI::Range(0u, 4u));
  app.add_flag("--wall-probes", s.placement.wall_probes,
               "grid and volume placement: probes on both faces of every wall thinner than the "
               "spacing, so that an engine reading the file without visibility (export --to "
               "godot or unity: plain barycentric weights) does not interpolate across the wall "
               "(docs/engine_exports.md); probebake's own reader does not need them");
  app.add_option("--positions", s.positions_path,
                 "JSON array of [x, y, z] (scene space): bake probes exactly there");
  app.add_option("--samples", given.samples,
                                 "fixed paths per probe (turns off --noise-target, and the preset's --target-error)")
                      ->check(CLI::Range(1u, 1u << 24));
  addEnumOption(app, "--quality", &cl->quality, kQualities,
                "preset trading bake time for end-to-end error (docs/accuracy.md): draft, default, "
                "final; sets --grid-divisions, --adaptive-levels, --feature-levels, --target-error, "
                "--noise-target, --min-samples, --max-samples and --visibility-resolution unless "
                "they are given");
  app.add_option("--grid-divisions", given.divisions,
                                 "grid cells along the scene's longest axis when --spacing is "
                                 "not given (default: the quality preset's)")
                      ->check(CLI::Range(1u, 4096u));
  app.add_option("--target-error", given.end_to_end_target,
                                  "end-to-end target: the p95 over held-out points of each "
                                  "point's max |E - E_exact| / peak; rounds of measurement add "
                                  "probes where it is missed (default: the preset's; 0 = off; "
                                  "off with --samples, --positions or --reference)")
                       ->check(numberIn(0.0, 1.0));
  app.add_option("--target-rounds", s.end_to_end_rounds, "end-to-end target: measurement rounds at most")
      ->default_val(s.end_to_end_rounds)->check(CLI::Range(1u, 16u));
  app.add_option("--noise-target", given.noise_target,
                                    "stop each probe when its relative irradiance standard error "
                                    "is this low (default: the quality preset's; probes read where they sit, at "
                                    "markers and --positions, get a twentieth of the end-to-end target: 0.5% at "
                                    "the default)")
                         ->check(numberIn(0.0, 1.0));
  app.add_option("--min-samples", given.min_samples,
                                   "paths per probe before the first check (default: the preset's)")
                        ->check(CLI::Range(2u, 1u << 24));
  app.add_option("--max-samples", given.max_samples,
                                   "paths per probe at most (default: the preset's)")
                        ->check(CLI::Range(2u, 1u << 24));
  app.add_option("--seed", s.bake.seed, "random seed")->default_val(s.bake.seed);
  app.add_option("--max-bounces", s.bake.max_bounces, "path length cap (Russian roulette ends "
                                                      "most paths earlier)")
      ->default_val(s.bake.max_bounces)
      ->check(CLI::Range(1u, 1024u));
  addRunOptions(app, &cl->run);
  addSceneOptions(app, &s, &cl->scene);
  app.add_option("--prune-error", s.priority.prune_error,
                 "probe priority: after the bake, drop probes whose neighbours predict them within "
                 "this relative irradiance error (leave-one-out); 0 = off")
      ->default_val(0)
      ->check(numberIn(0.0, 1.0));
  app.add_option("--refine-error", s.priority.refine_error,
                 "probe priority: add probes where directly baked checkpoints differ from the "
                 "interpolation by more than this; 0 = off")
      ->default_val(0)
      ->check(numberIn(0.0, 10.0));
  app.add_option("--max-probes", cl->max_probes, "at most this many probes (placement and refinement)")
      ->default_val(cl->max_probes)
      ->check(CLI::Range(size_t(1), size_t(50000000)));
  app.add_option("--evaluate", s.evaluate_points,
                 "bake N held-out checkpoints and report the interpolation error there")
      ->default_val(0)
      ->check(CLI::Range(size_t(0), size_t(100000)));
  app.add_option("--debug-dir", s.debug_dir,
                 "write EXR debug images here: sphere_atlas, view, slice_x/y/z, and placement.json");
  app.add_flag("--no-validity", cl->no_validity,
               "keep grid and volume probes that lie inside geometry (default: relocate or drop them)");
  addEnumOption(app, "--view", &s.view, kViewFroms,
                "with --debug-dir: view.exr from the scene's first glTF camera (camera, the "
                "default; automatic when it has none) or always from the automatic one (auto)");
  app.add_flag("--png", s.png, "also tone-mapped PNG previews beside the debug EXRs");
  app.add_option("--debug-probe", s.debug_probes,
                 "with --debug-dir: irradiance map probe_<id>.exr of these probes");
  app.add_option("--reference", s.reference_path,
                 "with --debug-dir: error_atlas.exr against this probe file (same positions)");
  addEnumOption(app, "--estimator", &s.bake.estimator, kEstimators,
                "plain (random directions, no light sampling), ld (low-discrepancy directions), "
                "nee (+ light sampling), mis (+ multiple importance sampling)");
  app.add_option("--feedback-passes", s.feedback_passes,
                 "indirect light from the previous pass's probes (DDGI-style), K passes; 0 = "
                 "full path tracing")
      ->default_val(0)
      ->check(CLI::Range(0u, 64u));
  addEnumOption(app, "--radiance-cache", &s.radiance_cache, kRadianceCacheModes,
                 "a cache of surface irradiance shared by every probe's paths (docs/performance.md \"Radiance "
                 "cache\"): auto (bounce when it costs no more rays than the probes' paths), off "
                 "(full paths), bounce (paths end one bounce after the probe's first hit), hit (at the "
                 "first hit: fastest, the cache's blur unfiltered)");
  app.add_option("--cache-resolution", s.cache.resolution,
                 "radiance cache cells along the scene's longest extent")
      ->default_val(s.cache.resolution)
      ->check(CLI::Range(1u, 100000u));
  app.add_option("--clamp", s.bake.clamp,
                 "firefly clamp on the radiance of each probe direction, cd/m^2 (biased; "
                 "recorded in the file); 0 = off")
      ->default_val(0)
      ->check(numberIn(0.0, 1e30));
  app.add_option("--visibility-resolution", given.visibility_resolution,
                                  "per-probe depth-moment map (R x R texels) that lets the run "
                                  "time ignore probes behind walls; 0 = none (default: the "
                                  "preset's)")
                       ->check(CLI::Range(0u, 64u));
  addEnumOption(app, "--visibility-encoding", &s.visibility_encoding, kVisibilityEncodings,
                 "how the file stores the depth maps: compact (float16, only the probes whose "
                 "cells something occludes; file 1.2, chunk VIS1) or full (float32, every probe; "
                 "chunk VIS0, for readers of file 1.1)");
  addEnumOption(app, "--punctual", &s.punctual, kPunctualStorages,
                 "point, spot and sun lights seen from a probe: exact (also stored beside the SH, "
                 "chunk PNC0, so a reader of it adds what the bands miss of them: file 1.2) or sh "
                 "(only in the SH); --dering implies sh");
  app.add_option("--shadow-map-resolution", s.shadow_map_resolution,
                 "texels along the longer side of each sun's shadow map, stored with the exact "
                 "punctual lights (chunk PSM0, file 1.3) so a reader takes the sun's shadow at the "
                 "point from it; 0: none (interpolated between probes)")
      ->default_val(s.shadow_map_resolution)
      ->check(CLI::Range(0u, 16384u));
  addEnumOption(app, "--denoise", &s.denoise, kDenoiseModes,
                 "shrink each probe's Monte Carlo SH towards what its cell neighbours predict "
                 "for it, where they agree within the noise (docs/performance.md \"Denoising between probes\"): "
                 "auto (when the end-to-end target's last round measures it closer to the truth), "
                 "on, off");
  addEnumOption(app, "--fit", &s.fit, kFitModes,
                 "fit the probe values to what the reader interpolates between them, from short "
                 "direct estimates at points of their own (docs/accuracy.md \"Fitted probe values\"): "
                 "auto (when the end-to-end target's last round measures it closer to the truth), "
                 "on, off");
  app.add_option("--fit-samples", s.fit_settings.samples,
                 "paths per estimate of the fit")
      ->default_val(s.fit_settings.samples)
      ->check(CLI::Range(1u, 1u << 20));
  app.add_option("--fit-points", s.fit_settings.points_per_probe,
                 "estimates of the fit per probe")
      ->default_val(s.fit_settings.points_per_probe)
      ->check(numberIn(0.0, 64.0));
  app.add_flag("--dering", s.dering,
               "window each probe's SH just enough that its irradiance is nowhere negative "
               "(recorded per probe)");
  app.add_flag("--sh-half", s.sh_half, "store SH as float16 (half the size, ~3 digits)");
  addEnumOption(app, "--sh-order", &s.sh_order, kShOrderModes,
                 "per-probe SH order: auto (bands 4 and 6 only where L2 misses the probe's exact "
                 "irradiance by more than --sh-order-error; probes that need only bands 0 or 0-1 "
                 "marked 0 or 1), or 2, 4, 6 for every probe");
  app.add_option("--sh-order-error", s.sh_order_error,
                 "auto SH order: the representation error (of the probe's peak irradiance) that "
                 "L2 may leave before band 4 is stored")
      ->default_val(s.sh_order_error)
      ->check(numberIn(0.0, 1.0));
  app.add_option("--checkpoint", s.checkpoint_dir,
                 "write the plan and each baked slice to this folder as they finish; the same "
                 "bake started again takes them up (docs/scale.md)");
  app.add_option("--report", s.report_path,
                 "write a JSON report (schema probebake.report/1, docs/schemas/): scene counts, "
                 "warnings with their codes, cells, per-probe paths and error, stage times and "
                 "memory; '-' writes it to stdout");
  app.add_flag("--dry-run", cl->dry_run,
               "place the probes and estimate the bake (probes, paths, rays, memory, time from "
               "a short calibration bake of up to 16 probes) as JSON on stdout (schema "
               "probebake.dryrun/1); write nothing");
  app.add_flag("--if-changed", cl->if_changed,
               "when the output is a probe file this build baked with these options from these "
               "bytes (its META inputs_hash: the scene and every file its import reads, "
               "positions, environment, config), say so and exit 0, writing nothing; else "
               "bake (docs/runtime_and_outputs.md \"Rebuilds\")");
  app.set_config("--config", "",
                 "read options from a TOML file (key = value, the long option names without "
                 "dashes; the command line wins; an unknown key is an error)");
  app.allow_config_extras(CLI::config_extras_mode::error);  // a misspelt key is an error
}

bool finishBakeOptions(BakeCommandLine* cl, std::string* error) {
  PipelineSettings& s = cl->settings;
  applyQuality(cl->quality, cl->given, &s);
  s.placement.validity = !cl->no_validity;
  s.placement.grid.max_probes = cl->max_probes;
  s.priority.max_probes = cl->max_probes;
  s.threads = cl->run.threads;
  return finishSceneOptions(cl->scene, &s, error);
}

namespace {

// Options (by CLI11's name, the long one) that say where a run writes or how it talks.
bool isRunOption(const CLI::Option& o) {
  static const std::set<std::string> names = {"--output",    "--threads",    "--progress", "--quiet",
                                              "--verbose",   "--report",     "--debug-dir", "--png",
                                              "--checkpoint", "--if-changed", "--dry-run"};
  return names.count(o.get_name()) > 0;
}

}  // namespace

std::vector<std::string> planArgs(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string name = a.substr(0, a.find('='));
    const CLI::Option* o = name.size() > 1 && name[0] == '-' ? app.get_option_no_throw(name) : nullptr;
    if (o && isRunOption(*o)) {
      if (name == a && o->get_items_expected_min() > 0) ++i;  // the value is the next argument
      continue;
    }
    out.push_back(a);
  }
  return out;
}

std::string bakeOptionsText(const CLI::App& app) {
  static const std::set<std::string> not_options = {"scene", "--config", "--positions", "--env",
                                                    "--reference", "--help", "--version"};
  std::string text;
  for (const CLI::Option* o : app.get_options()) {
    if (o->count() == 0 || isRunOption(*o) || not_options.count(o->get_name())) continue;
    text += o->get_name();
    for (const std::string& v : o->results()) text += "=" + v;
    text += "\n";
  }
  return text;
}

}  // namespace probebake
