#include "gltf_import.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <iterator>
#include <set>

namespace probebake {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxJsonDepth = 128;  // nlohmann's recursive parser overflows the stack far deeper

// Extensions whose presence in extensionsRequired we honour (or can ignore without changing
// diffuse lighting).
const std::set<std::string> kSupportedRequired = {"KHR_materials_emissive_strength",
                                                  "KHR_lights_punctual"};

// ---- confined file access -------------------------------------------------------------
// tinygltf resolves buffer and image URIs against the asset folder and follows "../" and
// "%2E%2E/" out of it. Every read goes through these callbacks, which refuse any path that
// does not resolve (symlinks included) inside the folder.
struct Confinement {
  fs::path root;         // canonical asset folder
  std::string refused;  // the first path refused, for the error message
};

enum class Where { kInside, kOutside, kInvalid };

Where locate(const Confinement& c, const std::string& path, fs::path* resolved) {
  if (path.empty()) return Where::kInvalid;
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::path(path), ec);
  if (ec) return Where::kInvalid;
  auto r = c.root.begin();
  auto q = p.begin();
  for (; r != c.root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return Where::kOutside;
  *resolved = p;
  return Where::kInside;
}

// True when `path` may be read. tinygltf probes each URI against several search paths; a
// candidate it built from the asset folder that resolves outside it is a "../" escape, and
// the first one is recorded for the error message.
bool allowed(Confinement* c, const std::string& path, fs::path* resolved) {
  const Where w = locate(*c, path, resolved);
  const std::string root = c->root.string();
  if (w == Where::kOutside && c->refused.empty() && path.compare(0, root.size(), root) == 0)
    c->refused = path.substr(std::min(path.size(), root.size() + 1));
  return w == Where::kInside;
}

bool fileExists(const std::string& path, void* user) {
  fs::path resolved;
  std::error_code ec;
  return allowed(static_cast<Confinement*>(user), path, &resolved) &&
         fs::is_regular_file(resolved, ec);
}

std::string expandPath(const std::string& path, void*) { return path; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  fs::path resolved;
  if (!allowed(static_cast<Confinement*>(user), path, &resolved)) {
    if (err) *err += "cannot read '" + path + "'\n";
    return false;
  }
  std::ifstream in(resolved, std::ios::binary);
  if (!in) {
    if (err) *err += "cannot open '" + path + "'\n";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err += "probebake never writes through the glTF loader\n";
  return false;
}

// Textures do not reach the bake yet: keep the bytes undecoded so that a texture format we
// cannot decode (WebP, KTX2) does not fail the whole scene.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// Deepest nesting of JSON arrays/objects, ignoring brackets inside strings.
int jsonDepth(const char* p, size_t n) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < n; ++i) {
    const char c = p[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// ---- bounds-checked accessor reads ------------------------------------------------------
class Importer {
 public:
  Importer(const std::string& path, const tinygltf::Model& m, Reporter& rep, Scene* s)
      : path_(path), model_(m), reporter_(rep), scene_(s) {}

  Status bad(const std::string& pointer, const std::string& what) const {
    return {ErrorCode::kBadInput, path_ + ": " + pointer + ": " + what};
  }
  void warn(const std::string& pointer, const std::string& what) const {
    reporter_.warning(path_ + ": " + pointer + ": " + what);
  }

  Status run(int scene_index);

 private:
  Status readMaterials();
  Status readLights();
  Status addLight(int node, const tinygltf::Node& n, const glm::mat4& world_from_node);
  Status visit(int node, const glm::mat4& parent_from_world, std::vector<char>* seen);
  Status addMesh(int mesh, const glm::mat4& world_from_mesh);
  Status readPositions(int accessor, const std::string& pointer, std::vector<glm::vec3>* out);
  Status readIndices(int accessor, const std::string& pointer, size_t vertex_count,
                     std::vector<uint32_t>* out);
  // Checks accessor `a` and returns the address of element 0 and the byte stride between
  // elements, or null data for an accessor without bufferView (all zeros, per the spec).
  Status view(int a, const std::string& pointer, size_t element_size, const uint8_t** data,
              size_t* stride);

  const std::string& path_;
  const tinygltf::Model& model_;
  Reporter& reporter_;
  Scene* scene_;
  uint32_t default_material_ = 0;
  std::vector<PunctualLight> light_defs_;  // model lights in local space, by index
};

Status Importer::view(int a, const std::string& pointer, size_t element_size,
                      const uint8_t** data, size_t* stride) {
  const std::string ap = "/accessors/" + std::to_string(a);
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, "accessor " + std::to_string(a) + " does not exist (" +
                            std::to_string(model_.accessors.size()) + " accessors)");
  const auto& acc = model_.accessors[size_t(a)];
  if (acc.sparse.isSparse)
    return {ErrorCode::kUnsupported, path_ + ": " + ap + ": sparse accessors are not supported yet"};
  *data = nullptr;
  *stride = element_size;
  if (acc.bufferView < 0) return Status::ok();  // zeros
  if (size_t(acc.bufferView) >= model_.bufferViews.size())
    return bad(ap, "bufferView " + std::to_string(acc.bufferView) + " does not exist");
  const auto& bv = model_.bufferViews[size_t(acc.bufferView)];
  const std::string bp = "/bufferViews/" + std::to_string(acc.bufferView);
  if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size())
    return bad(bp, "buffer " + std::to_string(bv.buffer) + " does not exist");
  const auto& buf = model_.buffers[size_t(bv.buffer)];
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
    return bad(bp, "byteOffset " + std::to_string(bv.byteOffset) + " + byteLength " +
                       std::to_string(bv.byteLength) + " exceeds buffer " +
                       std::to_string(bv.buffer) + " of " + std::to_string(buf.data.size()) +
                       " bytes");
  if (bv.byteStride != 0) *stride = bv.byteStride;
  if (*stride < element_size)
    return bad(bp, "byteStride " + std::to_string(*stride) + " is smaller than the element (" +
                       std::to_string(element_size) + " bytes)");
  if (acc.count > 0) {
    const uint64_t need = uint64_t(acc.byteOffset) + uint64_t(*stride) * (acc.count - 1) +
                          element_size;
    if (acc.byteOffset > bv.byteLength || need > bv.byteLength)
      return bad(ap, "count " + std::to_string(acc.count) + " needs " + std::to_string(need) +
                         " bytes but its bufferView holds " + std::to_string(bv.byteLength));
  }
  *data = buf.data.data() + bv.byteOffset + acc.byteOffset;
  return Status::ok();
}

Status Importer::readPositions(int a, const std::string& pointer, std::vector<glm::vec3>* out) {
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, "POSITION accessor " + std::to_string(a) + " does not exist");
  const auto& acc = model_.accessors[size_t(a)];
  if (acc.type != TINYGLTF_TYPE_VEC3 || acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    return {ErrorCode::kUnsupported,
            path_ + ": /accessors/" + std::to_string(a) +
                ": POSITION must be float VEC3 (quantized positions are not supported yet)"};
  const uint8_t* data;
  size_t stride;
  PB_RETURN_IF_ERROR(view(a, pointer, 12, &data, &stride));
  out->assign(acc.count, glm::vec3(0.0f));
  if (data)
    for (size_t i = 0; i < acc.count; ++i) std::memcpy(&(*out)[i], data + i * stride, 12);
  return Status::ok();
}

Status Importer::readIndices(int a, const std::string& pointer, size_t vertex_count,
                             std::vector<uint32_t>* out) {
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, "indices accessor " + std::to_string(a) + " does not exist");
  const auto& acc = model_.accessors[size_t(a)];
  size_t size = 0;
  switch (acc.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
    default:
      return bad("/accessors/" + std::to_string(a),
                 "indices must be unsigned byte, short or int (componentType " +
                     std::to_string(acc.componentType) + ")");
  }
  if (acc.type != TINYGLTF_TYPE_SCALAR)
    return bad("/accessors/" + std::to_string(a), "indices must be SCALAR");
  const uint8_t* data;
  size_t stride;
  PB_RETURN_IF_ERROR(view(a, pointer, size, &data, &stride));
  out->assign(acc.count, 0u);
  for (size_t i = 0; data && i < acc.count; ++i) {
    const uint8_t* p = data + i * stride;
    uint32_t v = 0;
    if (size == 1) v = p[0];
    else if (size == 2) v = uint32_t(p[0] | p[1] << 8);
    else v = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    if (v >= vertex_count)
      return bad("/accessors/" + std::to_string(a),
                 "index " + std::to_string(i) + " is " + std::to_string(v) + " but there are " +
                     std::to_string(vertex_count) + " vertices");
    (*out)[i] = v;
  }
  return Status::ok();
}

Status Importer::readMaterials() {
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const auto& m = model_.materials[i];
    const std::string p = "/materials/" + std::to_string(i);
    Material out;
    const auto& bc = m.pbrMetallicRoughness.baseColorFactor;
    if (bc.size() == 4)
      out.albedo = glm::vec3(float(bc[0]), float(bc[1]), float(bc[2]));
    if (m.emissiveFactor.size() == 3)
      out.emission = glm::vec3(float(m.emissiveFactor[0]), float(m.emissiveFactor[1]),
                               float(m.emissiveFactor[2]));
    double strength = 1.0;
    if (auto it = m.extensions.find("KHR_materials_emissive_strength");
        it != m.extensions.end() && it->second.Has("emissiveStrength")) {
      const auto& v = it->second.Get("emissiveStrength");
      if (!v.IsNumber())
        return bad(p + "/extensions/KHR_materials_emissive_strength/emissiveStrength",
                   "must be a number");
      strength = v.GetNumberAsDouble();
      if (!(strength >= 0) || !std::isfinite(strength))
        return bad(p + "/extensions/KHR_materials_emissive_strength/emissiveStrength",
                   "must be a finite number >= 0, found " + std::to_string(strength));
    }
    out.emission *= float(strength);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(out.albedo[c]) || out.albedo[c] < 0 || out.albedo[c] > 1)
        return bad(p + "/pbrMetallicRoughness/baseColorFactor", "components must lie in [0, 1]");
      if (!std::isfinite(out.emission[c]) || out.emission[c] < 0)
        return bad(p + "/emissiveFactor", "components must be finite and >= 0");
    }
    out.double_sided = m.doubleSided;
    if (m.pbrMetallicRoughness.baseColorTexture.index >= 0 || m.emissiveTexture.index >= 0)
      warn(p, "textures are not sampled yet; the bake uses the material's factors");
    scene_->materials.push_back(out);
  }
  default_material_ = uint32_t(scene_->materials.size());
  scene_->materials.push_back(Material{});  // glTF default material
  return Status::ok();
}

Status Importer::readLights() {
  for (size_t i = 0; i < model_.lights.size(); ++i) {
    const auto& l = model_.lights[i];
    const std::string p = "/extensions/KHR_lights_punctual/lights/" + std::to_string(i);
    PunctualLight out;
    if (l.type == "point") out.type = PunctualLight::Type::kPoint;
    else if (l.type == "spot") out.type = PunctualLight::Type::kSpot;
    else if (l.type == "directional") out.type = PunctualLight::Type::kDirectional;
    else return bad(p + "/type", "unknown light type '" + l.type + "'");
    glm::vec3 colour(1.0f);
    if (!l.color.empty()) {
      if (l.color.size() != 3) return bad(p + "/color", "expected 3 components");
      colour = glm::vec3(float(l.color[0]), float(l.color[1]), float(l.color[2]));
    }
    for (int c = 0; c < 3; ++c)
      if (!(colour[c] >= 0.0f) || !std::isfinite(colour[c]))
        return bad(p + "/color", "components must be finite and >= 0");
    if (!(l.intensity >= 0) || !std::isfinite(l.intensity))
      return bad(p + "/intensity", "must be a finite number >= 0");
    out.intensity = colour * float(l.intensity);
    if (!(l.range >= 0) || !std::isfinite(l.range))
      return bad(p + "/range", "must be a finite number > 0");
    out.range = out.type == PunctualLight::Type::kDirectional ? 0.0f : float(l.range);
    if (out.type == PunctualLight::Type::kSpot) {
      const double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
      if (!(inner >= 0 && inner < outer && outer <= 1.5707963267948966))
        return bad(p + "/spot", "expected 0 <= innerConeAngle < outerConeAngle <= pi/2, found " +
                                    std::to_string(inner) + " and " + std::to_string(outer));
      out.cos_inner = float(std::cos(inner));
      out.cos_outer = float(std::cos(outer));
    }
    light_defs_.push_back(out);
  }
  return Status::ok();
}

Status Importer::addLight(int node_index, const tinygltf::Node& node,
                          const glm::mat4& world_from_node) {
  auto ext = node.extensions.find("KHR_lights_punctual");
  if (ext == node.extensions.end()) return Status::ok();
  const std::string p = "/nodes/" + std::to_string(node_index) + "/extensions/KHR_lights_punctual/light";
  if (!ext->second.Has("light") || !ext->second.Get("light").IsInt())
    return bad(p, "expected a light index");
  const int li = ext->second.Get("light").GetNumberAsInt();
  if (li < 0 || size_t(li) >= light_defs_.size())
    return bad(p, "light " + std::to_string(li) + " does not exist (" +
                      std::to_string(light_defs_.size()) + " lights)");
  PunctualLight l = light_defs_[size_t(li)];
  // Lights sit at the node's origin and shine along its local -Z (KHR_lights_punctual).
  l.position = glm::vec3(world_from_node[3]);
  const glm::vec3 dir = -glm::vec3(world_from_node[2]);
  if (!(glm::length(dir) > 0)) return bad("/nodes/" + std::to_string(node_index), "light node has a degenerate transform");
  l.direction = glm::normalize(dir);
  switch (l.type) {
    case PunctualLight::Type::kPoint: ++scene_->counts.point_lights; break;
    case PunctualLight::Type::kSpot: ++scene_->counts.spot_lights; break;
    case PunctualLight::Type::kDirectional: ++scene_->counts.directional_lights; break;
  }
  if (glm::any(glm::greaterThan(l.intensity, glm::vec3(0.0f)))) scene_->lights.push_back(l);
  return Status::ok();
}

Status Importer::addMesh(int mesh_index, const glm::mat4& world_from_mesh) {
  const std::string mp = "/meshes/" + std::to_string(mesh_index);
  if (mesh_index < 0 || size_t(mesh_index) >= model_.meshes.size())
    return bad(mp, "mesh does not exist");
  const bool flip = glm::determinant(glm::mat3(world_from_mesh)) < 0;
  const auto& mesh = model_.meshes[size_t(mesh_index)];
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const auto& prim = mesh.primitives[pi];
    const std::string pp = mp + "/primitives/" + std::to_string(pi);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      if (mode > TINYGLTF_MODE_TRIANGLE_FAN) return bad(pp + "/mode", "unknown primitive mode");
      warn(pp, "points and lines do not take part in lighting; skipped");
      ++scene_->counts.primitives_skipped;
      continue;
    }
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      warn(pp, "primitive has no POSITION; skipped");
      ++scene_->counts.primitives_skipped;
      continue;
    }
    PB_RETURN_IF_ERROR(readPositions(pos->second, pp + "/attributes/POSITION", &positions));
    if (prim.indices >= 0) {
      PB_RETURN_IF_ERROR(readIndices(prim.indices, pp + "/indices", positions.size(), &indices));
    } else {
      indices.resize(positions.size());
      for (size_t i = 0; i < indices.size(); ++i) indices[i] = uint32_t(i);
    }
    uint32_t material = default_material_;
    if (prim.material >= 0) {
      if (size_t(prim.material) >= model_.materials.size())
        return bad(pp + "/material", "material " + std::to_string(prim.material) +
                                         " does not exist");
      material = uint32_t(prim.material);
    }
    for (auto& p : positions) p = glm::vec3(world_from_mesh * glm::vec4(p, 1.0f));
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (flip) std::swap(b, c);
      scene_->addTriangle(positions[a], positions[b], positions[c], material);
    };
    const size_t n = indices.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      for (size_t i = 0; i + 2 < n; i += 3) emit(indices[i], indices[i + 1], indices[i + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // Odd triangles swap their first two vertices to keep a consistent winding.
      for (size_t i = 0; i + 2 < n; ++i)
        if (i % 2 == 0) emit(indices[i], indices[i + 1], indices[i + 2]);
        else emit(indices[i + 1], indices[i], indices[i + 2]);
    } else {
      for (size_t i = 1; i + 1 < n; ++i) emit(indices[0], indices[i], indices[i + 1]);
    }
  }
  return Status::ok();
}

glm::mat4 localTransform(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    float m[16];
    for (int i = 0; i < 16; ++i) m[i] = float(n.matrix[size_t(i)]);
    return glm::make_mat4(m);  // column-major, as glTF stores it
  }
  glm::mat4 t(1.0f), r(1.0f), s(1.0f);
  if (n.translation.size() == 3)
    t = glm::translate(glm::mat4(1.0f), glm::vec3(float(n.translation[0]),
                                                  float(n.translation[1]),
                                                  float(n.translation[2])));
  if (n.rotation.size() == 4)  // glTF (x, y, z, w); glm::quat takes (w, x, y, z)
    r = glm::mat4_cast(glm::normalize(glm::quat(float(n.rotation[3]), float(n.rotation[0]),
                                                float(n.rotation[1]), float(n.rotation[2]))));
  if (n.scale.size() == 3)
    s = glm::scale(glm::mat4(1.0f), glm::vec3(float(n.scale[0]), float(n.scale[1]),
                                              float(n.scale[2])));
  return t * r * s;
}

Status Importer::visit(int root, const glm::mat4& world_from_parent, std::vector<char>* seen) {
  // Iterative depth-first walk: a deep hierarchy cannot overflow the stack.
  struct Item {
    int node;
    glm::mat4 world_from_parent;
  };
  std::vector<Item> stack{{root, world_from_parent}};
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const std::string np = "/nodes/" + std::to_string(item.node);
    if (item.node < 0 || size_t(item.node) >= model_.nodes.size())
      return bad(np, "node does not exist (" + std::to_string(model_.nodes.size()) + " nodes)");
    if ((*seen)[size_t(item.node)])
      return bad(np, "node is reached twice: the hierarchy has a cycle or a node with two "
                     "parents");
    (*seen)[size_t(item.node)] = 1;
    ++scene_->counts.nodes;
    const auto& node = model_.nodes[size_t(item.node)];
    const glm::mat4 world_from_node = item.world_from_parent * localTransform(node);
    for (int i = 0; i < 16; ++i)
      if (!std::isfinite(glm::value_ptr(world_from_node)[i]))
        return bad(np, "transform is not finite");
    if (node.mesh >= 0) PB_RETURN_IF_ERROR(addMesh(node.mesh, world_from_node));
    PB_RETURN_IF_ERROR(addLight(item.node, node, world_from_node));
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.push_back({*it, world_from_node});
  }
  return Status::ok();
}

Status Importer::run(int scene_index) {
  const std::string& v = model_.asset.version;
  if (v.size() < 2 || v[0] != '2' || v[1] != '.')
    return {ErrorCode::kUnsupported,
            path_ + ": /asset/version: glTF version '" + v + "' is not supported (glTF 2.x only)"};
  for (const auto& e : model_.extensionsRequired)
    if (!kSupportedRequired.count(e))
      return {ErrorCode::kUnsupported,
              path_ + ": /extensionsRequired: requires extension " + e +
                  ", which probebake does not support"};
  PB_RETURN_IF_ERROR(readMaterials());
  PB_RETURN_IF_ERROR(readLights());
  std::vector<char> seen(model_.nodes.size(), 0);
  std::vector<int> roots;
  if (scene_index >= 0) {
    if (size_t(scene_index) >= model_.scenes.size())
      return {ErrorCode::kUsage, path_ + ": --scene " + std::to_string(scene_index) +
                                     ": the file has " + std::to_string(model_.scenes.size()) +
                                     " scenes"};
    roots = model_.scenes[size_t(scene_index)].nodes;
  } else if (!model_.scenes.empty()) {
    const int s = model_.defaultScene >= 0 && size_t(model_.defaultScene) < model_.scenes.size()
                      ? model_.defaultScene
                      : 0;
    roots = model_.scenes[size_t(s)].nodes;
  } else {
    // No scene: take every node that is nobody's child.
    std::vector<char> is_child(model_.nodes.size(), 0);
    for (const auto& n : model_.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = 1;
    for (size_t i = 0; i < model_.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(int(i));
    warn("/scenes", "the file defines no scene; using all root nodes");
  }
  for (int r : roots) PB_RETURN_IF_ERROR(visit(r, glm::mat4(1.0f), &seen));
  return Status::ok();
}

}  // namespace

Status importGltf(const std::string& path, const ImportOptions& options, Reporter& reporter,
                  Scene* scene) {
  *scene = Scene{};
  scene->sky = options.sky;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return {ErrorCode::kIo, path + ": cannot open: " +
                                (fs::exists(path, ec) ? "not a regular file" : "no such file")};
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return {ErrorCode::kIo, path + ": read failed"};
  if (bytes.empty()) return {ErrorCode::kBadInput, path + ": file is empty"};

  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  // Guard nlohmann's recursive parser against stack overflow on deeply nested JSON.
  const char* json = reinterpret_cast<const char*>(bytes.data());
  size_t json_size = bytes.size();
  if (glb) {
    if (bytes.size() < 20)
      return {ErrorCode::kBadInput, path + ": GLB header is truncated"};
    const uint32_t len = uint32_t(bytes[12]) | uint32_t(bytes[13]) << 8 |
                         uint32_t(bytes[14]) << 16 | uint32_t(bytes[15]) << 24;
    json += 20;
    json_size = std::min<size_t>(len, bytes.size() - 20);
  }
  if (jsonDepth(json, json_size) > kMaxJsonDepth)
    return {ErrorCode::kBadInput, path + ": JSON nests deeper than " +
                                      std::to_string(kMaxJsonDepth) + " levels"};

  std::error_code cec;
  Confinement confinement{fs::weakly_canonical(fs::absolute(path).parent_path(), cec), {}};
  if (cec) return {ErrorCode::kIo, path + ": cannot resolve the asset's folder"};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fileExists, &expandPath, &readWholeFile, &writeWholeFile, &confinement});
  loader.SetImageLoader(&skipImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    const std::string base = confinement.root.string();
    ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                           unsigned(bytes.size()), base)
             : loader.LoadASCIIFromString(&model, &err, &warn, json, unsigned(bytes.size()), base);
  } catch (const std::exception& e) {
    return {ErrorCode::kBadInput, path + ": the glTF parser failed: " + e.what()};
  } catch (...) {
    return {ErrorCode::kBadInput, path + ": the glTF parser failed"};
  }
  if (!ok && !confinement.refused.empty()) {
    return {ErrorCode::kBadInput, path + ": URI '" + confinement.refused +
                                      "' resolves outside the asset's folder; refused"};
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    for (auto& c : err)
      if (c == '\n') c = ';';
    return {ErrorCode::kBadInput, path + ": " + (err.empty() ? "not a valid glTF file" : err)};
  }
  try {
    Importer importer(path, model, reporter, scene);
    PB_RETURN_IF_ERROR(importer.run(options.scene_index));
  } catch (const std::exception& e) {
    return {ErrorCode::kBadInput, path + ": " + e.what()};
  }
  if (scene->triangles.empty())
    reporter.warning(path + ": the scene has no triangles; probes see only the sky and lights");
  return Status::ok();
}

}  // namespace probebake
