// SPDX-License-Identifier: AGPL-3.0-or-later
// The sharded bake's verbs (docs/scale.md "Sharded bakes"): `plan` places the probes and builds the
// cells once, `bake-shard` bakes one slice of them, `merge` checks and assembles the slices
// into the probe file a one-machine bake of the same options writes, byte for byte.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "bake_options.h"
#include "cli_util.h"
#include "core/atomic_file.h"
#include "exit_codes.h"
#include "output/outputs.h"
#include "pipeline/pipeline.h"
#include "pipeline/shard_plan.h"
#include "verbs.h"

namespace probebake {
namespace {

namespace fs = std::filesystem;

int fail(const Status& s) {
  printError(s.message());
  return exitCodeFor(s.code());
}


// The plan's settings, as its options gave them: parsed where the plan ran (so a relative
// --config is found), with relative input paths then made absolute from there.
Status settingsFromPlan(const std::string& plan_path, const BakePlan& plan, PipelineSettings* out) {
  std::vector<std::string> args = {"probebake"};
  args.insert(args.end(), plan.args.begin(), plan.args.end());
  args.insert(args.end(), {"-o", "plan-output"});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  CLI::App app{"", "probebake"};
  BakeCommandLine cl;
  addBakeOptions(app, &cl);
  const fs::path here = fs::current_path();
  std::error_code ec;
  fs::current_path(plan.cwd, ec);
  if (ec) return {ErrorCode::kIo, plan_path + ": cannot enter the folder it was made in, " + plan.cwd};
  std::string error;
  try {
    app.parse(int(argv.size()), argv.data());
    if (!finishBakeOptions(&cl, &error)) error = error.empty() ? "bad options" : error;
  } catch (const CLI::ParseError& e) {
    error = e.what();
  }
  std::string config;
  if (error.empty() && !app.get_option("--config")->empty())
    config = app.get_option("--config")->as<std::string>();
  fs::current_path(here, ec);
  if (!error.empty()) return {ErrorCode::kBadInput, plan_path + ": its options no longer parse: " + error};
  PipelineSettings& s = cl.settings;
  s.options_text = bakeOptionsText(app);  // as the one-machine bake of these options records it
  for (std::string* p : {&s.scene_path, &s.positions_path, &s.env_path, &s.reference_path})
    if (!p->empty() && fs::path(*p).is_relative()) *p = (fs::path(plan.cwd) / *p).lexically_normal().string();
  if (!config.empty())
    s.plan_inputs.push_back(fs::path(config).is_relative() ? (fs::path(plan.cwd) / config).string() : config);
  s.output_path.clear();
  s.plan_args = plan.args;
  *out = s;
  return Status::ok();
}

// --shard I/N, I from 0.
bool parseShard(const std::string& text, uint32_t* index, uint32_t* count) {
  // Digits, a slash, digits: nothing else (sscanf alone takes a sign or leading space).
  const size_t slash_at = text.find('/');
  if (slash_at == std::string::npos || slash_at == 0 || slash_at + 1 == text.size() ||
      text.find_first_not_of("0123456789/") != std::string::npos ||
      text.find('/', slash_at + 1) != std::string::npos || slash_at > 6 || text.size() - slash_at > 7)
    return false;
  unsigned long i = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%lu%c%lu%c", &i, &slash, &n, &extra) != 3 || slash != '/') return false;
  if (n == 0 || n > 100000 || i >= n) return false;
  *index = uint32_t(i);
  *count = uint32_t(n);
  return true;
}

// What a verb that reads `plan_path` must never write over: the plan and every file it
// recorded (the scene, its buffers and images, positions, environment, config).
std::vector<std::string> planInputs(const std::string& plan_path, const BakePlan& plan) {
  std::vector<std::string> inputs = {plan_path};
  for (const InputFile& f : plan.input_files) inputs.push_back(f.path);
  return inputs;
}

Status loadPlan(const std::string& path, BakePlan* plan, PipelineSettings* settings) {
  PB_RETURN_IF_ERROR(readPlan(path, plan));
  PB_RETURN_IF_ERROR(settingsFromPlan(path, *plan, settings));
  // The inputs must be the bytes the plan was made from: the files its options name and every
  // file the plan recorded, the scene's buffers and images included.
  return checkPlanFiles(path, *plan, *settings);
}

}  // namespace

int runPlanVerb(int argc, char** argv) {
  CLI::App app{"Place the probes and build their cells once, for a sharded bake: every bake "
               "option is the plan's (probebake --help), the outputs are merge's.",
               "probebake plan"};
  BakeCommandLine cl;
  addBakeOptions(app, &cl);
  if (const auto stop = parseCommandLine(app, argc, argv, "plan")) return *stop;
  std::string error;
  if (!finishBakeOptions(&cl, &error)) return usageError("plan", error);
  PipelineSettings& s = cl.settings;
  if (!s.debug_dir.empty() || !s.report_path.empty() || s.png || !s.checkpoint_dir.empty() || cl.dry_run ||
      cl.if_changed)
    return usageError("plan", "--debug-dir, --report, --png and --checkpoint are merge's options, "
                              "and --dry-run and --if-changed the bake's");
  if (s.output_path == kStdout) return usageError("plan", "the plan cannot go to stdout");
  s.plan_args = planArgs(app, argc, argv);
  if (!app.get_option("--config")->empty())
    s.plan_inputs.push_back(app.get_option("--config")->as<std::string>());
  Reporter reporter(reporterMode(cl.run), cl.run.verbose);
  BakePlan plan;
  PipelineResult result;
  Status st = planBake(s, reporter, &plan, &result);
  if (st.isOk()) st = writePlanFile(s.output_path, plan);
  if (!st.isOk()) return fail(st);
  reporter.stage("plan: " + std::to_string(plan.probes()) + " probes, " +
                 std::to_string(plan.cells.vertices.size()) + " cells; wrote " + s.output_path);
  return kExitOk;
}

int runBakeShardVerb(int argc, char** argv) {
  CLI::App app{"Bake one slice of a plan's probes (probebake plan).", "probebake bake-shard"};
  std::string plan_path, shard, output;
  RunOptions run;
  app.add_option("plan", plan_path, "the plan (probebake plan)")->required();
  app.add_option("--shard", shard, "I/N: slice I of N, I from 0 (a Slurm array's task id)")->required();
  app.add_option("-o,--output", output, "shard file to write")->required();
  addRunOptions(app, &run);
  if (const auto stop = parseCommandLine(app, argc, argv, "bake-shard")) return *stop;
  uint32_t index = 0, count = 1;
  if (!parseShard(shard, &index, &count))
    return usageError("bake-shard", "--shard '" + shard + "': expected I/N with 0 <= I < N");
  if (output == kStdout) return usageError("bake-shard", "-o -: a shard is written to a file, not to stdout");
  if (const auto stop = checkVerbOutputs("bake-shard", {output}, {plan_path})) return *stop;
  BakePlan plan;
  PipelineSettings s;
  Status st = loadPlan(plan_path, &plan, &s);
  if (!st.isOk()) return fail(st);
  if (const auto stop = checkVerbOutputs("bake-shard", {output}, planInputs(plan_path, plan))) return *stop;
  s.threads = run.threads;
  Reporter reporter(reporterMode(run), run.verbose);
  BakedSlice slice;
  st = bakeShard(s, plan, index, count, reporter, &slice);
  if (st.code() == ErrorCode::kNoMemory) st = {st.code(), plan_path + ": " + st.message()};
  if (st.isOk()) st = writeShardFile(output, slice);
  if (!st.isOk()) return fail(st);
  reporter.stage("shard " + std::to_string(index) + "/" + std::to_string(count) + ": " +
                 std::to_string(slice.end - slice.begin) + " probes; wrote " + output);
  return kExitOk;
}

int runMergeVerb(int argc, char** argv) {
  CLI::App app{"Assemble a plan's shards into the probe file (the bytes a one-machine bake of "
               "the same options writes).",
               "probebake merge"};
  std::string plan_path;
  std::vector<std::string> shards;
  PipelineSettings outputs;
  bool png = false;
  RunOptions run;
  app.add_option("plan", plan_path, "the plan (probebake plan)")->required();
  app.add_option("shards", shards, "every shard of the plan, each once")->required();
  app.add_option("-o,--output", outputs.output_path, "probe file to write")->required();
  app.add_option("--debug-dir", outputs.debug_dir, "write the EXR debug images here");
  app.add_option("--report", outputs.report_path, "write the JSON report");
  app.add_flag("--png", png, "also tone-mapped PNG previews beside the debug EXRs");
  addRunOptions(app, &run);
  if (const auto stop = parseCommandLine(app, argc, argv, "merge")) return *stop;
  BakePlan plan;
  PipelineSettings s;
  Status st = loadPlan(plan_path, &plan, &s);
  if (!st.isOk()) return fail(st);
  s.output_path = outputs.output_path;
  s.debug_dir = outputs.debug_dir;
  s.report_path = outputs.report_path;
  s.png = png;
  s.threads = run.threads;
  std::vector<std::string> inputs = planInputs(plan_path, plan);
  inputs.insert(inputs.end(), shards.begin(), shards.end());
  if (const auto stop = checkVerbOutputs("merge", outputPaths(s), inputs, s.debug_dir)) return *stop;
  Reporter reporter(reporterMode(run), run.verbose);
  PipelineResult result;
  st = mergeShards(s, plan_path, std::move(plan), shards, reporter, &result);
  if (!st.isOk()) return fail(st);
  std::string wrote;
  for (const auto& w : result.written) wrote += " " + w;
  reporter.stage("merged " + std::to_string(result.probes) + " probes; wrote" + wrote);
  return kExitOk;
}

}  // namespace probebake
