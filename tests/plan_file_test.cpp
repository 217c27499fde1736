// SPDX-License-Identifier: AGPL-3.0-or-later
// Plan and shard files (lib/pipeline/plan_file.h): what is written reads back the same, and
// every truncation and every flipped byte is refused with an error naming the file, never a
// crash or a silently different plan.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "pipeline/plan_file.h"
#include "pipeline/shard_plan.h"

namespace probebake {
namespace {

BakePlan smallPlan() {
  BakePlan p;
  p.settings_id = 11;
  p.cwd = "/somewhere";
  p.args = {"scene.gltf", "--seed", "3"};
  p.placed.mode = PlacementMode::kGrid;
  p.placed.spacing = 0.5f;
  for (int i = 0; i < 5; ++i) {
    PlacedProbe q;
    q.candidate = q.position = glm::vec3(float(i), 0.5f * float(i), 1.0f);
    q.status = i == 2 ? ProbeStatus::kInside : ProbeStatus::kValid;
    q.origin = uint32_t(i);
    p.placed.probes.push_back(q);
  }
  p.cells.vertices = {{0, 1, 2, 3}};  // the 4 kept probes
  p.cells.neighbours = {{-1, -1, -1, -1}};
  p.cell_report.dimension = 3;
  p.memory_estimate = 1234;
  sealPlan(&p);
  return p;
}

BakedSlice smallSlice(const BakePlan& plan) {
  BakedSlice s;
  s.plan_id = plan.plan_id;
  s.settings_id = plan.settings_id;
  s.index = 1;
  s.count = 2;
  s.begin = 2;
  s.end = 4;
  s.cache_mode = RadianceCacheMode::kBounce;
  s.cache.cells = 7;
  s.rays = 99;
  for (int i = 0; i < 2; ++i) {
    ProbeBake b;
    b.radiance_sh[3] = float(i + 1);
    b.stats.samples = 64;
    b.irradiance = {glm::vec3(1.0f, 2.0f, 3.0f)};
    b.irradiance_stderr = {glm::vec3(0.1f)};
    b.high[5] = 0.25f;
    s.baked.push_back(b);
  }
  s.visibility_resolution = 2;
  s.moments.assign(2 * 2 * 2 * 2, 0.75f);
  return s;
}

TEST(PlanFile, RoundTrips) {
  const BakePlan p = smallPlan();
  BakePlan back;
  ASSERT_TRUE(decodePlan("p.pbp", encodePlan(p), &back).isOk());
  EXPECT_EQ(back.plan_id, p.plan_id);
  EXPECT_EQ(back.args, p.args);
  EXPECT_EQ(back.probes(), 4u);
  EXPECT_EQ(back.placed.probes[3].position, p.placed.probes[3].position);
  EXPECT_EQ(back.cells.vertices, p.cells.vertices);
  EXPECT_EQ(back.memory_estimate, 1234u);
  const BakedSlice s = smallSlice(p);
  BakedSlice sb;
  ASSERT_TRUE(decodeShard("s.bin", encodeShard(s), &sb).isOk());
  EXPECT_EQ(sb.baked[1].radiance_sh, s.baked[1].radiance_sh);
  EXPECT_EQ(sb.baked[0].irradiance, s.baked[0].irradiance);
  EXPECT_EQ(sb.baked[1].high, s.baked[1].high);
  EXPECT_EQ(sb.moments, s.moments);
  EXPECT_EQ(sb.cache_mode, RadianceCacheMode::kBounce);
  // The same slice encodes to the same bytes (no times or addresses in the file).
  EXPECT_EQ(encodeShard(s), encodeShard(sb));
}

// A streamed merge reads a shard's maps a second time, from the offset decoding found.
TEST(PlanFile, ShardMapsAreReadAgainFromTheirOffset) {
  const BakePlan p = smallPlan();
  BakedSlice s = smallSlice(p);
  for (size_t i = 0; i < s.moments.size(); ++i) s.moments[i] = 0.5f + float(i);
  const std::vector<uint8_t> bytes = encodeShard(s);
  const std::string path = testing::TempDir() + "maps_again.bin";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
    std::fclose(f);
  }
  BakedSlice back;
  uint64_t at = 0;
  ASSERT_TRUE(readShard(path, &back, &at).isOk());
  std::vector<float> maps;
  ASSERT_TRUE(readShardMaps(path, at, s.moments.size(), &maps).isOk());
  EXPECT_EQ(maps, s.moments);
  // Past the end (the maps are followed only by the 4-byte checksum): refused.
  EXPECT_EQ(readShardMaps(path, at, s.moments.size() + 2, &maps).code(), ErrorCode::kIo);
  std::remove(path.c_str());
}

TEST(PlanFile, PlanIdCoversTheProbesAndSettings) {
  BakePlan a = smallPlan(), b = smallPlan(), c = smallPlan();
  b.placed.probes[1].position.x += 1e-3f;
  sealPlan(&b);
  c.settings_id = 12;
  sealPlan(&c);
  EXPECT_NE(a.plan_id, b.plan_id);
  EXPECT_NE(a.plan_id, c.plan_id);
}

TEST(PlanFile, EveryTruncationAndFlippedByteIsRefused) {
  const BakePlan p = smallPlan();
  for (const auto& bytes : {encodePlan(p), encodeShard(smallSlice(p))}) {
    const bool is_plan = bytes[2] == 'P';
    for (size_t n = 0; n < bytes.size(); ++n) {
      const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
      BakePlan plan;
      BakedSlice shard;
      const Status s = is_plan ? decodePlan("f", cut, &plan) : decodeShard("f", cut, &shard);
      ASSERT_FALSE(s.isOk()) << n;
      EXPECT_EQ(s.message().rfind("f: ", 0), 0u) << s.message();
    }
    for (size_t i = 0; i < bytes.size(); ++i) {
      std::vector<uint8_t> flipped = bytes;
      flipped[i] ^= 0x20;
      BakePlan plan;
      BakedSlice shard;
      const Status s = is_plan ? decodePlan("f", flipped, &plan) : decodeShard("f", flipped, &shard);
      ASSERT_FALSE(s.isOk()) << i;
    }
  }
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

// A plan edited on purpose, its ids resealed: the reader refuses it with one message, before
// any merge indexes its cells or a shard traces from its probes.
TEST(PlanFile, ACraftedPlanIsRefusedBeforeUse) {
  auto refused = [](BakePlan p, const char* what) {
    sealPlan(&p);
    BakePlan back;
    const Status s = decodePlan("crafted.pbp", encodePlan(p), &back);
    EXPECT_EQ(s.code(), ErrorCode::kBadInput) << what;
    EXPECT_NE(s.message().find("crafted.pbp: the plan is not one probebake makes"), std::string::npos)
        << what << ": " << s.message();
  };
  const BakePlan good = smallPlan();
  BakePlan p = good;
  p.cells.vertices[0][2] = 4;  // the 4 kept probes are 0..3
  refused(p, "a vertex past the kept probes");
  p = good;
  p.cells.neighbours[0][1] = 7;
  refused(p, "a neighbour past the cells");
  p = good;
  p.cells.neighbours[0][1] = -5;
  refused(p, "a negative neighbour");
  p = good;
  p.placed.probes[1].position.x = 1e30f;
  refused(p, "a probe beyond 1e18");
  p = good;
  p.placed.probes[3].status = ProbeStatus(200);
  refused(p, "an unknown status");
  p = good;
  p.cells.hull.vertices = {{0, 1, 2}};
  p.cells.hull.neighbours = {{-1, -1, -1}};
  p.cells.hull.inner = {3};
  p.cells.hull.normals.assign(4, {0.0f, 0.0f, 1.0f});
  refused(p, "an outer cell on a cell that does not exist");
}

// A shard's own count of shards sizes nothing before it is checked: 2^32 - 1 is refused at
// once as a missing shard, not an allocation of 32 GB.
TEST(PlanFile, AShardCountOfFourBillionIsRefusedWithoutAllocating) {
  const BakePlan p = smallPlan();
  BakedSlice s = smallSlice(p);
  s.index = 0;
  s.count = 0xFFFFFFFFu;
  s.begin = 0;
  s.end = shardBegin(p.probes(), 1, s.count);  // 0: the first of four billion slices is empty
  s.baked.clear();
  s.moments.clear();
  const Status st = checkShards("p.pbp", p, {"s.0"}, {s});
  EXPECT_EQ(st.code(), ErrorCode::kBadInput);
  EXPECT_NE(st.message().find("shard 1 of 4294967295 is missing"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

// A plan, a shard or a probe file padded to 40 GB (a sparse file: no disk) is refused from its
// header, naming the file, before anything of its size is read or allocated.
TEST(PlanFile, AFileOfAnotherSizeThanItsHeaderSaysIsRefusedBeforeItIsRead) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("pb_padded_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const BakePlan p = smallPlan();
  const std::string plan = dir + "/p.pbp", shard = dir + "/s.bin";
  ASSERT_TRUE(writePlanFile(plan, p).isOk());
  ASSERT_TRUE(writeShardFile(shard, smallSlice(p)).isOk());
  const uint64_t plan_size = std::filesystem::file_size(plan);
  constexpr uint64_t kPadded = uint64_t(40) << 30;
  for (const std::string& f : {plan, shard}) std::filesystem::resize_file(f, kPadded);
  BakePlan back;
  Status s = readPlan(plan, &back);
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
  EXPECT_EQ(s.message(), plan + ": the plan file is " + std::to_string(kPadded) + " bytes, but its header says " +
                             std::to_string(plan_size) + ": truncated or appended to");
  BakedSlice slice;
  s = readShard(shard, &slice);
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
  EXPECT_NE(s.message().find(shard + ": the shard file is " + std::to_string(kPadded)), std::string::npos)
      << s.message();
  // Cut short, the same check names it truncated.
  std::filesystem::resize_file(plan, plan_size - 1);
  s = readPlan(plan, &back);
  EXPECT_NE(s.message().find("truncated"), std::string::npos) << s.message();
  std::filesystem::remove_all(dir);
}

// A plan of another format (a build that writes plans differently) says so, not "written by
// probebake 0.1.0, not by this probebake 0.1.0".
TEST(PlanFile, APlanOfAnotherFormatSaysSo) {
  std::vector<uint8_t> bytes = encodePlan(smallPlan());
  bytes[8] ^= 0x40;
  BakePlan back;
  const Status s = decodePlan("old.pbp", bytes, &back);
  EXPECT_EQ(s.code(), ErrorCode::kBadInput);
  EXPECT_NE(s.message().find("old.pbp: written by a build of another plan format"), std::string::npos)
      << s.message();
}

}  // namespace
}  // namespace probebake
