// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/provenance.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace probebake {
namespace {

class Fnv1a {
 public:
  void add(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001B3ull;
  }
  template <typename T>
  void addVector(const std::vector<T>& v) {
    add(v.data(), v.size() * sizeof(T));
  }
  std::string hex() const { return hashHex(hash_); }

 private:
  uint64_t hash_ = 0xCBF29CE484222325ull;
};

const char* nextEventName(const BakeSettings& b) {
  return b.nextEvent() ? (b.mis() ? "mis" : "nee") : "off";
}

}  // namespace

std::string metadataValue(const std::string& metadata, const std::string& key) {
  std::istringstream in(metadata);
  for (std::string line; std::getline(in, line);)
    if (line.size() > key.size() && line.compare(0, key.size(), key) == 0 && line[key.size()] == '=')
      return line.substr(key.size() + 1);
  return "";
}

std::string formatFloat(float v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

std::string lightBakeMeta(const std::vector<LightBake>& modes) {
  if (std::all_of(modes.begin(), modes.end(), [](LightBake m) { return m == LightBake::kAll; })) return "";
  std::string text;
  for (size_t i = 0; i < modes.size(); ++i) text += (i ? "," : "") + std::string(nameOf(kLightBakeNames, modes[i]));
  return text;
}

bool parseLightBakeMeta(const std::string& text, std::vector<LightBake>* modes) {
  modes->clear();
  for (size_t at = 0; !text.empty() && at <= text.size();) {
    const size_t comma = std::min(text.find(',', at), text.size());
    LightBake mode;
    if (!parseName(kLightBakeNames, text.substr(at, comma - at), &mode)) return false;
    modes->push_back(mode);
    at = comma + 1;
  }
  return true;
}

std::string hashHex(uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)hash);
  return buf;
}

std::string sceneHash(const Scene& s) {
  Fnv1a h;
  h.addVector(s.vertices);
  h.addVector(s.triangles);
  h.addVector(s.triangle_material);
  for (const auto& m : s.materials) {
    h.add(&m.albedo, sizeof m.albedo);
    h.add(&m.alpha, sizeof m.alpha);
    h.add(&m.emission, sizeof m.emission);
    for (const TextureRef* t : {&m.base_color, &m.emissive}) {
      h.add(&t->texture, sizeof t->texture);
      h.add(&t->texcoord, sizeof t->texcoord);
      h.add(&t->transform, sizeof t->transform);
    }
    const char flags[3] = {char(m.double_sided), char(m.alpha_mode), 0};
    h.add(flags, 3);
    h.add(&m.alpha_cutoff, sizeof m.alpha_cutoff);
  }
  for (const auto& t : s.textures) {
    h.addVector(t.rgba);
    const int32_t dims[5] = {t.width, t.height, int32_t(t.wrap_s), int32_t(t.wrap_t), t.nearest};
    h.add(dims, sizeof dims);
  }
  h.addVector(s.corner_uv[0]);
  h.addVector(s.corner_uv[1]);
  h.addVector(s.corner_colour);
  h.add(&s.sky, sizeof s.sky);
  return h.hex();
}

std::string settingsText(const PipelineSettings& settings, const Placement& placed,
                         const Scene& scene, RadianceCacheMode cache_used, bool denoised,
                         bool fitted) {
  const BakeSettings& b = settings.bake;
  const PrioritySettings& pr = settings.priority;
  const bool validity = settings.placement.validity && placed.mode != PlacementMode::kPositions;
  std::ostringstream t;
  t << "quality=" << nameOf(kQualities, settings.quality) << "\n"
    << "placement=" << placementModeName(placed.mode) << "\n"
    << "spacing=" << formatFloat(placed.spacing) << "\n"
    << "samples=" << (b.target_error > 0 ? 0 : b.samples) << "\n"
    << "noise_target=" << formatFloat(b.target_error) << "\n"
    << "min_samples=" << b.min_samples << "\n"
    << "max_samples=" << b.max_samples << "\n"
    << "authored_noise_target=" << formatFloat(b.target_error > 0 ? b.authored_target_error : 0) << "\n"
    << "authored_max_samples="
    << (b.target_error > 0 && b.authored_target_error > 0 ? b.authoredCap() : 0)
    << "\n"
    << "end_to_end_target=" << formatFloat(float(settings.endToEndTarget())) << "\n"
    << "sh_order=" << nameOf(kShOrderModes, settings.sh_order) << "\n"
    << "sh_order_error=" << formatFloat(float(settings.sh_order_error)) << "\n"
    << "sh_half=" << (settings.sh_half ? "on" : "off") << "\n"
    << "next_event=" << nextEventName(b) << "\n"
    << "directions=" << (b.lowDiscrepancy() ? "r2" : "random") << "\n"
    << "clamp=" << formatFloat(b.clamp) << "\n"
    << "feedback_passes=" << settings.feedback_passes << "\n"
    << "env=" << std::filesystem::path(settings.env_path).filename().string() << "\n"
    << "env_intensity=" << formatFloat(settings.env_intensity) << "\n"
    << "env_rotation=" << formatFloat(settings.env_rotation) << "\n"
    << "validity=" << (validity ? "relocate" : "off") << "\n"
    << "adaptive_levels=" << settings.placement.adaptive_levels << "\n"
    << "feature_levels=" << settings.placement.feature_levels << "\n"
    << "prune_error=" << formatFloat(pr.prune_error) << "\n"
    << "refine_error=" << formatFloat(pr.refine_error) << "\n"
    << "visibility_resolution=" << settings.visibility_resolution << "\n"
    << "visibility_encoding=" << nameOf(kVisibilityEncodings, settings.visibility_encoding) << "\n"
    << "dering=" << (settings.dering ? "per-probe-gaussian" : "off") << "\n"
    << "punctual="
    << nameOf(kPunctualStorages, settings.storesLobes() ? PunctualStorage::kExact : PunctualStorage::kSh)
    << "\n"
    << "shadow_map_resolution=" << (settings.storesLobes() ? settings.shadow_map_resolution : 0) << "\n"
    << "seed=" << b.seed << "\n"
    << "max_bounces=" << b.max_bounces << "\n"
    << "roulette_depth=" << b.roulette_depth << "\n"
    << "estimator=" << (settings.feedback_passes ? "probe feedback" : "path tracing")
    << "; exact punctual at the probe\n"
    << "sky=" << formatFloat(scene.sky.x) << "," << formatFloat(scene.sky.y) << ","
    << formatFloat(scene.sky.z) << "\n"
    << "headroom=" << formatFloat(scene.headroom) << "\n";
  // The space probes cover, where objects may move (Scene::space): an engine's bounds.
  const Bounds space = scene.space();
  if (!space.empty)
    t << "space=" << formatFloat(space.min.x) << "," << formatFloat(space.min.y) << ","
      << formatFloat(space.min.z) << "," << formatFloat(space.max.x) << ","
      << formatFloat(space.max.y) << "," << formatFloat(space.max.z) << "\n";
  if (const std::string modes = lightBakeMeta(scene.light_bake); !modes.empty()) t << "light_bake=" << modes << "\n";
  if (settings.placement.wall_probes) t << "wall_probes=on\n";
  t << "radiance_cache=" << nameOf(kRadianceCacheModes, cache_used) << "\n";  // as used
  if (cache_used != RadianceCacheMode::kOff) t << "cache_resolution=" << settings.cache.resolution << "\n";
  t << "denoise=" << (denoised ? "on" : "off") << "\n";  // as applied
  t << "fit=" << (fitted ? "on" : "off") << "\n";          // as applied
  return t.str();
}

std::string provenanceMetadata(const PipelineSettings& settings, const Placement& placed,
                               const Scene& scene, RadianceCacheMode cache_used, bool denoised,
                               bool fitted, uint64_t inputs_id) {
  const std::string text = settingsText(settings, placed, scene, cache_used, denoised, fitted);
  Fnv1a settings_hash;
  settings_hash.add(text.data(), text.size());
  return "tool=probebake " PROBEBAKE_VERSION "\n"
         "scene=" + std::filesystem::path(settings.scene_path).filename().string() + "\n"
         "scene_hash=" + sceneHash(scene) + "\n" + text +
         "settings_hash=" + settings_hash.hex() + "\n" + "inputs_hash=" + hashHex(inputs_id) + "\n";
}

}  // namespace probebake
