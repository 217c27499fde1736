// SPDX-License-Identifier: AGPL-3.0-or-later
// probebake: glTF scene in, probes.bin (+ EXR debug images) out. This file only dispatches
// the verbs, parses the command line (bake_options.h), calls lib/, and maps the result to an
// exit code.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <sstream>

#include "bake_options.h"
#include "core/interrupt.h"
#include "core/json_text.h"
#include "cli_util.h"
#include "exit_codes.h"
#include "pipeline/dry_run.h"
#include "pipeline/pipeline.h"
#include "pipeline/validate_settings.h"
#include "verbs.h"

namespace {

constexpr const char* kAbout =
    "probebake: offline light-probe baker. Bakes L2 spherical-harmonic irradiance probes\n"
    "for a glTF 2.0 scene and writes a probe file for run-time interpolation.\n\n"
    "  probebake scene.gltf -o probes.bin [options]\n"
    "  probebake info probes.bin [--json] [--probes]\n"
    "  probebake sample probes.bin --at x,y,z [--normal nx,ny,nz] [--json]\n"
    "  probebake compare a.bin b.bin [--fail F] [--failpercent P] [--hardfail H]\n"
    "  probebake evaluate probes.bin scene.gltf [--points FILE] [--json F] [--csv F]\n"
    "  probebake export probes.bin --to unity|godot|json -o OUT\n"
    "  probebake plan scene.gltf -o plan.pbp [options]   (a sharded bake: docs/scale.md)\n"
    "  probebake bake-shard plan.pbp --shard I/N -o shard.I.bin\n"
    "  probebake merge plan.pbp shard.*.bin -o probes.bin\n";

// --dry-run: the estimate as one JSON document on stdout (docs/schemas/dryrun.schema.json).
int printDryRun(const probebake::PipelineSettings& settings, probebake::Reporter& reporter) {
  using namespace probebake;
  DryRun d;
  const Status s = dryRun(settings, reporter, &d);
  if (!s.isOk()) {
    printError(s.message());
    return exitCodeFor(s.code());
  }
  nlohmann::ordered_json stages = nlohmann::ordered_json::array();
  for (const auto& [name, bytes] : d.memory_stages)
    stages.push_back({{"name", name}, {"estimate_bytes", bytes}});
  const nlohmann::ordered_json j = {
      {"schema", "probebake.dryrun/1"},
      {"placement", d.placement},
      {"candidates", d.candidates},
      {"probes", d.probes},
      {"triangles", d.triangles},
      {"paths_per_probe", {{"min", d.paths_min}, {"max", d.paths_max}}},
      {"end_to_end_paths_max", d.extra_paths},
      {"visibility_rays", d.visibility_rays},
      {"radiance_cache", {{"mode", nameOf(kRadianceCacheModes, d.radiance_cache)},
                          {"expected_rays", d.cache_rays}}},
      {"calibration", {{"probes", d.calibration_probes}, {"paths_per_probe", d.calibration_paths},
                       {"rays_per_path", d.rays_per_path}, {"rays_per_second", d.rays_per_second}}},
      {"rays", {{"min", d.rays_min}, {"max", d.rays_max}}},
      {"seconds", {{"min", d.seconds_min}, {"max", d.seconds_max}}},
      {"memory", {{"estimate_bytes", d.memory_estimate},
                  {"available_bytes", d.memory_available == UINT64_MAX
                                          ? nlohmann::ordered_json()
                                          : nlohmann::ordered_json(d.memory_available)},
                  {"fits", d.memory_estimate <= d.memory_available},
                  {"stages", stages}}}};
  std::printf("%s\n", jsonText(j, 1).c_str());
  return kExitOk;
}

int run(int argc, char** argv) {
  using namespace probebake;
  const std::string verb = argc >= 2 ? argv[1] : "";
  installInterruptHandlers();  // every verb: stopped, it exits 130 and writes nothing
  // --progress json makes every error an event, those of the command line itself included.
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--progress=json" ||
        (std::string(argv[i]) == "--progress" && i + 1 < argc && std::string(argv[i + 1]) == "json"))
      setErrorsAsEvents(true);
  if (verb == "info") return runInfoVerb(argc - 1, argv + 1);
  if (verb == "sample") return runSampleVerb(argc - 1, argv + 1);
  if (verb == "compare") return runCompareVerb(argc - 1, argv + 1);
  if (verb == "evaluate") return runEvaluateVerb(argc - 1, argv + 1);
  if (verb == "export") return runExportVerb(argc - 1, argv + 1);
  if (verb == "plan") return runPlanVerb(argc - 1, argv + 1);
  if (verb == "bake-shard") return runBakeShardVerb(argc - 1, argv + 1);
  if (verb == "merge") return runMergeVerb(argc - 1, argv + 1);

  CLI::App app{kAbout, "probebake"};
  app.set_version_flag("--version", "probebake " PROBEBAKE_VERSION);
  BakeCommandLine cl;
  addBakeOptions(app, &cl);
  if (const auto stop = parseCommandLine(app, argc, argv, "")) return *stop;
  std::string error;
  if (!finishBakeOptions(&cl, &error)) return usageError("", error);
  cl.settings.plan_args = planArgs(app, argc, argv);
  cl.settings.options_text = bakeOptionsText(app);
  if (!app.get_option("--config")->empty())
    cl.settings.plan_inputs.push_back(app.get_option("--config")->as<std::string>());
  Reporter reporter(reporterMode(cl.run), cl.run.verbose);
  if (cl.dry_run) return printDryRun(cl.settings, reporter);
  if (cl.if_changed) {  // nothing to do when the output is what this bake would write
    bool current = false;
    Status s = validateSettings(cl.settings);
    if (s.isOk()) s = outputIsCurrent(cl.settings, reporter, &current);
    if (!s.isOk()) {
      printError(s.message());
      return exitCodeFor(s.code());
    }
    if (current) return kExitOk;
  }
  PipelineResult result;
  const Status status = runPipeline(cl.settings, reporter, &result);  // validates first
  if (!status.isOk()) {
    printError(status.message());
    return exitCodeFor(status.code());
  }
  std::ostringstream done;
  done.precision(3);
  done << "baked " << result.probes << " probes in " << result.bake_seconds << " s ("
       << double(result.rays) / std::max(1e-9, result.bake_seconds) * 1e-6 << " Mrays/s); wrote";
  for (const auto& w : result.written) done << " " << w;
  reporter.stage(done.str());
  return kExitOk;
}

}  // namespace

// Out of memory anywhere (a bake larger than the machine) is one error line and exit 71, not
// an abort; outputs are staged, so nothing partial is left.
int main(int argc, char** argv) {
  try {
    const int code = run(argc, argv);
    // What went to stdout (info, sample, compare, --dry-run, the evaluate summary) must have
    // arrived: a full disk or a closed pipe is an I/O error, not a success.
    // (A verb that failed has said why already: one line.)
    if ((std::fflush(stdout) != 0 || std::ferror(stdout)) && code == probebake::kExitOk) {
      probebake::printError(std::string("stdout: cannot write: ") + std::strerror(errno));
      return probebake::kExitIo;
    }
    return code;
  } catch (const std::bad_alloc&) {
    probebake::printError("out of memory");
    return probebake::kExitNoMemory;
  }
}
