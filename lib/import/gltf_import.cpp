// SPDX-License-Identifier: AGPL-3.0-or-later
#include "import/gltf_import.h"
#include "core/json_text.h"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>  // tinygltf's own JSON parser, for the checks it cannot make

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <iterator>
#include <map>
#include <set>

#include "core/image_io.h"

namespace probebake {
namespace {

namespace fs = std::filesystem;

// Resource limits (README "Resource limits"), each checked before the allocation it bounds.
constexpr size_t kMaxUnbackedElements = size_t(1) << 24;         // zero-filled accessor elements
constexpr uint64_t kMaxDecodedAccessorBytes = uint64_t(8) << 30;  // all accessors, as doubles
constexpr int kMaxJsonDepth = 128;

// What tinygltf 2.7 loses or words badly, read here from the JSON itself (keeping only the
// top-level "asset", "scene", "extensions", "buffers" and "images"; the rest is discarded as it is
// parsed):
// - it stores an absent light range and `range: 0` alike (0.0, "infinite"), though the spec
//   requires range > 0, and it truncates a default scene index beyond int to a valid one;
// - it reports a bad data URI, a data URI of a type it does not know and an absolute path all
//   as "File not found" or "Failed to decode 'uri'", with neither the place nor the reason.
struct UriEntry {
  std::string pointer;  // "/buffers/0/uri"
  std::string uri;
};

// tinygltf's data URI headers (DecodeDataURI); any other "data:" URI it takes for a file name.
const char* const kDataUriHeaders[] = {
    "data:application/octet-stream;base64,", "data:application/gltf-buffer;base64,",
    "data:image/jpeg;base64,", "data:image/png;base64,", "data:image/bmp;base64,",
    "data:image/gif;base64,", "data:text/plain;base64,"};

bool isBase64Char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/';
}

// The reason a URI cannot be read, or "" when tinygltf may try it.
std::string uriProblem(const std::string& uri, const nlohmann::json* byte_length) {
  if (uri.compare(0, 5, "data:") == 0) {
    const char* const* header = std::find_if(
        std::begin(kDataUriHeaders), std::end(kDataUriHeaders),
        [&](const char* h) { return uri.compare(0, std::strlen(h), h) == 0; });
    if (header == std::end(kDataUriHeaders)) {
      const size_t comma = uri.find(',');
      if (std::min<size_t>(comma, 64) <= 5) return "data URI names no type (expected e.g. "
                                                   "'data:application/octet-stream;base64,')";
      return "data URI of type '" + uri.substr(5, std::min<size_t>(comma, 64) - 5) +
             "' is not supported (base64 octet-stream, gltf-buffer, png, jpeg, bmp or gif)";
    }
    const size_t begin = std::strlen(*header);
    size_t end = begin;
    while (end < uri.size() && isBase64Char(uri[end])) ++end;
    size_t pad = end;
    while (pad < uri.size() && pad - end < 2 && uri[pad] == '=') ++pad;
    if (pad != uri.size())
      return "data URI is not valid base64 at character " + std::to_string(pad) + " ('" +
             uri.substr(pad, 1) + "')";
    const size_t chars = end - begin;
    const size_t bytes = chars / 4 * 3 + (chars % 4 ? chars % 4 - 1 : 0);
    if (bytes == 0) return "data URI holds no bytes";
    if (byte_length && byte_length->is_number_unsigned() &&
        byte_length->get<uint64_t>() != bytes)
      return "data URI holds " + std::to_string(bytes) + " bytes, byteLength declares " +
             byte_length->dump();
    return "";
  }
  const bool drive = uri.size() > 1 && uri[1] == ':' && std::isalpha(static_cast<unsigned char>(uri[0]));
  if (drive || (!uri.empty() && (uri[0] == '/' || uri[0] == '\\')))
    return "absolute path '" + uri + "' refused (URIs are relative to the scene's folder)";
  if (const size_t scheme = uri.find("://"); scheme != std::string::npos && scheme > 0 &&
      std::all_of(uri.begin(), uri.begin() + long(scheme),
                  [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }))
    return "'" + uri.substr(0, scheme) + "://' URIs are not fetched (files next to the scene only)";
  return "";
}

// glTF 2.x only: checked from the JSON before tinygltf (a 1.0 file's other fields would fail
// first) and again on tinygltf's model (a version that is absent or not a string).
Status checkGltfVersion(const std::string& path, const std::string& version) {
  if (version.size() >= 2 && version[0] == '2' && version[1] == '.') return Status::ok();
  return {ErrorCode::kUnsupported, path + ": /asset/version: glTF version '" + version +
                                       "' is not supported (glTF 2.x only)"};
}

Status checkWhatTinygltfLoses(const std::string& path, const char* json, size_t size,
                              std::vector<UriEntry>* uris) {
  using Json = nlohmann::json;
  const auto keep = [](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth == 1 && event == Json::parse_event_t::key)
      return parsed == "asset" || parsed == "scene" || parsed == "extensions" ||
             parsed == "buffers" || parsed == "images";
    return true;
  };
  const Json doc = Json::parse(json, json + size, keep, /*allow_exceptions=*/false);
  if (!doc.is_object()) return Status::ok();  // tinygltf reports what is wrong with the file
  // A glTF 1.0 file has other fields ("scene" is a name): its version is the first fact.
  if (const Json::json_pointer v("/asset/version"); doc.contains(v) && doc.at(v).is_string())
    PB_RETURN_IF_ERROR(checkGltfVersion(path, doc.at(v).get<std::string>()));
  if (const auto s = doc.find("scene"); s != doc.end() &&
      !(s->is_number_integer() && s->get<int64_t>() >= 0 && s->get<int64_t>() <= INT32_MAX))
    return {ErrorCode::kBadInput, path + ": /scene: expected a scene index, found " + s->dump()};
  for (const char* list : {"buffers", "images"}) {
    const auto l = doc.find(list);
    if (l == doc.end() || !l->is_array()) continue;
    for (size_t i = 0; i < l->size(); ++i) {
      const Json& item = (*l)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      UriEntry entry{"/" + std::string(list) + "/" + std::to_string(i) + "/uri",
                     item["uri"].get<std::string>()};
      const auto length = item.find("byteLength");
      const std::string problem =
          uriProblem(entry.uri, length == item.end() ? nullptr : &*length);
      if (!problem.empty()) return {ErrorCode::kBadInput, path + ": " + entry.pointer + ": " + problem};
      uris->push_back(std::move(entry));
    }
  }
  const Json::json_pointer lights("/extensions/KHR_lights_punctual/lights");
  if (!doc.contains(lights) || !doc.at(lights).is_array()) return Status::ok();
  const Json& list = doc.at(lights);
  for (size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_object() || !list[i].contains("range")) continue;
    const Json& r = list[i]["range"];
    if (!r.is_number() || !(r.get<double>() > 0))
      return {ErrorCode::kBadInput, path + ": /extensions/KHR_lights_punctual/lights/" +
                                        std::to_string(i) + "/range: must be > 0, found " + jsonText(r)};
  }
  return Status::ok();
}  // nlohmann's recursive parser overflows the stack far deeper

uint32_t glbU32(const std::vector<unsigned char>& bytes, size_t at) {
  return uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 | uint32_t(bytes[at + 2]) << 16 |
         uint32_t(bytes[at + 3]) << 24;
}

// Up to four bytes at `at` as text, '?' for what is not printable, for messages.
std::string printableTag(const std::vector<unsigned char>& bytes, size_t at) {
  std::string t;
  for (size_t i = at; i < std::min(at + 4, bytes.size()); ++i)
    t += std::isprint(bytes[i]) ? char(bytes[i]) : '?';
  return "'" + t + "'";
}

// The GLB container (glTF 2.0 §4.4), checked before tinygltf, which answers every layout fault
// with "Invalid glTF binary.": each message names the offset of the field at fault. On success
// *json_length is the JSON chunk's length.
Status checkGlbHeader(const std::string& path, const std::vector<unsigned char>& bytes,
                      uint32_t* json_length) {
  if (bytes.size() < 20) return {ErrorCode::kBadInput, path + ": GLB header is truncated"};
  const uint32_t version = glbU32(bytes, 4);
  if (version == 1)
    return {ErrorCode::kUnsupported, path + ": GLB header offset 4: a glTF 1.0 binary is not "
                                            "supported (glTF 2.x only)"};
  if (version != 2)
    return {ErrorCode::kBadInput, path + ": GLB header offset 4: container version " +
                                      std::to_string(version) + " does not exist (expected 2)"};
  const auto bad = [&](size_t offset, const std::string& what) {
    return Status{ErrorCode::kBadInput,
                  path + ": GLB offset " + std::to_string(offset) + ": " + what};
  };
  const auto u32 = [&](size_t at) { return glbU32(bytes, at); };
  const uint64_t length = u32(8), size = bytes.size();
  if (length > size)
    return bad(8, "the header declares " + std::to_string(length) + " bytes, the file holds " +
                      std::to_string(size) + " (truncated?)");
  *json_length = u32(12);
  const uint64_t json_end = 20 + uint64_t(*json_length);
  if (*json_length == 0) return bad(12, "the JSON chunk is empty");
  if (json_end > length)
    return bad(12, "the JSON chunk's " + std::to_string(*json_length) + " bytes run past the " +
                       std::to_string(length) + " the header declares");
  if (u32(16) != 0x4E4F534Au)
    return bad(16, "the first chunk is " + printableTag(bytes, 16) + ", expected 'JSON'");
  if (json_end == length) return Status::ok();
  if (json_end + 12 > length)
    return bad(json_end, "the " + std::to_string(length - json_end) +
                             " bytes after the JSON chunk are too few for a BIN chunk");
  const uint64_t bin_length = u32(json_end);
  if (bin_length < 4 || bin_length % 4 != 0)
    return bad(json_end, "the BIN chunk length " + std::to_string(bin_length) +
                             " is not a positive multiple of 4");
  if (json_end + 8 + bin_length > length)
    return bad(json_end, "the BIN chunk's " + std::to_string(bin_length) + " bytes run past the " +
                             std::to_string(length) + " the header declares");
  if (u32(json_end + 4) != 0x004E4942u)
    return bad(json_end + 4,
               "the second chunk is " + printableTag(bytes, json_end + 4) + ", expected 'BIN'");
  return Status::ok();
}

// tinygltf's "File not found : URI" and "Failed to decode 'uri' : URI in Buffer" reworded
// with the URI's JSON pointer; other messages are kept, on one line.
std::string tinygltfError(std::string err, const std::vector<UriEntry>& uris) {
  while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
  for (const UriEntry& u : uris) {
    if (err.find("File not found : " + u.uri) != std::string::npos)
      return u.pointer + ": file '" + u.uri + "' not found in the scene's folder";
    if (err.find("Failed to decode 'uri' : " + u.uri) != std::string::npos)
      return u.pointer + ": cannot decode the data URI";
  }
  // nlohmann's "[json.exception.parse_error.101] parse error at line 1, ..." loses its tag;
  // "accessor[3] invalid bufferView" gains the JSON pointer "/accessors/3".
  if (err.compare(0, 16, "[json.exception.") == 0 && err.find("] ") != std::string::npos)
    err = "not valid JSON: " + err.substr(err.find("] ") + 2);
  static const char* const kLists[] = {"accessor", "bufferView", "buffer", "image", "mesh",
                                       "node", "material", "texture", "sampler", "scene"};
  for (const char* list : kLists) {
    const size_t n = std::strlen(list);
    if (err.compare(0, n, list) != 0 || err.size() <= n || err[n] != '[') continue;
    const size_t close = err.find(']', n);
    if (close == std::string::npos || close == n + 1 ||
        !std::all_of(err.begin() + long(n) + 1, err.begin() + long(close),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }))
      continue;
    err = "/" + std::string(list) + "s/" + err.substr(n + 1, close - n - 1) + ":" +
          err.substr(close + 1);
    break;
  }
  if (err == "JSON string too short.") err = "too short to be a glTF file";
  for (auto& c : err)
    if (c == '\n') c = ';';
  return err.empty() ? "not a valid glTF file" : err;
}

// Extensions whose presence in extensionsRequired we honour (or can ignore without changing
// diffuse lighting).
const std::set<std::string> kSupportedRequired = {
    "KHR_materials_emissive_strength", "KHR_lights_punctual", "KHR_texture_transform",
    "KHR_mesh_quantization", "EXT_texture_webp"};

// ---- confined file access -------------------------------------------------------------
// tinygltf resolves buffer and image URIs against the asset folder and follows "../" and
// "%2E%2E/" out of it. Every read goes through these callbacks, which refuse any path that
// does not resolve (symlinks included) inside the folder.
struct Confinement {
  fs::path root;         // canonical asset folder
  std::string refused;  // the first path refused, for the error message
  std::vector<std::string> read;  // every file read, resolved, each once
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
  auto& read = static_cast<Confinement*>(user)->read;
  if (std::find(read.begin(), read.end(), resolved.string()) == read.end()) read.push_back(resolved.string());
  return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err += "probebake never writes through the glTF loader\n";
  return false;
}

// tinygltf hands every image's encoded bytes to this callback. They are kept undecoded: only
// the images a material's baseColor or emissive texture uses are decoded (core/image_io),
// and one that fails becomes a warning, so a format we cannot read (KTX2, ...) does not fail
// the whole scene.
using EncodedImages = std::vector<std::vector<unsigned char>>;

bool keepImageBytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
  auto* images = static_cast<EncodedImages*>(user);
  if (index < 0 || size < 0) return true;
  if (size_t(index) >= images->size()) images->resize(size_t(index) + 1);
  (*images)[size_t(index)].assign(bytes, bytes + size);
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
size_t componentSize(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;  // matrices never carry what the bake reads
  }
}

// One little-endian component as a double (exact for every glTF component type).
double loadComponent(const uint8_t* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return double(int8_t(p[0]));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return double(p[0]);
    case TINYGLTF_COMPONENT_TYPE_SHORT: return double(int16_t(uint16_t(p[0] | p[1] << 8)));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return double(uint16_t(p[0] | p[1] << 8));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return double(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 |
                    uint32_t(p[3]) << 24);
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return double(f);
    }
    default: return 0.0;
  }
}

// glTF's normalized-integer decoding (glTF 2.0 §3.11, KHR_mesh_quantization).
double normalizeComponent(double v, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return std::max(v / 127.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return v / 255.0;
    case TINYGLTF_COMPONENT_TYPE_SHORT: return std::max(v / 32767.0, -1.0);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return v / 65535.0;
    default: return v;
  }
}

// What a vertex attribute may be stored as. Positions and texture coordinates may be any
// integer type under KHR_mesh_quantization; colours only float or normalized unsigned.
struct AttributeRule {
  const char* name;
  std::vector<int> component_counts;
  bool allow_integer;     // non-normalized integers (quantized positions / texcoords)
  bool allow_signed;      // BYTE / SHORT
};

class Importer {
 public:
  Importer(const std::string& path, const tinygltf::Model& m, const ImportOptions& options,
           const EncodedImages& images, Reporter& rep, Scene* s)
      : path_(path), model_(m), options_(options), images_(images), reporter_(rep), scene_(s) {}

  Status bad(const std::string& pointer, const std::string& what) const {
    return {ErrorCode::kBadInput, path_ + ": " + pointer + ": " + what};
  }
  void warn(const char* code, const std::string& pointer, const std::string& what) const {
    reporter_.warning({path_, pointer, what, code});
  }

  Status run();

 private:
  Status readMaterials();
  Status readTextureRef(const tinygltf::TextureInfo& info, const std::string& pointer,
                        TextureRef* out);
  Status decodeTexture(int gltf_texture, const std::string& pointer, int32_t* scene_texture);
  Status readLights();
  Status addLight(int node, const tinygltf::Node& n, const glm::mat4& world_from_node);
  Status readLightBake(const tinygltf::Value& extras, const std::string& pointer, LightBake* mode) const;
  Status applyLightBake();
  Status readAuthoring(int node, const tinygltf::Node& n, const glm::mat4& world_from_node,
                       bool* is_helper);
  Status visit(int node, const glm::mat4& parent_from_world, std::vector<char>* seen);
  Status addMesh(int mesh, const glm::mat4& world_from_mesh);
  // Every component of accessor `a` as a double (raw values: integers are not normalized),
  // with a sparse accessor's substitutions applied.
  Status readRaw(int a, const std::string& pointer, std::vector<double>* out);
  // Raw bytes of a bufferView range holding `count` elements of `element_size` at `stride`.
  Status span(int buffer_view, size_t byte_offset, size_t count, size_t element_size,
              size_t stride, const std::string& pointer, const uint8_t** data);
  Status readAttribute(int a, const std::string& pointer, const AttributeRule& rule,
                       std::vector<glm::vec4>* out, int* components);
  Status readIndices(int accessor, const std::string& pointer, size_t vertex_count,
                     std::vector<uint32_t>* out);

  const std::string& path_;
  const tinygltf::Model& model_;
  const ImportOptions& options_;
  const EncodedImages& images_;
  Reporter& reporter_;
  Scene* scene_;
  uint32_t default_material_ = 0;
  std::vector<PunctualLight> light_defs_;  // model lights in local space, by index
  std::vector<uint32_t> light_def_of_;     // per Scene light: its KHR light's index
  std::map<int, int32_t> decoded_;         // glTF texture -> Scene texture (-1: failed)
  uint64_t accessor_bytes_ = 0;            // accessor data decoded so far (kMaxDecodedAccessorBytes)
  size_t decoded_bytes_ = 0;
};

Status Importer::span(int buffer_view, size_t byte_offset, size_t count, size_t element_size,
                      size_t stride, const std::string& ap, const uint8_t** data) {
  if (buffer_view < 0 || size_t(buffer_view) >= model_.bufferViews.size())
    return bad(ap, "bufferView " + std::to_string(buffer_view) + " does not exist");
  const auto& bv = model_.bufferViews[size_t(buffer_view)];
  const std::string bp = "/bufferViews/" + std::to_string(buffer_view);
  if (bv.buffer < 0 || size_t(bv.buffer) >= model_.buffers.size())
    return bad(bp, "buffer " + std::to_string(bv.buffer) + " does not exist");
  const auto& buf = model_.buffers[size_t(bv.buffer)];
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
    return bad(bp, "byteOffset " + std::to_string(bv.byteOffset) + " + byteLength " +
                       std::to_string(bv.byteLength) + " exceeds buffer " +
                       std::to_string(bv.buffer) + " of " + std::to_string(buf.data.size()) +
                       " bytes");
  if (count > 0) {
    const uint64_t need = uint64_t(byte_offset) + uint64_t(stride) * (count - 1) + element_size;
    if (byte_offset > bv.byteLength || need > bv.byteLength)
      return bad(ap, "count " + std::to_string(count) + " needs " + std::to_string(need) +
                         " bytes but its bufferView holds " + std::to_string(bv.byteLength));
  }
  *data = buf.data.data() + bv.byteOffset + byte_offset;
  return Status::ok();
}

Status Importer::readRaw(int a, const std::string& pointer, std::vector<double>* out) {
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, "accessor " + std::to_string(a) + " does not exist (" +
                            std::to_string(model_.accessors.size()) + " accessors)");
  const std::string ap = "/accessors/" + std::to_string(a);
  const auto& acc = model_.accessors[size_t(a)];
  const size_t cs = componentSize(acc.componentType);
  const int nc = componentCount(acc.type);
  if (cs == 0) return bad(ap + "/componentType", "unknown componentType " + std::to_string(acc.componentType));
  if (nc == 0) return bad(ap + "/type", "a vertex attribute or index cannot be a matrix");
  // A million vertices per accessor is common; a billion is a malformed count.
  if (acc.count > (size_t(1) << 28)) return bad(ap + "/count", "count " + std::to_string(acc.count) + " is too large");
  const size_t element = cs * size_t(nc);
  // No bufferView: zeros (glTF 2.0 §3.6.2.3), which cost memory but no file bytes, so a tiny
  // file could ask for gigabytes: such accessors are capped, and all decoding has a budget.
  if (acc.bufferView < 0 && acc.count > kMaxUnbackedElements)
    return bad(ap + "/count", "count " + std::to_string(acc.count) + " with no bufferView: at most " +
                                  std::to_string(kMaxUnbackedElements) + " zero-filled elements");
  accessor_bytes_ += uint64_t(acc.count) * uint64_t(nc) * sizeof(double);
  if (accessor_bytes_ > kMaxDecodedAccessorBytes)
    return bad(ap, "the scene's accessors decode to more than " +
                       std::to_string(kMaxDecodedAccessorBytes >> 30) + " GiB");
  out->assign(acc.count * size_t(nc), 0.0);
  if (acc.bufferView >= 0) {
    size_t stride = element;
    if (size_t(acc.bufferView) < model_.bufferViews.size() &&
        model_.bufferViews[size_t(acc.bufferView)].byteStride != 0)
      stride = model_.bufferViews[size_t(acc.bufferView)].byteStride;
    if (stride < element)
      return bad("/bufferViews/" + std::to_string(acc.bufferView),
                 "byteStride " + std::to_string(stride) + " is smaller than the element (" +
                     std::to_string(element) + " bytes)");
    const uint8_t* data = nullptr;
    PB_RETURN_IF_ERROR(span(acc.bufferView, acc.byteOffset, acc.count, element, stride, ap, &data));
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < nc; ++c)
        (*out)[i * size_t(nc) + size_t(c)] = loadComponent(data + i * stride + size_t(c) * cs, acc.componentType);
  }
  if (acc.sparse.isSparse) {
    const auto& sp = acc.sparse;
    const std::string sp_ptr = ap + "/sparse";
    if (sp.count < 1 || size_t(sp.count) > acc.count)
      return bad(sp_ptr + "/count", "must lie in [1, " + std::to_string(acc.count) + "]");
    const int it = sp.indices.componentType;
    if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return bad(sp_ptr + "/indices/componentType", "must be an unsigned integer type");
    if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
      return bad(sp_ptr, "byteOffset must be >= 0");
    const size_t n = size_t(sp.count), is = componentSize(it);
    const uint8_t *idx = nullptr, *val = nullptr;
    PB_RETURN_IF_ERROR(span(sp.indices.bufferView, size_t(sp.indices.byteOffset), n, is, is,
                            sp_ptr + "/indices", &idx));
    PB_RETURN_IF_ERROR(span(sp.values.bufferView, size_t(sp.values.byteOffset), n, element,
                            element, sp_ptr + "/values", &val));
    for (size_t k = 0; k < n; ++k) {
      const double target = loadComponent(idx + k * is, it);
      if (!(target < double(acc.count)))
        return bad(sp_ptr + "/indices", "index " + std::to_string(uint64_t(target)) +
                                            " is out of range (count " + std::to_string(acc.count) + ")");
      for (int c = 0; c < nc; ++c)
        (*out)[size_t(target) * size_t(nc) + size_t(c)] =
            loadComponent(val + k * element + size_t(c) * cs, acc.componentType);
    }
  }
  return Status::ok();
}

Status Importer::readAttribute(int a, const std::string& pointer, const AttributeRule& rule,
                               std::vector<glm::vec4>* out, int* components) {
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, std::string(rule.name) + " accessor " + std::to_string(a) + " does not exist");
  const std::string ap = "/accessors/" + std::to_string(a);
  const auto& acc = model_.accessors[size_t(a)];
  const int nc = componentCount(acc.type);
  if (std::find(rule.component_counts.begin(), rule.component_counts.end(), nc) ==
      rule.component_counts.end())
    return bad(ap + "/type", std::string(rule.name) + " cannot have type " + std::to_string(acc.type));
  const int ct = acc.componentType;
  const bool is_float = ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool is_signed = ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_SHORT;
  const bool small_int = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT || is_signed;
  if (!is_float && !(small_int && (acc.normalized || rule.allow_integer) &&
                     (!is_signed || rule.allow_signed)))
    return bad(ap + "/componentType", std::string(rule.name) + " cannot be stored as componentType " +
                                          std::to_string(ct) + (acc.normalized ? " (normalized)" : ""));
  std::vector<double> raw;
  PB_RETURN_IF_ERROR(readRaw(a, pointer, &raw));
  out->assign(acc.count, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  for (size_t i = 0; i < acc.count; ++i)
    for (int c = 0; c < nc; ++c) {
      const double v = raw[i * size_t(nc) + size_t(c)];
      (*out)[i][c] = float(acc.normalized ? normalizeComponent(v, ct) : v);
    }
  *components = nc;
  return Status::ok();
}

Status Importer::readIndices(int a, const std::string& pointer, size_t vertex_count,
                             std::vector<uint32_t>* out) {
  if (a < 0 || size_t(a) >= model_.accessors.size())
    return bad(pointer, "indices accessor " + std::to_string(a) + " does not exist");
  const auto& acc = model_.accessors[size_t(a)];
  const std::string ap = "/accessors/" + std::to_string(a);
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    return bad(ap, "indices must be unsigned byte, short or int (componentType " +
                       std::to_string(acc.componentType) + ")");
  if (acc.type != TINYGLTF_TYPE_SCALAR) return bad(ap, "indices must be SCALAR");
  std::vector<double> raw;
  PB_RETURN_IF_ERROR(readRaw(a, pointer, &raw));
  out->resize(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    if (!(raw[i] < double(vertex_count)))
      return bad(ap, "index " + std::to_string(i) + " is " + std::to_string(uint64_t(raw[i])) +
                         " but there are " + std::to_string(vertex_count) + " vertices");
    (*out)[i] = uint32_t(raw[i]);
  }
  return Status::ok();
}

Status Importer::decodeTexture(int t, const std::string& pointer, int32_t* scene_texture) {
  *scene_texture = -1;
  if (auto it = decoded_.find(t); it != decoded_.end()) {
    *scene_texture = it->second;
    return Status::ok();
  }
  if (t < 0 || size_t(t) >= model_.textures.size())
    return bad(pointer + "/index", "texture " + std::to_string(t) + " does not exist");
  const auto& tex = model_.textures[size_t(t)];
  const std::string tp = "/textures/" + std::to_string(t);
  std::string failure;
  Texture out;
  int source = tex.source;
  // EXT_texture_webp names its WebP image in the extension (core/image_io decodes WebP).
  if (auto it = tex.extensions.find("EXT_texture_webp");
      it != tex.extensions.end() && it->second.Has("source") && it->second.Get("source").IsInt())
    source = it->second.Get("source").GetNumberAsInt();
  if (source < 0 || size_t(source) >= model_.images.size()) {
    // KHR_texture_basisu and others put the image in an extension instead.
    failure = tex.extensions.empty() ? "has no image source"
                                     : "uses an image extension (" + tex.extensions.begin()->first +
                                           ") that probebake does not decode";
  } else {
    const auto& img = model_.images[size_t(source)];
    const std::vector<unsigned char>* bytes =
        size_t(source) < images_.size() ? &images_[size_t(source)] : nullptr;
    if (!bytes || bytes->empty()) {
      failure = "image " + std::to_string(source) +
                (img.uri.empty() ? std::string(" has no data") : " '" + img.uri + "' could not be read");
    } else {
      const Status s = decodeTextureImage(*bytes, &out.width, &out.height, &out.rgba);
      if (!s.isOk()) failure = "image " + std::to_string(source) + ": " + s.message();
      // A budget for all decoded texels, so a file of many huge images cannot exhaust memory.
      constexpr size_t kTextureBudget = size_t(2) << 30;
      if (s.isOk() && (decoded_bytes_ += out.rgba.size()) > kTextureBudget) {
        failure = "image " + std::to_string(source) + ": the decoded textures exceed 2 GiB";
        out = Texture{};
      }
    }
  }
  if (!failure.empty()) {
    if (options_.strict)
      return bad(tp, failure + " (strict import)");
    warn("W101", tp, failure + "; the material uses its factor only");
    ++scene_->counts.textures_failed;
    decoded_[t] = -1;
    return Status::ok();
  }
  if (tex.sampler >= 0) {
    if (size_t(tex.sampler) >= model_.samplers.size())
      return bad(tp + "/sampler", "sampler " + std::to_string(tex.sampler) + " does not exist");
    const auto& smp = model_.samplers[size_t(tex.sampler)];
    auto wrap = [](int w) {
      return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE ? Wrap::kClampToEdge
             : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Wrap::kMirroredRepeat
                                                           : Wrap::kRepeat;
    };
    out.wrap_s = wrap(smp.wrapS);
    out.wrap_t = wrap(smp.wrapT);
    out.nearest = smp.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
  }
  *scene_texture = int32_t(scene_->textures.size());
  scene_->textures.push_back(std::move(out));
  ++scene_->counts.textures;
  decoded_[t] = *scene_texture;
  return Status::ok();
}

Status Importer::readTextureRef(const tinygltf::TextureInfo& info, const std::string& pointer,
                                TextureRef* out) {
  *out = TextureRef{};
  if (info.index < 0) return Status::ok();
  out->texcoord = info.texCoord;
  if (auto it = info.extensions.find("KHR_texture_transform"); it != info.extensions.end()) {
    const std::string xp = pointer + "/extensions/KHR_texture_transform";
    const auto& x = it->second;
    auto number = [&](const tinygltf::Value& v, const std::string& p, float* f) -> Status {
      if (!v.IsNumber()) return bad(p, "must be a number");
      *f = float(v.GetNumberAsDouble());
      if (!std::isfinite(*f)) return bad(p, "must be finite");
      return Status::ok();
    };
    auto pair = [&](const char* key, glm::vec2* v) -> Status {
      if (!x.Has(key)) return Status::ok();
      const auto& a = x.Get(key);
      if (!a.IsArray() || a.ArrayLen() != 2) return bad(xp + "/" + key, "expected 2 numbers");
      for (int k = 0; k < 2; ++k)
        PB_RETURN_IF_ERROR(number(a.Get(k), xp + "/" + key + "/" + std::to_string(k), &(*v)[k]));
      return Status::ok();
    };
    glm::vec2 offset(0.0f), scale(1.0f);
    float rotation = 0.0f;
    PB_RETURN_IF_ERROR(pair("offset", &offset));
    PB_RETURN_IF_ERROR(pair("scale", &scale));
    if (x.Has("rotation")) PB_RETURN_IF_ERROR(number(x.Get("rotation"), xp + "/rotation", &rotation));
    if (x.Has("texCoord")) {
      if (!x.Get("texCoord").IsInt()) return bad(xp + "/texCoord", "must be an integer");
      out->texcoord = x.Get("texCoord").GetNumberAsInt();
    }
    out->transform = textureTransform(offset, rotation, scale);
  }
  if (out->texcoord < 0 || out->texcoord > 1) {
    warn("W102", pointer + "/texCoord", "TEXCOORD_" + std::to_string(out->texcoord) +
                                    " is not read (only sets 0 and 1); the texture is ignored");
    *out = TextureRef{};
    return Status::ok();
  }
  PB_RETURN_IF_ERROR(decodeTexture(info.index, pointer, &out->texture));
  if (out->texture >= 0) scene_->store_uv[out->texcoord] = true;
  return Status::ok();
}

Status Importer::readMaterials() {
  for (size_t i = 0; i < model_.materials.size(); ++i) {
    const auto& m = model_.materials[i];
    const std::string p = "/materials/" + std::to_string(i);
    Material out;
    const auto& bc = m.pbrMetallicRoughness.baseColorFactor;
    if (bc.size() == 4) {
      out.albedo = glm::vec3(float(bc[0]), float(bc[1]), float(bc[2]));
      out.alpha = float(bc[3]);
    }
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
      // Emission is stored as float32: a strength beyond its range is refused here, where it
      // is written, rather than blamed on emissiveFactor once the product overflows.
      if (!(strength >= 0) || !std::isfinite(strength) || strength > 3.0e38)
        return bad(p + "/extensions/KHR_materials_emissive_strength/emissiveStrength",
                   "must be a finite number >= 0 within float range, found " + jsonText(nlohmann::json(strength)));
    }
    out.emission *= float(strength);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(out.albedo[c]) || out.albedo[c] < 0 || out.albedo[c] > 1)
        return bad(p + "/pbrMetallicRoughness/baseColorFactor", "components must lie in [0, 1]");
      if (!std::isfinite(out.emission[c]) || out.emission[c] < 0)
        return bad(p + "/emissiveFactor", "components must be finite and >= 0");
    }
    if (!(out.alpha >= 0 && out.alpha <= 1))
      return bad(p + "/pbrMetallicRoughness/baseColorFactor/3", "alpha must lie in [0, 1]");
    out.double_sided = m.doubleSided;
    if (m.alphaMode == "MASK") out.alpha_mode = AlphaMode::kMask;
    else if (m.alphaMode == "BLEND") out.alpha_mode = AlphaMode::kBlend;
    else if (m.alphaMode != "OPAQUE") return bad(p + "/alphaMode", "unknown alphaMode '" + m.alphaMode + "'");
    out.alpha_cutoff = float(m.alphaCutoff);
    if (!(out.alpha_cutoff >= 0) || !std::isfinite(out.alpha_cutoff))
      return bad(p + "/alphaCutoff", "must be a finite number >= 0");
    PB_RETURN_IF_ERROR(readTextureRef(m.pbrMetallicRoughness.baseColorTexture,
                                      p + "/pbrMetallicRoughness/baseColorTexture", &out.base_color));
    if (out.emits())
      PB_RETURN_IF_ERROR(readTextureRef(m.emissiveTexture, p + "/emissiveTexture", &out.emissive));
    scene_->materials.push_back(out);
  }
  scene_->counts.materials = model_.materials.size();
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
    PB_RETURN_IF_ERROR(readLightBake(l.extras, p + "/extras", &out.bake));
    out.name = l.name;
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
  PB_RETURN_IF_ERROR(readLightBake(node.extras, "/nodes/" + std::to_string(node_index) + "/extras", &l.bake));
  if (l.name.empty()) l.name = node.name;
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
  if (glm::any(glm::greaterThan(l.intensity, glm::vec3(0.0f)))) {
    scene_->lights.push_back(l);
    light_def_of_.push_back(uint32_t(li));
  }
  return Status::ok();
}

Status Importer::readLightBake(const tinygltf::Value& extras, const std::string& pointer,
                               LightBake* mode) const {
  if (!extras.IsObject()) return Status::ok();
  const tinygltf::Value* v = nullptr;
  std::string at;
  if (extras.Has("probebake") && extras.Get("probebake").IsObject() && extras.Get("probebake").Has("bake")) {
    v = &extras.Get("probebake").Get("bake");
    at = pointer + "/probebake/bake";
  } else if (extras.Has("probebake_bake")) {
    v = &extras.Get("probebake_bake");
    at = pointer + "/probebake_bake";
  }
  if (!v) return Status::ok();
  if (!v->IsString() || !parseName(kLightBakeNames, v->Get<std::string>(), mode))
    return bad(at, "must be \"all\", \"indirect\" or \"none\"");
  return Status::ok();
}

Status Importer::applyLightBake() {
  std::vector<PunctualLight>& lights = scene_->lights;
  for (const auto& [key, mode] : options_.light_bake) {
    bool matched = key == "*";
    for (size_t i = 0; i < lights.size(); ++i)
      if (key == "*" || key == lights[i].name || key == std::to_string(light_def_of_[i])) {
        lights[i].bake = mode;
        matched = true;
      }
    if (!matched) {
      std::string names;
      for (size_t i = 0; i < lights.size() && i < 8; ++i)
        names += (i ? ", " : "") + (lights[i].name.empty() ? std::to_string(light_def_of_[i]) : lights[i].name);
      return {ErrorCode::kUsage, path_ + ": --light-bake " + key + "=" + nameOf(kLightBakeNames, mode) +
                                     ": no light of the scene has that name or KHR light index (" +
                                     (lights.empty() ? std::string("it has none") : "its lights: " + names) + ")"};
    }
  }
  const std::vector<LightBake>& record = options_.light_bake_record;
  if (!record.empty() && record.size() != lights.size())
    warn("W110", "/extensions/KHR_lights_punctual",
         "the probe file records the bake modes of " + std::to_string(record.size()) +
             " lights, the scene has " + std::to_string(lights.size()) + "; the scene's own are used");
  else
    for (size_t i = 0; i < record.size(); ++i) lights[i].bake = record[i];
  scene_->light_bake.clear();
  for (const PunctualLight& l : lights) {
    scene_->light_bake.push_back(l.bake);
    scene_->counts.lights_indirect += l.bake == LightBake::kIndirect;
    scene_->counts.lights_none += l.bake == LightBake::kNone;
  }
  lights.erase(std::remove_if(lights.begin(), lights.end(),
                              [](const PunctualLight& l) { return l.bake == LightBake::kNone; }),
               lights.end());
  return Status::ok();
}

Status Importer::addMesh(int mesh_index, const glm::mat4& world_from_mesh) {
  const std::string mp = "/meshes/" + std::to_string(mesh_index);
  if (mesh_index < 0 || size_t(mesh_index) >= model_.meshes.size())
    return bad(mp, "mesh does not exist");
  const bool flip = glm::determinant(glm::mat3(world_from_mesh)) < 0;
  const auto& mesh = model_.meshes[size_t(mesh_index)];
  scene_->beginObject();
  static const AttributeRule kPosition{"POSITION", {3}, true, true};
  static const AttributeRule kTexcoord{"TEXCOORD", {2}, true, true};
  static const AttributeRule kColour{"COLOR_0", {3, 4}, false, false};
  std::vector<glm::vec4> positions, uv[2], colour;
  std::vector<uint32_t> indices;
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const auto& prim = mesh.primitives[pi];
    const std::string pp = mp + "/primitives/" + std::to_string(pi);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      if (mode > TINYGLTF_MODE_TRIANGLE_FAN) return bad(pp + "/mode", "unknown primitive mode");
      warn("W103", pp, "points and lines do not take part in lighting; skipped");
      ++scene_->counts.primitives_skipped;
      continue;
    }
    if (prim.extensions.count("KHR_draco_mesh_compression"))
      return {ErrorCode::kUnsupported,
              path_ + ": " + pp + "/extensions: KHR_draco_mesh_compression is not supported"};
    auto pos = prim.attributes.find("POSITION");
    if (pos == prim.attributes.end()) {
      warn("W104", pp, "primitive has no POSITION; skipped");
      ++scene_->counts.primitives_skipped;
      continue;
    }
    int nc = 0;
    PB_RETURN_IF_ERROR(readAttribute(pos->second, pp + "/attributes/POSITION", kPosition, &positions, &nc));
    auto optional = [&](const char* name, const AttributeRule& rule, bool wanted,
                        std::vector<glm::vec4>* out) -> Status {
      out->clear();
      auto it = prim.attributes.find(name);
      if (!wanted || it == prim.attributes.end()) return Status::ok();
      int n = 0;
      PB_RETURN_IF_ERROR(readAttribute(it->second, pp + "/attributes/" + name, rule, out, &n));
      if (out->size() != positions.size())
        return bad(pp + "/attributes/" + name, std::string(name) + " has " +
                                                   std::to_string(out->size()) + " elements but POSITION has " +
                                                   std::to_string(positions.size()));
      return Status::ok();
    };
    PB_RETURN_IF_ERROR(optional("TEXCOORD_0", kTexcoord, scene_->store_uv[0], &uv[0]));
    PB_RETURN_IF_ERROR(optional("TEXCOORD_1", kTexcoord, scene_->store_uv[1], &uv[1]));
    PB_RETURN_IF_ERROR(optional("COLOR_0", kColour, scene_->store_colour, &colour));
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
    for (auto& p : positions) {
      p = world_from_mesh * glm::vec4(glm::vec3(p), 1.0f);
      for (int a = 0; a < 3; ++a)  // non-finite vertices: their triangles are dropped, counted
        if (std::isfinite(p[a]) && std::abs(p[a]) > kMaxTraceableCoordinate)
          return bad(pp + "/attributes/POSITION",
                     "a vertex lies beyond 1e18 scene units in world space, where rays cannot "
                     "be traced");
    }
    const bool corners = scene_->store_uv[0] || scene_->store_uv[1] || scene_->store_colour;
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
      if (flip) std::swap(b, c);
      if (!corners) {
        scene_->addTriangle(glm::vec3(positions[a]), glm::vec3(positions[b]),
                            glm::vec3(positions[c]), material);
        return;
      }
      Corners k;
      const uint32_t v[3] = {a, b, c};
      for (int i = 0; i < 3; ++i) {
        for (int set = 0; set < 2; ++set)
          if (!uv[set].empty()) k.uv[set][i] = glm::vec2(uv[set][v[i]]);
        if (!colour.empty()) k.colour[i] = colour[v[i]];
      }
      scene_->addTriangle(glm::vec3(positions[a]), glm::vec3(positions[b]), glm::vec3(positions[c]),
                          material, &k);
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

// A boolean-like extras value: true, or a non-zero number (Blender exports 0/1 ints).
bool truthy(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsNumber()) return v.GetNumberAsDouble() != 0.0;
  return false;
}

Status Importer::readAuthoring(int node_index, const tinygltf::Node& node,
                               const glm::mat4& world_from_node, bool* is_helper) {
  *is_helper = false;
  const auto& ex = node.extras;
  if (!ex.IsObject()) return Status::ok();
  const std::string np = "/nodes/" + std::to_string(node_index) + "/extras";
  const tinygltf::Value* probe = nullptr;
  const tinygltf::Value* volume = nullptr;
  const tinygltf::Value* spacing = nullptr;
  std::string base;
  if (ex.Has("probebake")) {
    const auto& pb = ex.Get("probebake");
    if (!pb.IsObject()) return bad(np + "/probebake", "must be an object");
    base = np + "/probebake/";
    if (pb.Has("probe")) probe = &pb.Get("probe");
    if (pb.Has("volume")) volume = &pb.Get("volume");
    if (pb.Has("spacing")) spacing = &pb.Get("spacing");
    if (volume && volume->IsObject() && volume->Has("spacing")) spacing = &volume->Get("spacing");
  } else {
    base = np + "/probebake_";
    if (ex.Has("probebake_probe")) probe = &ex.Get("probebake_probe");
    if (ex.Has("probebake_volume")) volume = &ex.Get("probebake_volume");
    if (ex.Has("probebake_spacing")) spacing = &ex.Get("probebake_spacing");
  }
  for (auto [v, key] : {std::pair{probe, "probe"}, std::pair{volume, "volume"}})
    if (v && !v->IsBool() && !v->IsNumber() && !(v == volume && v->IsObject()))
      return bad(base + key, "must be true or false");
  const bool is_probe = probe && truthy(*probe);
  const bool is_volume = volume && (volume->IsObject() || truthy(*volume));
  if (is_probe && is_volume) return bad(np, "a node is either a probe marker or a volume, not both");
  if (is_probe) {
    const glm::vec3 at(world_from_node[3]);
    if (!(glm::all(glm::lessThan(glm::abs(at), glm::vec3(kMaxTraceableCoordinate)))))
      return bad(np, "the probe marker lies at a coordinate beyond 1e18, where rays cannot be traced");
    scene_->markers.push_back(at);
    scene_->marker_nodes.push_back(uint32_t(node_index));
    ++scene_->counts.markers;
  }
  if (is_volume) {
    ProbeVolume v;
    v.world_from_cube = world_from_node;
    v.node = uint32_t(node_index);
    if (spacing) {
      if (!spacing->IsNumber() || !(spacing->GetNumberAsDouble() > 0) ||
          !std::isfinite(spacing->GetNumberAsDouble()))
        return bad(base + "spacing", "must be a number > 0 (scene units)");
      v.spacing = float(spacing->GetNumberAsDouble());
    }
    if (!(std::abs(glm::determinant(glm::mat3(world_from_node))) > 0))
      warn("W105", "/nodes/" + std::to_string(node_index), "probe volume is flat (a zero scale)");
    scene_->volumes.push_back(v);
    ++scene_->counts.volumes;
  }
  *is_helper = is_probe || is_volume;
  if (*is_helper && node.mesh >= 0)
    warn("W106", "/nodes/" + std::to_string(node_index),
         "the mesh of a probe marker or volume node is a helper and is not baked");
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
    bool helper = false;
    PB_RETURN_IF_ERROR(readAuthoring(item.node, node, world_from_node, &helper));
    if (node.mesh >= 0 && !helper) PB_RETURN_IF_ERROR(addMesh(node.mesh, world_from_node));
    PB_RETURN_IF_ERROR(addLight(item.node, node, world_from_node));
    if (node.camera >= 0 && !scene_->has_camera) {
      if (size_t(node.camera) >= model_.cameras.size())
        return bad(np + "/camera", "camera " + std::to_string(node.camera) + " does not exist");
      const auto& cam = model_.cameras[size_t(node.camera)];
      const glm::vec3 f = -glm::vec3(world_from_node[2]), u = glm::vec3(world_from_node[1]);
      if (cam.type == "perspective" && glm::length(f) > 0 && glm::length(glm::cross(f, u)) > 0 &&
          cam.perspective.yfov > 0 && cam.perspective.yfov < 3.1) {
        scene_->has_camera = true;
        scene_->camera = {glm::vec3(world_from_node[3]), glm::normalize(f), glm::normalize(u),
                          float(cam.perspective.yfov), uint32_t(item.node)};
      }
    }
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.push_back({*it, world_from_node});
  }
  return Status::ok();
}

Status Importer::run() {
  const int scene_index = options_.scene_index;
  PB_RETURN_IF_ERROR(checkGltfVersion(path_, model_.asset.version));
  for (size_t i = 0; i < model_.extensionsRequired.size(); ++i) {
    const std::string& e = model_.extensionsRequired[i];
    if (kSupportedRequired.count(e)) continue;
    if (!options_.allow_unsupported_required)
      return {ErrorCode::kUnsupported,
              path_ + ": /extensionsRequired/" + std::to_string(i) + ": requires extension " + e +
                  ", which probebake does not support (allowing unsupported required extensions ignores it)"};
    warn("W107", "/extensionsRequired/" + std::to_string(i),
         "requires extension " + e + ", which probebake ignores (unsupported required extensions allowed)");
  }
  for (const auto& mesh : model_.meshes)
    for (const auto& prim : mesh.primitives)
      if (prim.attributes.count("COLOR_0")) scene_->store_colour = true;
  PB_RETURN_IF_ERROR(readMaterials());
  PB_RETURN_IF_ERROR(readLights());
  std::vector<char> seen(model_.nodes.size(), 0);
  std::vector<int> roots;
  if (scene_index >= 0) {
    if (size_t(scene_index) >= model_.scenes.size())
      return {ErrorCode::kUsage, path_ + ": scene " + std::to_string(scene_index) +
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
    warn("W108", "/scenes", "the file defines no scene; using all root nodes");
  }
  for (int r : roots) PB_RETURN_IF_ERROR(visit(r, glm::mat4(1.0f), &seen));
  return applyLightBake();
}

}  // namespace

bool parseLightBakeRule(const std::string& text, std::pair<std::string, LightBake>* rule) {
  const size_t eq = text.rfind('=');
  if (eq == std::string::npos || eq == 0) return false;
  rule->first = text.substr(0, eq);
  return parseName(kLightBakeNames, text.substr(eq + 1), &rule->second);
}

Status importGltf(const std::string& path, const ImportOptions& options, Reporter& reporter,
                  Scene* scene) {
  *scene = Scene{};
  scene->sky = options.sky;
  scene->headroom = options.headroom;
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
  if (!glb && fs::path(path).extension() == ".glb")
    return {ErrorCode::kBadInput,
            path + ": GLB offset 0: the magic is " + printableTag(bytes, 0) + ", expected 'glTF'"};
  // Guard nlohmann's recursive parser against stack overflow on deeply nested JSON.
  const char* json = reinterpret_cast<const char*>(bytes.data());
  size_t json_size = bytes.size();
  if (glb) {
    uint32_t len = 0;
    PB_RETURN_IF_ERROR(checkGlbHeader(path, bytes, &len));
    json += 20;
    json_size = std::min<size_t>(len, bytes.size() - 20);
  }
  if (jsonDepth(json, json_size) > kMaxJsonDepth)
    return {ErrorCode::kBadInput, path + ": JSON nests deeper than " +
                                      std::to_string(kMaxJsonDepth) + " levels"};
  std::vector<UriEntry> uris;
  PB_RETURN_IF_ERROR(checkWhatTinygltfLoses(path, json, json_size, &uris));

  std::error_code cec;
  Confinement confinement{fs::weakly_canonical(fs::absolute(path).parent_path(), cec), {}, {}};
  if (cec) return {ErrorCode::kIo, path + ": cannot resolve the asset's folder"};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&fileExists, &expandPath, &readWholeFile, &writeWholeFile, &confinement});
  EncodedImages images;
  loader.SetImageLoader(&keepImageBytes, &images);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    const std::string base = confinement.root.string();
    ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                           unsigned(bytes.size()), base)
             : loader.LoadASCIIFromString(&model, &err, &warn, json, unsigned(bytes.size()), base);
  } catch (const std::bad_alloc&) {
    // tinygltf allocates what a file declares before checking it holds that much.
    return {ErrorCode::kBadInput, path + ": the glTF parser ran out of memory on sizes the file "
                                         "declares but does not hold"};
  } catch (const std::exception& e) {
    return {ErrorCode::kBadInput, path + ": the glTF parser failed: " + e.what()};
  } catch (...) {
    return {ErrorCode::kBadInput, path + ": the glTF parser failed"};
  }
  if (!ok && !confinement.refused.empty()) {
    return {ErrorCode::kBadInput, path + ": URI '" + confinement.refused +
                                      "' resolves outside the asset's folder; refused"};
  }
  if (!ok) return {ErrorCode::kBadInput, path + ": " + tinygltfError(err, uris)};
  try {
    Importer importer(path, model, options, images, reporter, scene);
    PB_RETURN_IF_ERROR(importer.run());
  } catch (const std::exception& e) {
    return {ErrorCode::kBadInput, path + ": " + e.what()};
  }
  scene->files = std::move(confinement.read);
  if (scene->triangles.empty())
    reporter.warning({path, "", "the scene has no triangles; probes see only the sky and lights", "W109"});
  return Status::ok();
}

}  // namespace probebake
