// SPDX-License-Identifier: AGPL-3.0-or-later
// Import features, each on a tiny scene written by the test (tests/gltf_builder.h): transform
// order, strip/fan triangulation, quantized and sparse accessors, textures (sRGB, wrap,
// KHR_texture_transform), vertex colour, emissive strength, alpha MASK/BLEND, lights through
// the glTF path, probe markers and volumes, scene selection and the texture-failure policy.
#include <gtest/gtest.h>

#include <cmath>

#include "bake/bake.h"
#include "bake/ray_tracer.h"
#include "gltf_builder.h"
#include "import/gltf_import.h"
#include "placement/placement.h"
#include "placement/probe_set.h"
#include "probebake/constants.h"
#include "probebake/sh.h"
#include "test_util.h"

namespace probebake {
namespace {

using nlohmann::json;
using testing::GltfBuilder;
using testing::TempDir;


struct Imported {
  Status status;
  Scene scene;
  std::vector<std::string> warnings;
};

Imported load(GltfBuilder& b, ImportOptions options = {}) {
  TempDir dir;
  Imported r;
  Reporter quiet(Reporter::Mode::kQuiet);
  r.status = importGltf(dir.write("t.gltf", b.str()), options, quiet, &r.scene);
  for (const auto& w : quiet.warnings()) r.warnings.push_back(w.text());
  return r;
}

// A unit right triangle in the z = 0 plane facing +z, optionally with attributes.
json trianglePrimitive(GltfBuilder& b, json extra_attributes = json::object()) {
  json attributes = {{"POSITION", b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3)}};
  attributes.update(extra_attributes);
  return {{"attributes", attributes}};
}

glm::vec3 normalOf(const Scene& s, size_t t) { return s.normals[t]; }

float srgb(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

TEST(GltfFeatures, ChildTransformAppliesAfterTheParentsTrsInSpecOrder) {
  GltfBuilder b;
  const int mesh = b.mesh(trianglePrimitive(b));
  // Child: scale 2 then translate (1, 0, 0). Parent: rotate 90 deg about +z then translate +y.
  const int child = b.node({{"mesh", mesh}, {"scale", {2, 2, 2}}, {"translation", {1, 0, 0}}}, false);
  b.node({{"children", {child}}, {"rotation", {0, 0, 0.7071067811865476, 0.7071067811865476}},
          {"translation", {0, 3, 0}}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  // (1, 0, 0) -> child S: (2, 0, 0) -> child T: (3, 0, 0) -> parent R: (0, 3, 0) -> T: (0, 6, 0).
  const glm::vec3 v = r.scene.vertices[1];
  EXPECT_NEAR(v.x, 0.0f, 1e-5f);
  EXPECT_NEAR(v.y, 6.0f, 1e-5f);
  EXPECT_NEAR(v.z, 0.0f, 1e-5f);
}

TEST(GltfFeatures, StripsAndFansTriangulateWithOneConsistentWinding) {
  // Five points on a zig-zag (strip) and around a centre (fan), all in z = 0, counter-clockwise
  // seen from +z as glTF defines: every triangle must face +z.
  for (int mode : {5, 6}) {
    GltfBuilder b;
    const std::vector<float> strip = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0};
    const std::vector<float> fan = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, -1, 1, 0};
    json prim = {{"attributes", {{"POSITION", b.floats(mode == 5 ? strip : fan, "VEC3", 3)}}},
                 {"mode", mode}};
    b.node({{"mesh", b.mesh(prim)}});
    const auto r = load(b);
    ASSERT_TRUE(r.status.isOk()) << r.status.message();
    ASSERT_EQ(r.scene.triangles.size(), 3u) << mode;
    for (size_t t = 0; t < 3; ++t) EXPECT_GT(normalOf(r.scene, t).z, 0.99f) << mode << " " << t;
  }
}

TEST(GltfFeatures, QuantizedPositionsAndTexcoordsDecodeAsKhrMeshQuantizationSays) {
  GltfBuilder b;
  b.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  // Normalized shorts (x / 32767, min -1), padded to 4-byte elements, dequantized by the node's
  // scale; unsigned-byte positions used as plain integers; normalized ushort UVs.
  const std::vector<int16_t> snorm = {0, 0, 0, 0, 32767, 0, 0, 0, -32768, 16384, 0, 0};
  const std::vector<uint8_t> ubyte = {0, 0, 0, 0, 3, 0, 0, 0, 0, 5, 0, 0};
  const std::vector<uint16_t> uv = {0, 0, 65535, 0, 0, 65535};
  const int a_snorm = b.accessor(snorm, 5122, "VEC3", 3, true);
  b.doc["bufferViews"][b.doc["accessors"][a_snorm]["bufferView"].get<int>()]["byteStride"] = 8;
  const int a_ubyte = b.accessor(ubyte, 5121, "VEC3", 3);
  b.doc["bufferViews"][b.doc["accessors"][a_ubyte]["bufferView"].get<int>()]["byteStride"] = 4;
  const int a_uv = b.accessor(uv, 5123, "VEC2", 3, true);
  b.node({{"mesh", b.mesh({{"attributes", {{"POSITION", a_snorm}, {"TEXCOORD_0", a_uv}}}})},
          {"scale", {10, 10, 10}}});
  b.node({{"mesh", b.mesh({{"attributes", {{"POSITION", a_ubyte}}}})}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  ASSERT_EQ(r.scene.triangles.size(), 2u);
  EXPECT_NEAR(r.scene.vertices[1].x, 10.0f, 1e-5f);                 // 32767 -> 1
  EXPECT_NEAR(r.scene.vertices[2].x, -10.0f, 1e-5f);                // -32768 -> -1 (clamped)
  EXPECT_NEAR(r.scene.vertices[2].y, 10.0f * 16384 / 32767, 1e-4f);
  EXPECT_EQ(r.scene.vertices[4], glm::vec3(3, 0, 0));               // integers as they are
  EXPECT_EQ(r.scene.vertices[5], glm::vec3(0, 5, 0));
}

TEST(GltfFeatures, SparseAccessorSubstitutesIntoZerosWithoutABufferView) {
  GltfBuilder b;
  const std::vector<uint16_t> indices = {1, 2};
  const std::vector<float> values = {4, 0, 0, 0, 4, 0};
  const int iv = b.view(indices.data(), indices.size() * 2);
  const int vv = b.view(values.data(), values.size() * 4);
  b.doc["accessors"].push_back({{"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                                {"sparse", {{"count", 2},
                                            {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                            {"values", {{"bufferView", vv}}}}}});
  b.node({{"mesh", b.mesh({{"attributes", {{"POSITION", 0}}}})}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  ASSERT_EQ(r.scene.triangles.size(), 1u);
  EXPECT_EQ(r.scene.vertices[0], glm::vec3(0, 0, 0));
  EXPECT_EQ(r.scene.vertices[1], glm::vec3(4, 0, 0));
  EXPECT_EQ(r.scene.vertices[2], glm::vec3(0, 4, 0));

  // A sparse index beyond the count is refused with its place.
  GltfBuilder bad = b;
  const std::vector<uint16_t> wild = {1, 7};
  bad.doc["accessors"][0]["sparse"]["indices"]["bufferView"] = bad.view(wild.data(), 4);
  const auto rb = load(bad);
  EXPECT_EQ(rb.status.code(), ErrorCode::kBadInput);
  EXPECT_NE(rb.status.message().find("/accessors/0/sparse/indices"), std::string::npos)
      << rb.status.message();
}

// A triangle with UVs at three texel centres of the 2 x 2 test texture, nearest filtering.
struct TexturedScene {
  GltfBuilder b;
  int material;
  explicit TexturedScene(json texture_info = json::object(), json sampler = {{"magFilter", 9728}}) {
    const int tex = b.texture(testing::kTexture2x2Png, sampler);
    texture_info["index"] = tex;
    material = b.material({{"pbrMetallicRoughness",
                            {{"baseColorFactor", {0.5, 1, 1, 1}}, {"baseColorTexture", texture_info}}}});
    json prim = trianglePrimitive(b, {{"TEXCOORD_0", b.floats({0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}, "VEC2", 2)}});
    prim["material"] = material;
    b.node({{"mesh", b.mesh(prim)}});
  }
};

TEST(GltfFeatures, BaseColorTextureIsSrgbDecodedAndMultipliesTheFactor) {
  TexturedScene t;
  const auto r = load(t.b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(r.scene.counts.textures, 1u);
  // Barycentrics (0,0), (1,0), (0,1) are the corners: red, green, blue texels.
  const glm::vec3 red = r.scene.surface(0, 0, 0).albedo;
  const glm::vec3 green = r.scene.surface(0, 1, 0).albedo;
  const glm::vec3 blue = r.scene.surface(0, 0, 1).albedo;
  EXPECT_NEAR(red.x, 0.5f, 1e-6f);  // factor 0.5 x sRGB 255 -> 1
  EXPECT_EQ(red.y, 0.0f);
  EXPECT_NEAR(green.y, 1.0f, 1e-6f);
  EXPECT_NEAR(blue.z, 1.0f, 1e-6f);
  // Bilinear: halfway between the red and green texel centres, sRGB decoded per texel.
  TexturedScene lin(json::object(), json::object());
  const auto rl = load(lin.b);
  ASSERT_TRUE(rl.status.isOk());
  const glm::vec3 mid = rl.scene.surface(0, 0.5f, 0).albedo;
  EXPECT_NEAR(mid.x, 0.5f * 0.5f, 1e-5f);
  EXPECT_NEAR(mid.y, 0.5f, 1e-5f);
  EXPECT_NEAR(srgb(128 / 255.0f), 0.2158605f, 1e-6f);  // the LUT's curve, exactly
}

TEST(GltfFeatures, TextureTransformOffsetRotationAndScaleFollowTheExtensionMatrix) {
  // Offset (0.5, 0): the red corner (0.25, 0.25) reads the green texel (0.75, 0.25).
  TexturedScene off(json{{"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}}}}}});
  const auto r = load(off.b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_NEAR(r.scene.surface(0, 0, 0).albedo.y, 1.0f, 1e-6f);
  // Rotation pi/2 with the spec's matrix: u' = u cos r - v sin r, v' = u sin r + v cos r. Corner
  // (0.25, 0.25) -> (-0.25, 0.25) -> wraps to (0.75, 0.25): green; (0.75, 0.25) -> (-0.25, 0.75)
  // -> (0.75, 0.75): the grey texel (128).
  TexturedScene rot(json{{"extensions", {{"KHR_texture_transform", {{"rotation", kPi / 2}}}}}});
  const auto rr = load(rot.b);
  ASSERT_TRUE(rr.status.isOk());
  EXPECT_NEAR(rr.scene.surface(0, 0, 0).albedo.y, 1.0f, 1e-5f);
  EXPECT_NEAR(rr.scene.surface(0, 1, 0).albedo.y, srgb(128 / 255.0f), 1e-5f);
  // Scale (2, 2) with clamp-to-edge: (0.25, 0.75) -> (0.5, 1.5) -> clamps to the bottom row,
  // on the border between blue and grey; nearest picks the texel at x = 0.5 * 2 - 0.5 -> 1.
  TexturedScene scaled(json{{"extensions", {{"KHR_texture_transform", {{"scale", {2, 2}}}}}}},
                       {{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}});
  const auto rs = load(scaled.b);
  ASSERT_TRUE(rs.status.isOk());
  EXPECT_NEAR(rs.scene.surface(0, 0, 1).albedo.y, srgb(128 / 255.0f), 1e-5f);
  // With texCoord overridden to set 1, which the primitive lacks, uv reads (0, 0).
  TexturedScene set1(json{{"extensions", {{"KHR_texture_transform", {{"texCoord", 1}}}}}});
  const auto r1 = load(set1.b);
  ASSERT_TRUE(r1.status.isOk());
  EXPECT_NEAR(r1.scene.surface(0, 1, 0).albedo.x, 0.5f, 1e-6f);  // texel (0, 0): red
}

TEST(GltfFeatures, VertexColourMultipliesTheBaseColour) {
  GltfBuilder b;
  const std::vector<uint8_t> colour = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255};
  const int c = b.accessor(colour, 5121, "VEC4", 3, true);
  json prim = trianglePrimitive(b, {{"COLOR_0", c}});
  prim["material"] = b.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}}}});
  b.node({{"mesh", b.mesh(prim)}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  const glm::vec3 centre = r.scene.surface(0, 1 / 3.0f, 1 / 3.0f).albedo;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(centre[k], 0.5f / 3, 1e-6f);  // COLOR_0 is linear
  EXPECT_NEAR(r.scene.surface(0, 0, 0).albedo.x, 0.5f, 1e-6f);
}

TEST(GltfFeatures, EmissiveStrengthAndTextureScaleTheEmissiveFactor) {
  GltfBuilder b;
  const int tex = b.texture(testing::kTexture2x2Png, {{"magFilter", 9728}});
  json prim = trianglePrimitive(b, {{"TEXCOORD_0", b.floats({0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}, "VEC2", 2)}});
  prim["material"] = b.material({{"emissiveFactor", {1, 0.5, 0.25}},
                                 {"emissiveTexture", {{"index", tex}}},
                                 {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 10}}}}}});
  b.node({{"mesh", b.mesh(prim)}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(r.scene.materials[0].emission, glm::vec3(10, 5, 2.5));
  EXPECT_EQ(r.scene.counts.emissive_triangles, 1u);
  const glm::vec3 red = r.scene.surface(0, 0, 0).emission;  // red texel
  EXPECT_NEAR(red.x, 10.0f, 1e-5f);
  EXPECT_EQ(red.y, 0.0f);
  EXPECT_NEAR(r.scene.surface(0, 0, 1).emission.z, 2.5f, 1e-5f);  // blue texel
}

// A quad in z = 0 over [0, 2] x [0, 1]; uv.x goes 0 -> 1 across x.
GltfBuilder cutoutQuad(const std::string& mode, double factor_alpha, bool textured) {
  GltfBuilder b;
  json pbr = {{"baseColorFactor", {1, 1, 1, factor_alpha}}};
  if (textured) pbr["baseColorTexture"] = {{"index", b.texture(testing::kTexture2x2Png, {{"magFilter", 9728}})}};
  const int m = b.material({{"pbrMetallicRoughness", pbr}, {"alphaMode", mode}, {"doubleSided", true}});
  // Bottom row of the texture (v = 0.75): blue (alpha 1) for x < 1, grey (alpha 0) for x > 1.
  json prim = {{"attributes",
                {{"POSITION", b.floats({0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 0, 0, 2, 1, 0, 0, 1, 0}, "VEC3", 3)},
                 {"TEXCOORD_0", b.floats({0, 0.75f, 1, 0.75f, 1, 0.75f, 0, 0.75f, 1, 0.75f, 0, 0.75f}, "VEC2", 2)}}},
               {"material", m}};
  b.node({{"mesh", b.mesh(prim)}});
  return b;
}

TEST(GltfFeatures, AlphaMaskCutsRaysThroughTransparentTexels) {
  GltfBuilder b = cutoutQuad("MASK", 1.0, true);
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(r.scene, &tracer).isOk());
  const glm::vec3 down(0, 0, -1);
  EXPECT_TRUE(tracer->occluded({0.3f, 0.5f, 1}, down, 0, 10));   // opaque blue half
  EXPECT_FALSE(tracer->occluded({1.7f, 0.5f, 1}, down, 0, 10));  // alpha 0 half
  Hit hit;
  EXPECT_FALSE(tracer->intersect({1.7f, 0.5f, 1}, down, 0, 10, &hit));
}

TEST(GltfFeatures, AlphaBlendBlocksTheCoveredFractionOfRaysDeterministically) {
  GltfBuilder b = cutoutQuad("BLEND", 0.25, false);
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(r.scene, &tracer).isOk());
  const int n = 4000;
  int blocked = 0, again = 0;
  for (int i = 0; i < n; ++i) {
    const glm::vec3 o(0.1f + 1.8f * float(i % 67) / 67.0f, 0.1f + 0.8f * float(i / 67) / 60.0f, 1.0f);
    blocked += tracer->occluded(o, {0, 0, -1}, 0, 10);
    again += tracer->occluded(o, {0, 0, -1}, 0, 10);
  }
  EXPECT_EQ(blocked, again);  // the same ray makes the same choice
  const double sigma = std::sqrt(n * 0.25 * 0.75);
  EXPECT_NEAR(blocked, 0.25 * n, 4.5 * sigma);
}

TEST(GltfFeatures, UndecodableTextureWarnsAndFallsBackUnlessStrict) {
  GltfBuilder b;
  const int tex = b.texture(testing::base64("this is not a PNG"));
  json prim = trianglePrimitive(b);
  prim["material"] = b.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.4, 0.6, 1}},
                                                            {"baseColorTexture", {{"index", tex}}}}}});
  b.node({{"mesh", b.mesh(prim)}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(r.scene.counts.textures_failed, 1u);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("/textures/0"), std::string::npos) << r.warnings[0];
  EXPECT_NEAR(r.scene.surface(0, 0.2f, 0.2f).albedo.y, 0.4f, 1e-6f);
  ImportOptions strict;
  strict.strict = true;
  const auto rs = load(b, strict);
  EXPECT_EQ(rs.status.code(), ErrorCode::kBadInput);
  EXPECT_NE(rs.status.message().find("/textures/0"), std::string::npos) << rs.status.message();
}

TEST(GltfFeatures, UnsupportedRequiredExtensionIsRefusedByNameOrIgnoredOnRequest) {
  GltfBuilder b;
  b.node({{"mesh", b.mesh(trianglePrimitive(b))}});
  b.doc["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
  const auto r = load(b);
  EXPECT_EQ(r.status.code(), ErrorCode::kUnsupported);
  EXPECT_NE(r.status.message().find("KHR_materials_pbrSpecularGlossiness"), std::string::npos);
  ImportOptions allow;
  allow.allow_unsupported_required = true;
  const auto ra = load(b, allow);
  EXPECT_TRUE(ra.status.isOk()) << ra.status.message();
  EXPECT_EQ(ra.warnings.size(), 1u);
}

// A scene holding only a light node, baked at the origin.
ProbeBake bakeLightOnly(const json& light, const json& node_extra) {
  GltfBuilder b;
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] = {light};
  json node = {{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}};
  node.update(node_extra);
  b.node(node);
  const auto r = load(b);
  EXPECT_TRUE(r.status.isOk()) << r.status.message();
  std::unique_ptr<RayTracer> tracer;
  EXPECT_TRUE(RayTracer::build(r.scene, &tracer).isOk());
  BakeSettings settings;
  settings.target_error = 0;
  settings.samples = 16;
  Reporter quiet(Reporter::Mode::kQuiet);
  std::vector<ProbeBake> out;
  uint64_t rays = 0;
  EXPECT_TRUE(bakeProbes(r.scene, *tracer, {{0, 0, 0}}, settings, quiet, &out, &rays).isOk());
  return out.at(0);
}

TEST(GltfFeatures, OneCandelaAtOneMetreAndOneLuxSunGiveOneLuxFromAbove) {
  // The light's illuminance arrives as a delta from +y: radiance SH = E x Y_i(+y), so
  // E = L00 / Y00. (The L2 clamped-cosine reconstruction of a delta reads 1.0625 E; see
  // bake_test.cpp.)
  const double y00 = 0.28209479177387814;
  const ProbeBake point = bakeLightOnly({{"type", "point"}, {"intensity", 1.0}},
                                        {{"translation", {0, 1, 0}}});
  EXPECT_NEAR(point.radiance_sh[0] / y00, 1.0, 1e-6);
  // Directional along -y: the node turns local -z to -y (-90 deg about x).
  const ProbeBake sun = bakeLightOnly({{"type", "directional"}, {"intensity", 1.0}},
                                      {{"rotation", {-0.7071067811865476, 0, 0, 0.7071067811865476}}});
  EXPECT_NEAR(sun.radiance_sh[0] / y00, 1.0, 1e-6);
  const auto y = shBasis<double>(0, 1, 0);
  for (int i = 0; i < kShCoefficients; ++i) EXPECT_NEAR(sun.radiance_sh[size_t(3 * i)], y[size_t(i)], 1e-6);
  // Spot with inner 0.2 and outer 0.6 rad, 2 m up, shining down; the probe is on the axis:
  // E = I / r^2 = 4 / 4 = 1. Range 1.5 < 2 m cuts it to 0.
  const json spot = {{"type", "spot"}, {"intensity", 4.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}};
  const json down = {{"translation", {0, 2, 0}}, {"rotation", {-0.7071067811865476, 0, 0, 0.7071067811865476}}};
  EXPECT_NEAR(bakeLightOnly(spot, down).radiance_sh[0] / y00, 1.0, 1e-6);
  json ranged = spot;
  ranged["range"] = 1.5;
  EXPECT_EQ(bakeLightOnly(ranged, down).radiance_sh[0], 0.0f);
  // Inside its range, the extension's smooth window clamp(1 - (d / range)^4, 0, 1): at 2 m of
  // a 4 m range, 1 - 1/16.
  ranged["range"] = 4.0;
  EXPECT_NEAR(bakeLightOnly(ranged, down).radiance_sh[0] / y00, 0.9375, 1e-6);
}

TEST(GltfFeatures, LightBakeModesComeFromExtrasAndRulesAndNoneLeavesTheBake) {
  // Three lights: "lamp" (extras on the KHR light: indirect), "sun" (the node's flat extras:
  // none, over the light's all) and an unnamed point light on a node named "desk".
  auto build = [] {
    GltfBuilder b;
    b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    b.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
        {{"type", "point"}, {"intensity", 1.0}, {"name", "lamp"}, {"extras", {{"probebake", {{"bake", "indirect"}}}}}},
        {{"type", "directional"}, {"intensity", 2.0}, {"name", "sun"}, {"extras", {{"probebake_bake", "all"}}}},
        {{"type", "point"}, {"intensity", 3.0}}};
    b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}, {"translation", {0, 1, 0}}});
    b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}, {"extras", {{"probebake_bake", "none"}}}});
    b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}, {"name", "desk"}});
    return b;
  };
  auto modes = [](const Imported& r) {
    std::vector<std::string> out;
    for (LightBake m : r.scene.light_bake) out.push_back(nameOf(kLightBakeNames, m));
    return out;
  };
  GltfBuilder b = build();
  Imported r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(modes(r), (std::vector<std::string>{"indirect", "none", "all"}));
  ASSERT_EQ(r.scene.lights.size(), 2u);  // the sun is not baked at all
  EXPECT_EQ(r.scene.lights[0].name, "lamp");
  EXPECT_EQ(r.scene.lights[0].bake, LightBake::kIndirect);
  EXPECT_EQ(r.scene.lights[1].name, "desk");  // the node's name when the light has none
  EXPECT_EQ(r.scene.counts.lights_indirect, 1u);
  EXPECT_EQ(r.scene.counts.lights_none, 1u);
  // Rules, in order, over the extras: by name, by KHR light index, and every light.
  ImportOptions o;
  o.light_bake = {{"*", LightBake::kIndirect}, {"sun", LightBake::kAll}, {"2", LightBake::kNone}};
  b = build();
  r = load(b, o);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(modes(r), (std::vector<std::string>{"indirect", "all", "none"}));
  // A file's record wins over everything.
  o.light_bake_record = {LightBake::kAll, LightBake::kAll, LightBake::kIndirect};
  b = build();
  EXPECT_EQ(modes(load(b, o)), (std::vector<std::string>{"all", "all", "indirect"}));
  // A rule naming no light, and a mode that is not one, are refused by name.
  o = {};
  o.light_bake = {{"window", LightBake::kNone}};
  b = build();
  r = load(b, o);
  EXPECT_EQ(r.status.code(), ErrorCode::kUsage);
  EXPECT_NE(r.status.message().find("window"), std::string::npos) << r.status.message();
  EXPECT_NE(r.status.message().find("lamp, sun, desk"), std::string::npos) << r.status.message();
  b = build();
  b.doc["extensions"]["KHR_lights_punctual"]["lights"][0]["extras"]["probebake"]["bake"] = "baked";
  r = load(b);
  EXPECT_EQ(r.status.code(), ErrorCode::kBadInput);
  EXPECT_NE(r.status.message().find("/extensions/KHR_lights_punctual/lights/0/extras/probebake/bake"),
            std::string::npos) << r.status.message();
  std::pair<std::string, LightBake> rule;
  EXPECT_TRUE(parseLightBakeRule("a=b=indirect", &rule));
  EXPECT_EQ(rule.first, "a=b");
  EXPECT_FALSE(parseLightBakeRule("lamp", &rule));
  EXPECT_FALSE(parseLightBakeRule("=all", &rule));
  EXPECT_FALSE(parseLightBakeRule("lamp=direct", &rule));
}

TEST(GltfFeatures, MarkersAndVolumesComeFromNodeExtrasInBothForms) {
  GltfBuilder b;
  b.node({{"mesh", b.mesh(trianglePrimitive(b))}});
  const int marker = b.node({{"translation", {0, 2, 0}}, {"extras", {{"probebake", {{"probe", true}}}}}}, false);
  b.node({{"translation", {10, 0, 0}}, {"children", {marker}}});
  b.node({{"translation", {0, 0, 5}}, {"extras", {{"probebake_probe", 1}}}});
  // A volume scaled to 2 x 1 x 1 half-extents: a 4 x 2 x 2 box at spacing 1 -> 4 x 2 x 2 probes.
  b.node({{"scale", {2, 1, 1}}, {"translation", {0, 5, 0}},
          {"extras", {{"probebake", {{"volume", true}, {"spacing", 1.0}}}}}});
  const auto r = load(b);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  ASSERT_EQ(r.scene.markers.size(), 2u);
  EXPECT_EQ(r.scene.markers[0], glm::vec3(10, 2, 0));
  EXPECT_EQ(r.scene.markers[1], glm::vec3(0, 0, 5));
  ASSERT_EQ(r.scene.volumes.size(), 1u);
  EXPECT_EQ(r.scene.volumes[0].spacing, 1.0f);
  std::unique_ptr<RayTracer> tracer;
  ASSERT_TRUE(RayTracer::build(r.scene, &tracer).isOk());
  PlacementSettings ps;  // auto: the authored volumes and markers
  Placement placed;
  ASSERT_TRUE(placeProbes(r.scene, *tracer, ps, {}, &placed).isOk());
  EXPECT_EQ(placed.mode, PlacementMode::kVolumes);
  EXPECT_EQ(keptProbes(placed).positions.size(), 2u + 4u * 2u * 2u);
  ps.mode = PlacementMode::kMarkers;
  ASSERT_TRUE(placeProbes(r.scene, *tracer, ps, {}, &placed).isOk());
  EXPECT_EQ(keptProbes(placed).positions.size(), 2u);
  // A bad marker value names its place.
  GltfBuilder bad;
  bad.node({{"extras", {{"probebake", {{"probe", "yes"}}}}}});
  const auto rb = load(bad);
  EXPECT_EQ(rb.status.code(), ErrorCode::kBadInput);
  EXPECT_NE(rb.status.message().find("/nodes/0/extras/probebake/probe"), std::string::npos);
}

TEST(GltfFeatures, SceneOptionPicksTheNthScene) {
  GltfBuilder b;
  const int mesh = b.mesh(trianglePrimitive(b));
  b.node({{"mesh", mesh}});
  const int second = b.node({{"mesh", mesh}, {"translation", {0, 0, 7}}}, false);
  b.doc["scenes"].push_back({{"nodes", {second}}});
  ImportOptions o;
  o.scene_index = 1;
  const auto r = load(b, o);
  ASSERT_TRUE(r.status.isOk()) << r.status.message();
  EXPECT_EQ(r.scene.vertices[0].z, 7.0f);
  o.scene_index = 2;
  EXPECT_EQ(load(b, o).status.code(), ErrorCode::kUsage);
}

}  // namespace
}  // namespace probebake
