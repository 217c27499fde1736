// SPDX-License-Identifier: AGPL-3.0-or-later
// The whole pipeline on bundled scenes: outputs, determinism, atomicity.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <glm/glm.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>

#include "bake/dering.h"
#include "core/atomic_file.h"
#include "output/debug_images.h"
#include "output/engine_export.h"
#include "output/godot_bsp.h"
#include "output/provenance.h"
#include "probebake/interpolation.h"
#include "probebake/engine_sh.h"
#include "pipeline/pipeline.h"
#include "test_util.h"

namespace probebake {
namespace {

using testing::TempDir;

PipelineSettings cornell(const std::string& out) {
  PipelineSettings s;
  s.scene_path = testing::sourcePath("scenes/cornell_box.gltf");
  s.output_path = out;
  s.placement.grid.spacing = 0.15f;
  s.placement.adaptive_levels = 0;  // a uniform grid, 5 x 5 x 5
  s.placement.feature_levels = 0;
  s.bake.samples = 64;
  s.bake.target_error = 0;  // fixed paths: no target rounds either (endToEndTarget)
  return s;
}

std::vector<uint8_t> bytesOf(const std::string& path) {
  std::vector<uint8_t> b;
  EXPECT_TRUE(readFile(path, &b).isOk()) << path;
  return b;
}

TEST(Pipeline, ProbeFileAndDebugImagesAreByteIdenticalForOneAndTwoThreads) {
  TempDir dir;
  std::vector<uint8_t> probes[2], atlas[2], slice[2], view[2], placement[2];
  for (int threads : {1, 2}) {
    PipelineSettings s = cornell(dir.file("p" + std::to_string(threads) + ".bin"));
    s.threads = threads;
    s.fit = FitMode::kOn;  // its estimates, weights and solve too
    s.debug_dir = dir.file("debug" + std::to_string(threads));
    Reporter quiet(Reporter::Mode::kQuiet);
    PipelineResult r;
    const Status st = runPipeline(s, quiet, &r);
    ASSERT_TRUE(st.isOk()) << st.message();
    EXPECT_EQ(r.written.size(), 7u);  // probes.bin, atlas, view, 3 slices, placement.json
    probes[threads - 1] = bytesOf(s.output_path);
    atlas[threads - 1] = bytesOf(s.debug_dir + "/sphere_atlas.exr");
    slice[threads - 1] = bytesOf(s.debug_dir + "/slice_y.exr");
    view[threads - 1] = bytesOf(s.debug_dir + "/view.exr");
    placement[threads - 1] = bytesOf(s.debug_dir + "/placement.json");
  }
  EXPECT_FALSE(probes[0].empty());
  EXPECT_EQ(probes[0], probes[1]);
  EXPECT_EQ(atlas[0], atlas[1]);
  EXPECT_EQ(slice[0], slice[1]);
  EXPECT_EQ(view[0], view[1]);
  EXPECT_FALSE(placement[0].empty());
  EXPECT_EQ(placement[0], placement[1]);
}

// Bakes `a` then `b` (quietly); r holds b's result.
void bakeBoth(const PipelineSettings& a, const PipelineSettings& b, PipelineResult* r) {
  Reporter quiet(Reporter::Mode::kQuiet);
  ASSERT_TRUE(runPipeline(a, quiet, r).isOk());
  ASSERT_TRUE(runPipeline(b, quiet, r).isOk());
}

TEST(Pipeline, FitWithNoEstimatesIsTheFileAsBakedByteForByte) {
  TempDir dir;
  PipelineSettings off = cornell(dir.file("off.bin")), none = cornell(dir.file("none.bin"));
  off.fit = FitMode::kOff;
  none.fit = FitMode::kOn;
  none.fit_settings.points_per_probe = 0;
  PipelineResult r;
  ASSERT_NO_FATAL_FAILURE(bakeBoth(off, none, &r));
  EXPECT_FALSE(r.fitted);
  EXPECT_EQ(bytesOf(off.output_path), bytesOf(none.output_path));
}

TEST(Pipeline, FitAutoKeepsTheFitOnlyWhereTheTargetRoundMeasuresItBetter) {
  // Under auto the file is either the unfitted one, byte for byte, or a fitted one the target
  // round measured lower in RMS and in p95 at its own points.
  TempDir dir;
  auto targeted = [&](const std::string& name, FitMode fit) {
    PipelineSettings s = cornell(dir.file(name));
    s.bake.target_error = 0.2f;  // a noise target, so the end-to-end target may run
    s.bake.min_samples = 32;
    s.bake.max_samples = 256;
    s.end_to_end_target = 0.9;  // met at once: one round that only measures
    s.end_to_end_rounds = 1;
    s.denoise = DenoiseMode::kOff;
    s.fit = fit;
    return s;
  };
  const PipelineSettings off = targeted("off.bin", FitMode::kOff), automatic = targeted("auto.bin", FitMode::kAuto);
  PipelineResult r;
  ASSERT_NO_FATAL_FAILURE(bakeBoth(off, automatic, &r));
  ASSERT_EQ(r.target_rounds.size(), 1u);
  ASSERT_GE(r.fit.rms_before, 0.0);  // the round measured both
  ASSERT_GE(r.fit.rms_after, 0.0);
  if (r.fitted) {
    EXPECT_LT(r.fit.rms_after, r.fit.rms_before);
    EXPECT_LT(r.fit.p95_after, r.fit.p95_before);
    EXPECT_NE(bytesOf(off.output_path), bytesOf(automatic.output_path));
  } else {
    EXPECT_EQ(bytesOf(off.output_path), bytesOf(automatic.output_path));
  }
}

TEST(Pipeline, FitNeverMakesIrradianceNegativeWhereItWasNot) {
  TempDir dir;
  PipelineSettings off = cornell(dir.file("off.bin")), on = cornell(dir.file("on.bin"));
  off.fit = FitMode::kOff;
  on.fit = FitMode::kOn;
  on.fit_settings.samples = 16;  // noisy estimates: the likeliest to ring
  on.fit_settings.points_per_probe = 8;
  PipelineResult r;
  ASSERT_NO_FATAL_FAILURE(bakeBoth(off, on, &r));
  ASSERT_TRUE(r.fitted);
  const std::vector<uint8_t> a = bytesOf(off.output_path), b = bytesOf(on.output_path);
  const DecodeResult da = decodeProbeFile(a.data(), a.size()), db = decodeProbeFile(b.data(), b.size());
  ASSERT_TRUE(da.ok && db.ok);
  ASSERT_EQ(da.file.radiance_sh.size(), db.file.radiance_sh.size());
  size_t moved = 0;
  for (size_t i = 0; i < da.file.radiance_sh.size(); ++i) {
    moved += da.file.radiance_sh[i] != db.file.radiance_sh[i];
    for (int c = 0; c < 3; ++c)
      if (minimumIrradiance(da.file.radiance_sh[i], c) >= 0)
        EXPECT_GE(minimumIrradiance(db.file.radiance_sh[i], c), 0.0) << "probe " << i << " channel " << c;
    // At 2,562 directions: none negative that was not.
    for (int d = 0; d < 2562; ++d) {
      const float z = 1.0f - 2.0f * (float(d) + 0.5f) / 2562.0f, r = std::sqrt(1.0f - z * z);
      const float phi = 2.39996323f * float(d);
      const auto ea = irradianceFromRadianceSh(da.file.radiance_sh[i], r * std::cos(phi), r * std::sin(phi), z);
      const auto eb = irradianceFromRadianceSh(db.file.radiance_sh[i], r * std::cos(phi), r * std::sin(phi), z);
      for (int c = 0; c < 3; ++c)
        if (ea[size_t(c)] >= 0) EXPECT_GE(eb[size_t(c)], 0.0f) << "probe " << i << " direction " << d;
    }
  }
  EXPECT_GT(moved, da.file.radiance_sh.size() / 2);
}

TEST(Pipeline, WrittenFileDecodesWithTheGridAndCells) {
  TempDir dir;
  PipelineSettings s = cornell(dir.file("p.bin"));
  Reporter quiet(Reporter::Mode::kQuiet);
  PipelineResult r;
  ASSERT_TRUE(runPipeline(s, quiet, &r).isOk());
  const auto bytes = bytesOf(s.output_path);
  const DecodeResult d = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(d.ok) << d.error;
  // ceil(0.55 / 0.15) + 1 = 5 nodes per axis, spanning the bounds; candidates inside the
  // blocks are relocated or dropped.
  EXPECT_EQ(r.candidates, 5u * 5u * 5u);
  EXPECT_EQ(d.file.positions.size() + r.dropped.size(), 5u * 5u * 5u);
  // With --wall-probes, probes on both faces of the blocks (thinner than the spacing) too.
  s.placement.wall_probes = true;
  PipelineResult walls;
  ASSERT_TRUE(runPipeline(s, quiet, &walls).isOk());
  EXPECT_GT(walls.candidates, 5u * 5u * 5u);
  EXPECT_LT(walls.candidates, 2u * 5u * 5u * 5u);
  EXPECT_EQ(d.file.cells.dimension, 3u);
  EXPECT_GT(d.file.cells.vertices.size(), 0u);
  EXPECT_NE(d.file.metadata.find("samples=64"), std::string::npos);
  EXPECT_NE(d.file.metadata.find("scene=cornell_box.gltf"), std::string::npos);
  // No absolute paths in the artifact.
  EXPECT_EQ(d.file.metadata.find(PROBEBAKE_SOURCE_DIR), std::string::npos);
  for (const auto& st : d.file.stats) EXPECT_EQ(st.samples, 64u);
}

TEST(Pipeline, FailedRunLeavesTheEarlierOutputUntouched) {
  TempDir dir;
  const std::string out = dir.write("probes.bin", "earlier output");
  PipelineSettings s = cornell(out);
  s.positions_path = dir.write("coincident.json", "[[0,0.1,0],[0.1,0.1,0],[0,0.1,0.1],[0,0.1,0]]");
  Reporter quiet(Reporter::Mode::kQuiet);
  PipelineResult r;
  const Status st = runPipeline(s, quiet, &r);
  EXPECT_EQ(st.code(), ErrorCode::kBadInput);
  std::ifstream in(out);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "earlier output");
  // And no temporary left behind.
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file(""))) files += e.is_regular_file();
  EXPECT_EQ(files, 2u);
}

// The Cornell box baked at five given positions (the whole grid when `at_five` is false).
ProbeFile bakeCornell(bool at_five) {
  TempDir dir;
  PipelineSettings s = cornell(dir.file("p.bin"));
  if (at_five)
    s.positions_path = dir.write("pos.json", "[[0,0.3,0],[0.1,0.2,0.05],[-0.1,0.4,-0.1],[0.05,0.1,0.2],[0,0.45,0.1]]");
  Reporter quiet(Reporter::Mode::kQuiet);
  PipelineResult r;
  BakeOutputs out;
  EXPECT_TRUE(bakeToProbeFile(s, quiet, &out, &r).isOk());
  return std::move(out.file);
}

TEST(Pipeline, PositionsFileIsBakedExactlyThere) {
  const ProbeFile f = bakeCornell(true);
  ASSERT_EQ(f.positions.size(), 5u);
  EXPECT_EQ(f.positions[1][0], 0.1f);
  EXPECT_EQ(f.positions[1][1], 0.2f);
  EXPECT_EQ(f.positions[1][2], 0.05f);
}

// `probebake export --to unity` of a real bake: the coefficients, evaluated as Unity's shader
// does at the mirrored normal, give the file's L2 irradiance over pi; positions are mirrored.
TEST(Export, UnityCoefficientsOfABakeEvaluateToItsIrradianceOverPi) {
  const ProbeFile f = bakeCornell(true);
  ASSERT_EQ(f.positions.size(), 5u);
  const auto j = nlohmann::json::parse(exportProbeFile(f, ExportTarget::kUnity));
  EXPECT_EQ(j["schema"], "probebake.unity/1");
  ASSERT_EQ(j["count"], f.positions.size());
  ASSERT_EQ(j["positions"].size(), 3 * f.positions.size());
  ASSERT_EQ(j["coefficients"].size(), 27 * f.positions.size());
  for (size_t i = 0; i < f.positions.size(); ++i) {
    EXPECT_EQ(j["positions"][3 * i].get<float>(), -f.positions[i][0]);
    EXPECT_EQ(j["positions"][3 * i + 1].get<float>(), f.positions[i][1]);
    std::array<float, 27> u{};
    for (size_t k = 0; k < 27; ++k) u[k] = j["coefficients"][27 * i + k].get<float>();
    float peak = 0;
    for (const auto& n : kAxisNormals)
      for (float e : irradianceFromRadianceSh(f.radiance_sh[i], n[0], n[1], n[2]))
        peak = std::max(peak, e);
    for (const auto& n : kAxisNormals) {
      const auto e = irradianceFromRadianceSh(f.radiance_sh[i], n[0], n[1], n[2]);
      const auto s9 = unityShadeSh9(u, -n[0], n[1], n[2]);
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(s9[size_t(c)], e[size_t(c)] / 3.14159265f, 1e-5f * peak) << "probe " << i;
    }
  }
}

// Godot finds a point's tetrahedron only through the BSP: descending it as Godot does must
// reach a tetrahedron that holds the point, for points all over the inside of the hull.
TEST(Export, GodotBspLeadsEveryInsidePointToItsTetrahedron) {
  const ProbeFile f = bakeCornell(false);
  ASSERT_EQ(f.cells.dimension, 3u);
  const auto bsp = buildGodotBsp(f.positions, f.cells.vertices);
  ASSERT_FALSE(bsp.empty());
  for (size_t i = 0; i < bsp.size(); ++i)  // Godot's debug build checks children follow parents
    for (int32_t c : {bsp[i].over, bsp[i].under}) EXPECT_TRUE(c < 0 || size_t(c) > i);
  ProbeInterpolator interp(f);
  interp.setVisibility(false);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  std::array<float, 3> lo = f.positions[0], hi = f.positions[0];
  for (const auto& p : f.positions)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  int inside = 0, wrong = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::array<float, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
    const CellWeights w = interp.locate(p);
    if (!w.inside) continue;
    ++inside;
    const int32_t t = godotBspLocate(bsp, p);
    ASSERT_GE(t, 0);
    // The tetrahedron Godot reaches holds p (up to float rounding on a shared face).
    const auto& c = f.cells.vertices[size_t(t)];
    auto at = [&](int j) { const auto& q = f.positions[c[size_t(j)]]; return glm::dvec3(q[0], q[1], q[2]); };
    const glm::dvec3 a = at(0), e1 = at(1) - a, e2 = at(2) - a, e3 = at(3) - a, d = glm::dvec3(p[0], p[1], p[2]) - a;
    const double vol = glm::dot(e1, glm::cross(e2, e3));
    const double b1 = glm::dot(d, glm::cross(e2, e3)) / vol, b2 = glm::dot(e1, glm::cross(d, e3)) / vol,
                 b3 = glm::dot(e1, glm::cross(e2, d)) / vol;
    wrong += std::min({1 - b1 - b2 - b3, b1, b2, b3}) < -1e-4;
  }
  EXPECT_GT(inside, 1000);
  EXPECT_EQ(wrong, 0) << "of " << inside << " points inside the hull";
}

TEST(Export, GodotsCaptureReadsOurWeightsInsideClampsOutsideAndNothingPastItsBounds) {
  // What evaluate --reader godot scores: inside the hull Godot's capture has probebake's own
  // barycentric weights (same probes, weights within float rounding, summing to 1); outside it
  // each is clamped to [0, 1] and not renormalized; past `bounds` it reads nothing.
  const ProbeFile f = bakeCornell(false);
  const auto bsp = buildGodotBsp(f.positions, f.cells.vertices);
  const GodotBounds bounds = godotBounds(f.positions, f.metadata);
  ProbeInterpolator interp(f);
  interp.setVisibility(false);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.05f, 1.05f);
  int inside = 0, outside = 0, off_one = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<float, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = bounds.lo[k] + u(rng) * (bounds.hi[k] - bounds.lo[k]);
    std::array<uint32_t, 4> probes;
    std::array<float, 4> w;
    const bool read = godotCapture(bsp, bounds, f.positions, f.cells.vertices, p, &probes, &w);
    if (!bounds.contains(p)) {
      EXPECT_FALSE(read);
      continue;
    }
    const CellWeights ours = interp.locate(p);
    if (!read) continue;  // an empty leaf: Godot reads nothing there either
    for (float x : w) EXPECT_TRUE(x >= 0.0f && x <= 1.0f);
    const float sum = w[0] + w[1] + w[2] + w[3];
    if (ours.inside) {
      ++inside;
      EXPECT_NEAR(sum, 1.0f, 1e-4f);
      float matched = 0;
      for (uint32_t j = 0; j < ours.count; ++j)
        for (int k = 0; k < 4; ++k)
          if (probes[size_t(k)] == ours.probes[j] && std::abs(w[size_t(k)] - ours.weights[j]) < 1e-4f)
            matched += ours.weights[j];
      EXPECT_NEAR(matched, 1.0f, 1e-3f);
    } else {
      ++outside;
      off_one += std::abs(sum - 1.0f) > 1e-3f;
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 50);
  EXPECT_GT(off_one, 0) << "outside the hull Godot's clamped weights do not sum to 1";
  std::array<uint32_t, 4> probes;
  std::array<float, 4> w;
  EXPECT_FALSE(godotCapture(bsp, bounds, f.positions, f.cells.vertices, {bounds.hi[0] + 0.01f, 0.2f, 0.0f}, &probes, &w));
}

TEST(Export, GodotResourceHoldsProbeDataGodotAccepts) {
  const ProbeFile f = bakeCornell(true);
  const std::string tres = exportProbeFile(f, ExportTarget::kGodot);
  EXPECT_EQ(tres.rfind("[gd_resource type=\"LightmapGIData\" format=3]", 0), 0u);
  // Godot's _set_probe_data refuses a dictionary without any of these keys.
  for (const char* key : {"\"bounds\"", "\"points\"", "\"tetrahedra\"", "\"bsp\"", "\"sh\"",
                          "\"interior\"", "\"baked_exposure\""})
    EXPECT_NE(tres.find(key), std::string::npos) << key;
  // Array sizes Godot checks: 9 Colors a point (4 numbers each), 4 ints a tetrahedron, 6 a node.
  auto count = [&](const std::string& key) {
    const size_t open = tres.find("(", tres.find(key)), close = tres.find(")", open);
    const std::string body = tres.substr(open + 1, close - open - 1);
    return body.empty() ? size_t(0) : size_t(std::count(body.begin(), body.end(), ',')) + 1;
  };
  EXPECT_EQ(count("\"points\""), 3 * f.positions.size());
  EXPECT_EQ(count("\"sh\""), 36 * f.positions.size());
  EXPECT_EQ(count("\"tetrahedra\""), 4 * f.cells.vertices.size());
  EXPECT_EQ(count("\"bsp\"") % 6, 0u);
}

// Godot gives no probe light to an object whose centre is outside `bounds`. Five probes in
// the middle of the bundled Cornell box (the box [-0.275, 0.275] x [0, 0.55] x [-0.275, 0.275])
// must still give bounds over the whole room, as the file's META space says.
TEST(Export, GodotBoundsCoverTheScenesSpaceNotOnlyTheProbes) {
  const ProbeFile f = bakeCornell(true);
  EXPECT_EQ(metadataValue(f.metadata, "space"), "-0.275000006,0,-0.275000006,0.275000006,0.550000012,0.275000006");
  const std::string tres = exportProbeFile(f, ExportTarget::kGodot);
  const size_t at = tres.find("\"bounds\": AABB(");
  ASSERT_NE(at, std::string::npos);
  std::istringstream in(tres.substr(tres.find('(', at) + 1));
  std::array<float, 6> b{};
  for (size_t k = 0; k < 6; ++k) {
    in >> b[k];
    in.ignore(2);  // ", "
  }
  const float lo[3] = {-0.275f, 0.0f, -0.275f}, hi[3] = {0.275f, 0.55f, 0.275f};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_LE(b[k], lo[k]) << k;
    EXPECT_GE(b[k] + b[k + 3], hi[k] - 1e-6f) << k;  // AABB(position, size)
  }
  // A file without META space (older writers) keeps the probes' own box.
  ProbeFile old = f;
  old.metadata.clear();
  const std::string tres_old = exportProbeFile(old, ExportTarget::kGodot);
  EXPECT_NE(tres_old.find("\"bounds\": AABB(-0.100000001, 0.100000001, -0.100000001,"), std::string::npos)
      << tres_old.substr(tres_old.find("\"bounds\""), 80);
}

TEST(Export, JsonHoldsTheFilesOwnValues) {
  const ProbeFile f = bakeCornell(false);
  ASSERT_GT(f.positions.size(), 5u);
  const auto j = nlohmann::json::parse(exportProbeFile(f, ExportTarget::kJson));
  EXPECT_EQ(j["schema"], "probebake.export/1");
  ASSERT_EQ(j["probes"].size(), f.positions.size());
  ASSERT_EQ(j["cells"]["vertices"].size(), f.cells.vertices.size());
  for (size_t i = 0; i < f.positions.size(); ++i)
    for (size_t k = 0; k < 9; ++k)
      for (size_t c = 0; c < 3; ++c)
        ASSERT_EQ(j["probes"][i]["sh"][k][c].get<float>(), f.radiance_sh[i][k * 3 + c]);
  EXPECT_EQ(j["cells"]["vertices"][0][3].get<uint32_t>(), f.cells.vertices[0][3]);
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

TEST(DebugImages, AtlasPixelsLeadToTheirProbeAndItsValidity) {
  ProbeFile f;
  f.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  f.radiance_sh.assign(3, ShRgb{});
  for (auto& sh : f.radiance_sh) sh[0] = sh[1] = sh[2] = 1.0f;
  f.stats.resize(3);
  f.stats[1].flags = kProbeValid | kProbeRelocated;
  const Image atlas = sphereAtlas(f, 16, {});
  ASSERT_EQ(atlas.channels.size(), 5u);
  EXPECT_EQ(atlas.channels[3], "probe_id");
  EXPECT_EQ(atlas.channels[4], "validity");
  auto at = [&](int x, int y, int c) {
    return atlas.pixels[(size_t(y) * size_t(atlas.width) + size_t(x)) * 5 + size_t(c)];
  };
  // 3 probes: 2 columns; cell centres at (8, 8), (24, 8), (8, 24); (24, 24) is empty.
  EXPECT_EQ(at(8, 8, 3), 0.0f);
  EXPECT_EQ(at(8, 8, 4), 1.0f);
  EXPECT_EQ(at(24, 8, 3), 1.0f);
  EXPECT_EQ(at(24, 8, 4), 2.0f);  // relocated
  EXPECT_EQ(at(8, 24, 3), 2.0f);
  EXPECT_EQ(at(24, 24, 3), -1.0f);
  EXPECT_EQ(at(0, 0, 3), -1.0f);  // between spheres
  EXPECT_GT(at(8, 8, 0), 0.0f);
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

// Shards edited on purpose with valid checksums: a whole-set merge refuses a shard whose depth
// maps are of another size (resolution 0 crashed it), and a checkpointed bake takes up a slice
// only as it would make it (a shifted probe range gave another file with exit 0).
TEST(Shards, CraftedSlicesAreRefusedOrBakedAgain) {
  TempDir dir;
  PipelineSettings s = cornell(dir.file("merged.bin"));
  s.denoise = DenoiseMode::kOn;  // a merge of the whole set
  Reporter quiet(Reporter::Mode::kQuiet);
  PipelineResult r;
  BakePlan plan;
  ASSERT_TRUE(planBake(s, quiet, &plan, &r).isOk());
  const std::string plan_path = dir.file("plan.pbp");
  ASSERT_TRUE(writePlanFile(plan_path, plan).isOk());
  BakedSlice slice;
  ASSERT_TRUE(bakeShard(s, plan, 0, 1, quiet, &slice).isOk());
  slice.visibility_resolution = 0;
  slice.moments.clear();
  ASSERT_TRUE(writeShardFile(dir.file("s.0"), slice).isOk());
  const Status merged = mergeShards(s, plan_path, plan, {dir.file("s.0")}, quiet, &r);
  EXPECT_EQ(merged.code(), ErrorCode::kBadInput);
  EXPECT_NE(merged.message().find("s.0: its depth maps are not of"), std::string::npos) << merged.message();

  PipelineSettings fresh = cornell(dir.file("fresh.bin")), resumed = cornell(dir.file("resumed.bin"));
  resumed.checkpoint_dir = dir.file("ck");
  ASSERT_TRUE(runPipeline(fresh, quiet, &r).isOk());
  ASSERT_TRUE(runPipeline(resumed, quiet, &r).isOk());
  const std::string first = dir.file("ck/shard.0.bin");
  BakedSlice taken;
  ASSERT_TRUE(readShard(first, &taken).isOk());
  ASSERT_GT(taken.end, taken.begin + 1);
  taken.end -= 1;  // one probe short: still a valid shard file
  taken.baked.pop_back();
  const size_t per = size_t(taken.visibility_resolution) * taken.visibility_resolution * 2;
  taken.moments.resize(taken.moments.size() - per);
  ASSERT_TRUE(writeShardFile(first, taken).isOk());
  ASSERT_TRUE(runPipeline(resumed, quiet, &r).isOk());
  EXPECT_EQ(bytesOf(fresh.output_path), bytesOf(resumed.output_path));
}

}  // namespace
}  // namespace probebake
