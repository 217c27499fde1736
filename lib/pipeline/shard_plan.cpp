// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/shard_plan.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>

namespace probebake {
namespace {

// The files a bake's options name: scene, positions, environment, reference, config.
std::vector<std::string> namedInputs(const PipelineSettings& s) {
  std::vector<std::string> inputs = {s.scene_path, s.positions_path, s.env_path, s.reference_path};
  inputs.insert(inputs.end(), s.plan_inputs.begin(), s.plan_inputs.end());
  return inputs;
}

}  // namespace

uint64_t planSettingsIdOf(const PipelineSettings& settings) {
  // The scene is an input, not a setting: a plan of other scene bytes is another plan.
  std::vector<std::string> options = settings.plan_args;
  const auto scene = std::find(options.begin(), options.end(), settings.scene_path);
  if (scene != options.end()) options.erase(scene);
  return planSettingsId(options);
}

Status planIdentity(const PipelineSettings& settings, const std::vector<std::string>& scene_files,
                    BakePlan* plan) {
  plan->args = settings.plan_args;
  plan->settings_id = planSettingsIdOf(settings);
  std::vector<std::string> inputs = namedInputs(settings);
  inputs.insert(inputs.end(), scene_files.begin(), scene_files.end());
  return hashInputFiles(inputs, &plan->input_files);
}

uint64_t inputsId(const PipelineSettings& settings, const BakePlan& identity) {
  const std::string build = "probebake " PROBEBAKE_VERSION "\n";
  uint64_t h = hashBytes(build.data(), build.size());
  h = hashBytes(settings.options_text.data(), settings.options_text.size(), h);
  std::vector<std::string> configs;
  for (const std::string& c : settings.plan_inputs) configs.push_back(inputFilePath(c));
  for (const InputFile& f : identity.input_files)
    if (std::find(configs.begin(), configs.end(), f.path) == configs.end()) h = hashBytes(&f.hash, sizeof f.hash, h);
  return h;
}

Status checkPlanFiles(const std::string& plan_path, const BakePlan& plan, const PipelineSettings& settings) {
  for (const std::string& named : namedInputs(settings)) {
    if (named.empty()) continue;
    const std::string path = inputFilePath(named);
    if (std::none_of(plan.input_files.begin(), plan.input_files.end(),
                     [&](const InputFile& f) { return f.path == path; }))
      return {ErrorCode::kBadInput, path + ": not an input of " + plan_path + ": make the plan again"};
  }
  return checkPlanInputs(plan_path, plan);
}

std::string shardPath(const std::string& dir, uint32_t index) {
  return (std::filesystem::path(dir) / ("shard." + std::to_string(index) + ".bin")).string();
}

uint32_t checkpointShards(size_t probes) {
  return uint32_t(std::clamp<size_t>((probes + 2047) / 2048, 1, 256));
}

Status checkShards(const std::string& plan_path, const BakePlan& plan,
                   const std::vector<std::string>& paths, const std::vector<BakedSlice>& shards) {
  if (shards.empty()) return {ErrorCode::kUsage, plan_path + ": no shard files to merge"};
  // `count` is the shards' own word, checked against the plan first: a crafted one must not
  // size anything (2^32 - 1 would have asked for 32 GB here).
  const uint32_t count = shards[0].count;
  std::map<uint32_t, size_t> seen;  // shard index -> which file
  const size_t probes = plan.probes();
  for (size_t k = 0; k < shards.size(); ++k) {
    const BakedSlice& s = shards[k];
    if (s.settings_id != plan.settings_id)
      return {ErrorCode::kBadInput, paths[k] + ": baked with other settings than " + plan_path};
    if (s.plan_id != plan.plan_id)
      return {ErrorCode::kBadInput, paths[k] + ": from another plan than " + plan_path +
                                        " (another scene, placement or cells)"};
    if (s.count != count)
      return {ErrorCode::kBadInput, paths[k] + ": a shard of " + std::to_string(s.count) +
                                        ", but " + paths[0] + " is a shard of " + std::to_string(count)};
    if (s.begin != shardBegin(probes, s.index, count) || s.end != shardBegin(probes, s.index + 1, count))
      return {ErrorCode::kBadInput, paths[k] + ": its probes are not shard " + std::to_string(s.index) +
                                        " of " + std::to_string(count) + " of " + plan_path};
    if (const auto again = seen.find(s.index); again != seen.end())
      return {ErrorCode::kBadInput, paths[k] + ": shard " + std::to_string(s.index) + " of " +
                                        std::to_string(count) + " again (also " + paths[again->second] + ")"};
    seen[s.index] = k;
  }
  // Indices are distinct and below count: all are there exactly when there are count of them.
  uint32_t missing = 0;
  while (missing < count && seen.count(missing)) ++missing;
  if (missing < count)
    return {ErrorCode::kBadInput, plan_path + ": shard " + std::to_string(missing) + " of " +
                                      std::to_string(count) + " is missing"};
  return Status::ok();
}

bool streamsShards(const PipelineSettings& s) {
  return !s.prioritized() && !(s.endToEndTarget() > 0) && s.denoise != DenoiseMode::kOn &&
         s.fit != FitMode::kOn;
}

BakedSlice sliceOf(const BakePlan& plan, size_t probes, uint32_t index, uint32_t count) {
  BakedSlice slice;
  slice.plan_id = plan.plan_id;
  slice.settings_id = plan.settings_id;
  slice.index = index;
  slice.count = count;
  slice.begin = shardBegin(probes, index, count);
  slice.end = shardBegin(probes, index + 1, count);
  return slice;
}

}  // namespace probebake
