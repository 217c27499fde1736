// glTF 2.0 (.gltf / .glb) -> Scene. The only file that includes tiny_gltf.h.
// tinygltf is a parser, not a validator (DESIGN.md §4): this adapter confines file access to
// the asset's folder, checks asset.version, bounds-checks every accessor, walks the node
// graph with cycle detection and turns every exception into a Status.
#pragma once

#include <string>

#include "progress.h"
#include "scene.h"
#include "status.h"

namespace probebake {

struct ImportOptions {
  glm::vec3 sky{0.0f};  // constant environment radiance, cd/m^2
  int scene_index = -1;  // -1: the file's default scene (or scene 0)
};

// Messages name the file as given and a JSON pointer: "a.gltf: /meshes/0/primitives/1: ...".
Status importGltf(const std::string& path, const ImportOptions& options, Reporter& reporter,
                  Scene* scene);

}  // namespace probebake
