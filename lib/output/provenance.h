// SPDX-License-Identifier: AGPL-3.0-or-later
// Where a probe file came from, written into its META chunk: the tool, the scene's file name
// and a hash of everything imported from it, every setting that changes the bytes, and a
// hash of those settings. Two files with equal hashes were baked from the same inputs.
#pragma once

#include <cstdint>
#include <string>

#include "import/scene.h"
#include "settings/pipeline_settings.h"
#include "placement/placement.h"

namespace probebake {

// FNV-1a (64-bit, hex) of the imported geometry, materials, textures and sky: not a security
// measure, a fingerprint.
std::string sceneHash(const Scene& scene);

// "key=value" lines of every setting that changes the output bytes, as resolved for this
// scene: the quality preset, the placement auto picked, the spacing used, the noise and
// end-to-end targets, the sky, the radiance cache as used (auto resolved, after its bias
// check) and whether denoising and the fit of the probe values were applied.
std::string settingsText(const PipelineSettings& settings, const Placement& placed,
                         const Scene& scene, RadianceCacheMode cache_used, bool denoised,
                         bool fitted = false);

// The META text: tool, scene, scene_hash, the settings text, settings_hash, and inputs_hash
// (`inputs_id`: what --if-changed compares).
std::string provenanceMetadata(const PipelineSettings& settings, const Placement& placed,
                               const Scene& scene, RadianceCacheMode cache_used, bool denoised,
                               bool fitted, uint64_t inputs_id);

// The value of `key` in META text ("key=value" lines), or "" when it has none.
std::string metadataValue(const std::string& metadata, const std::string& key);

// META light_bake, what the probes hold of each light in scene order: the modes comma-separated,
// or "" when every light is baked `all` (the key is then not written). parseLightBakeMeta
// reads it back ("" gives no modes); false when it is not such a list.
std::string lightBakeMeta(const std::vector<LightBake>& modes);
bool parseLightBakeMeta(const std::string& text, std::vector<LightBake>* modes);

// A 64-bit hash as META writes it: 16 lowercase hex digits.
std::string hashHex(uint64_t hash);

// A float with the 9 significant digits that round-trip it.
std::string formatFloat(float v);

}  // namespace probebake
