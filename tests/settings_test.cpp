// SPDX-License-Identifier: AGPL-3.0-or-later
// Settings mean one thing: PipelineSettings{} is the default preset, the command line only
// overrides it, and every setting that changes the bytes changes the file's settings_hash.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "bake_options.h"
#include "output/provenance.h"
#include "settings/pipeline_settings.h"

namespace probebake {
namespace {

// The settings the bake's command line gives for `args` (after "scene.gltf -o out.bin").
PipelineSettings parsed(std::vector<std::string> args) {
  CLI::App app;
  BakeCommandLine cl;
  addBakeOptions(app, &cl);
  args.insert(args.begin(), {"probebake", "scene.gltf", "-o", "out.bin"});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  app.parse(int(argv.size()), argv.data());
  std::string error;
  EXPECT_TRUE(finishBakeOptions(&cl, &error)) << error;
  return cl.settings;
}

std::string settingsLines(const PipelineSettings& s, RadianceCacheMode cache = RadianceCacheMode::kBounce,
                          bool denoised = false) {
  return provenanceMetadata(s, Placement{}, Scene{}, cache, denoised, false, 0);
}

std::string hashOf(const std::string& meta) {
  const size_t at = meta.find("settings_hash=");
  return meta.substr(at);
}

TEST(Settings, DefaultSettingsAreTheDefaultPreset) {
  const PipelineSettings s;
  const QualityPreset p = qualityPreset(Quality::kDefault);
  EXPECT_EQ(s.quality, Quality::kDefault);
  EXPECT_EQ(s.placement.grid.divisions, p.divisions);
  EXPECT_EQ(s.placement.adaptive_levels, p.adaptive_levels);
  EXPECT_EQ(s.placement.feature_levels, p.feature_levels);
  EXPECT_FALSE(s.placement.adaptive_volumes);
  EXPECT_EQ(s.bake.target_error, p.target_error);
  EXPECT_EQ(s.bake.min_samples, p.min_samples);
  EXPECT_EQ(s.bake.max_samples, p.max_samples);
  EXPECT_EQ(s.bake.authored_target_error, p.authored_noise_target);
  EXPECT_EQ(s.bake.authored_max_samples, p.authored_max_samples);
  EXPECT_EQ(s.visibility_resolution, p.visibility_resolution);
  EXPECT_FLOAT_EQ(float(s.endToEndTarget()), p.end_to_end_target);
}

TEST(Settings, TheCommandLineWithNoOptionsGivesTheDefaultSettings) {
  PipelineSettings want;
  want.scene_path = "scene.gltf";
  want.output_path = "out.bin";
  EXPECT_EQ(settingsLines(parsed({})), settingsLines(want));
  EXPECT_EQ(settingsLines(parsed({"--quality", "default"})), settingsLines(want));
}

TEST(Settings, APresetIsItsValuesAndGivenOnesWin) {
  const PipelineSettings f = parsed({"--quality", "final"});
  const QualityPreset p = qualityPreset(Quality::kFinal);
  EXPECT_EQ(f.quality, Quality::kFinal);
  EXPECT_EQ(f.placement.grid.divisions, p.divisions);
  EXPECT_EQ(f.bake.max_samples, p.max_samples);
  EXPECT_FLOAT_EQ(float(f.endToEndTarget()), p.end_to_end_target);
  const PipelineSettings g = parsed({"--quality", "final", "--grid-divisions", "7", "--noise-target", "0.2"});
  EXPECT_EQ(g.placement.grid.divisions, 7u);
  EXPECT_EQ(g.bake.target_error, 0.2f);
  EXPECT_EQ(g.bake.authored_target_error, 0.0f);  // a given noise target is every probe's
  // The probe set is the user's: no target rounds unless asked for.
  EXPECT_EQ(parsed({"--samples", "64"}).endToEndTarget(), 0.0);
  EXPECT_EQ(parsed({"--samples", "64"}).bake.target_error, 0.0f);
  EXPECT_EQ(parsed({"--samples", "64", "--target-error", "0.2"}).endToEndTarget(), 0.2);
}

// Each setting that changes the bytes, changed alone: a settings_hash of its own.
TEST(Settings, EveryByteChangingSettingChangesTheSettingsHash) {
  const std::vector<std::vector<std::string>> one_change = {
      {"--quality", "final"},         {"--quality", "draft"},
      {"--noise-target", "0.04"},     {"--target-error", "0.05"},
      {"--min-samples", "64"},        {"--max-samples", "4096"},
      {"--samples", "64"},            {"--adaptive-levels", "2"},
      {"--feature-levels", "0"},      {"--sh-order", "4"},
      {"--sh-order-error", "0.02"},   {"--sh-half"},
      {"--estimator", "nee"},         {"--clamp", "10"},
      {"--seed", "9"},                {"--max-bounces", "8"},
      {"--visibility-resolution", "8"}, {"--visibility-encoding", "full"},
      {"--punctual", "sh"},           {"--shadow-map-resolution", "512"},
      {"--dering"},                   {"--prune-error", "0.05"},
      {"--refine-error", "0.2"},      {"--no-validity"},
      {"--sky", "1,1,1"},             {"--env-intensity", "2"},
      {"--feedback-passes", "2"},     {"--cache-resolution", "48"},
  };
  std::set<std::string> hashes = {hashOf(settingsLines(parsed({})))};
  for (const auto& args : one_change) {
    PipelineSettings s = parsed(args);
    std::string meta = settingsLines(s);
    if (args[0] == "--sky") {  // the sky is the scene's, as imported
      Scene lit;
      lit.sky = glm::vec3(1.0f);
      meta = provenanceMetadata(s, Placement{}, lit, RadianceCacheMode::kBounce, false, false, 0);
    }
    EXPECT_TRUE(hashes.insert(hashOf(meta)).second) << args[0] << " left settings_hash unchanged";
  }
  // What the bake decided: the cache mode used and whether it denoised.
  const PipelineSettings d = parsed({});
  for (const std::string& meta : {settingsLines(d, RadianceCacheMode::kOff), settingsLines(d, RadianceCacheMode::kHit),
                                  settingsLines(d, RadianceCacheMode::kBounce, true)})
    EXPECT_TRUE(hashes.insert(hashOf(meta)).second) << meta;
}

TEST(Settings, TheFileNamesThePresetTheNoiseTargetTheCacheAndDenoising) {
  const std::string meta = settingsLines(parsed({"--quality", "final"}), RadianceCacheMode::kOff, false);
  for (const char* line : {"\nquality=final\n", "\nnoise_target=0.0299999993\n", "\nradiance_cache=off\n",
                           "\ndenoise=off\n", "\nend_to_end_target=0.0599999987\n", "\nsh_order_error=0.00999999978\n"})
    EXPECT_NE(meta.find(line), std::string::npos) << line << " in\n" << meta;
  EXPECT_EQ(meta.find("target_error="), std::string::npos);
}

}  // namespace
}  // namespace probebake
