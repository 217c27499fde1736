// SPDX-License-Identifier: AGPL-3.0-or-later
// glTF 2.0 (.gltf / .glb) -> Scene. The only file that includes tiny_gltf.h.
// tinygltf is a parser, not a validator (docs/DESIGN.md, "traps"): this adapter confines file access to
// the asset's folder, checks asset.version, bounds-checks every accessor, walks the node
// graph with cycle detection and turns every exception into a Status.
#pragma once

#include <string>

#include "core/progress.h"
#include "core/status.h"
#include "import/scene.h"

namespace probebake {

struct ImportOptions {
  glm::vec3 sky{0.0f};  // constant environment radiance, cd/m^2
  float headroom = 2.0f;  // Scene::headroom
  int scene_index = -1;  // -1: the file's default scene (or scene 0)
  bool strict = false;   // a texture that cannot be decoded fails the import
  // Unsupported extensionsRequired become a warning (what we cannot read is ignored).
  bool allow_unsupported_required = false;
  // What the probes hold of each light, over the extras (below): rules NAME=MODE (the KHR
  // light's or its node's name), INDEX=MODE (the KHR light's index) or *=MODE, in order, a
  // later rule winning. Then `light_bake_record` (a probe file's META light_bake, one mode
  // per light in scene order), when given, over everything.
  std::vector<std::pair<std::string, LightBake>> light_bake;
  std::vector<LightBake> light_bake_record;
};

// "NAME=MODE" (split at the last '=') as a light_bake rule; false when it is not one.
bool parseLightBakeRule(const std::string& text, std::pair<std::string, LightBake>* rule);

// Probe markers and volumes come from node extras (docs/scenes_and_placement.md "Authoring probes"):
//   "extras": {"probebake": {"probe": true}}                      a probe at the node's origin
//   "extras": {"probebake": {"volume": true, "spacing": 0.5}}     a grid over the node's cube
// or the flat keys probebake_probe / probebake_volume / probebake_spacing that Blender's
// custom properties export. Helper nodes' own meshes are not part of the scene.
// A light's bake mode comes from the extras of its KHR light or of its node (the node's wins):
//   "extras": {"probebake": {"bake": "indirect"}}   or   "extras": {"probebake_bake": "indirect"}
// with "all" (the default), "indirect" or "none" (LightBake).
// Messages name the file as given and a JSON pointer: "a.gltf: /meshes/0/primitives/1: ...".
Status importGltf(const std::string& path, const ImportOptions& options, Reporter& reporter,
                  Scene* scene);

}  // namespace probebake
