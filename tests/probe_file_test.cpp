// SPDX-License-Identifier: AGPL-3.0-or-later
// probes.bin: round trip, and hostile input (every truncation, every bit flip) is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <sstream>

#include "probebake/crc32c.h"
#include "probebake/interpolation.h"
#include "probebake/probe_file.h"
#include "probebake/punctual.h"
#include "probebake/sh.h"

namespace probebake {
namespace {

ProbeFile smallFile() {
  ProbeFile f;
  const float pos[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (int i = 0; i < 5; ++i) {
    f.positions.push_back({pos[i][0], pos[i][1], pos[i][2]});
    ShRgb sh;
    for (int k = 0; k < kShFloats; ++k) sh[size_t(k)] = float(i * 100 + k) * 0.01f - 0.3f;
    f.radiance_sh.push_back(sh);
    f.stats.push_back({kProbeValid | (i == 2 ? kProbeRelocated : 0u), uint32_t(64 + i),
                       0.01f * float(i), {0.0f, i == 2 ? 0.125f : 0.0f, 0.0f}});
  }
  f.cells.dimension = 3;
  f.cells.vertices = {{0, 1, 2, 3}, {1, 2, 3, 4}};
  f.cells.neighbours = {{1, -1, -1, -1}, {-1, -1, -1, 0}};
  f.metadata = "tool=probebake test\nseed=1\n";
  return f;
}

std::vector<uint8_t> encode(const ProbeFile& f) {
  std::string error;
  auto bytes = encodeProbeFile(f, &error);
  EXPECT_FALSE(bytes.empty()) << error;
  return bytes;
}

// Every prefix of `bytes` is refused.
void expectEveryTruncationRefused(const std::vector<uint8_t>& bytes) {
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(decodeProbeFile(bytes.data(), n).ok) << "truncated to " << n;
}

// `bytes` with `mask` flipped at any one byte is refused.
void expectEveryFlipRefused(const std::vector<uint8_t>& bytes, uint8_t mask) {
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto copy = bytes;
    copy[i] ^= mask;
    EXPECT_FALSE(decodeProbeFile(copy.data(), copy.size()).ok) << "flip at byte " << i;
  }
}

TEST(Crc32c, MatchesPublishedCheckValue) {
  // The standard check value of CRC-32C over "123456789" (RFC 3720 family).
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  // Running checksum equals one-shot.
  EXPECT_EQ(crc32c("6789", 4, crc32c("12345", 5)), 0xE3069283u);
}

TEST(ProbeFile, RoundTripPreservesEveryField) {
  const ProbeFile f = smallFile();
  const auto bytes = encode(f);
  EXPECT_EQ(bytes.size() % 16, 0u);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.positions, f.positions);
  EXPECT_EQ(r.file.radiance_sh, f.radiance_sh);
  ASSERT_EQ(r.file.stats.size(), f.stats.size());
  for (size_t i = 0; i < f.stats.size(); ++i) {
    EXPECT_EQ(r.file.stats[i].flags, f.stats[i].flags);
    EXPECT_EQ(r.file.stats[i].samples, f.stats[i].samples);
    EXPECT_EQ(r.file.stats[i].irradiance_error, f.stats[i].irradiance_error);
    EXPECT_EQ(r.file.stats[i].offset, f.stats[i].offset);
  }
  EXPECT_EQ(r.file.cells.dimension, 3u);
  EXPECT_EQ(r.file.cells.vertices, f.cells.vertices);
  EXPECT_EQ(r.file.cells.neighbours, f.cells.neighbours);
  EXPECT_EQ(r.file.metadata, f.metadata);
  // Encoding is a pure function of the data.
  EXPECT_EQ(encode(r.file), bytes);
}

TEST(ProbeFile, EmptyProbeSetRoundTrips) {
  ProbeFile f;
  f.cells.dimension = 0;
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.file.positions.empty());
}

TEST(ProbeFile, EveryTruncationIsRefused) {
  const auto bytes = encode(smallFile());
  for (size_t n = 0; n < bytes.size(); ++n) {
    const DecodeResult r = decodeProbeFile(bytes.data(), n);
    EXPECT_FALSE(r.ok) << "truncated to " << n << " bytes was accepted";
    EXPECT_FALSE(r.error.empty());
  }
}

TEST(ProbeFile, EveryBitFlipIsRefused) {
  const auto bytes = encode(smallFile());
  for (size_t i = 0; i < bytes.size(); ++i)
    for (int b = 0; b < 8; ++b) {
      auto copy = bytes;
      copy[i] ^= uint8_t(1u << b);
      const DecodeResult r = decodeProbeFile(copy.data(), copy.size());
      EXPECT_FALSE(r.ok) << "flip of bit " << b << " at byte " << i << " was accepted";
    }
}

TEST(ProbeFile, TextModeTransferIsNamed) {
  auto bytes = encode(smallFile());
  bytes.erase(bytes.begin() + 4);  // CR LF -> LF, as a text-mode copy does
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("text-mode"), std::string::npos) << r.error;
}

TEST(ProbeFile, NewerMajorVersionIsRefusedByName) {
  ProbeFile f = smallFile();
  f.version_major = 2;
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("version 2."), std::string::npos) << r.error;
}

TEST(ProbeFile, NewerMinorVersionIsRead) {
  ProbeFile f = smallFile();
  f.version_minor = 7;
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.version_minor, 7);
}

TEST(ProbeFile, HalfFloatShRoundTripsAtHalfPrecisionAndHalfTheSize) {
  ProbeFile f = smallFile();
  const auto full = encode(f);
  f.sh_half = true;
  const auto half = encode(f);
  EXPECT_LT(half.size(), full.size());
  const DecodeResult r = decodeProbeFile(half.data(), half.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.file.sh_half);
  for (size_t p = 0; p < f.radiance_sh.size(); ++p)
    for (int k = 0; k < kShFloats; ++k) {
      const float v = f.radiance_sh[p][size_t(k)];
      EXPECT_EQ(r.file.radiance_sh[p][size_t(k)], halfToFloat(floatToHalf(v)));
      EXPECT_NEAR(r.file.radiance_sh[p][size_t(k)], v, std::abs(v) * 1e-3f + 1e-7f);
    }
  // Every bit flip of the half file is caught too.
  for (size_t i = 0; i < half.size(); ++i) {
    auto copy = half;
    copy[i] ^= 0x10;
    EXPECT_FALSE(decodeProbeFile(copy.data(), copy.size()).ok) << "byte " << i;
  }
}

TEST(ProbeFile, HalfConversionIsExactOnRepresentableValues) {
  for (float v : {0.0f, -0.0f, 1.0f, -2.5f, 65504.0f, 6.103515625e-05f, 5.9604645e-08f, 0.333251953125f})
    EXPECT_EQ(halfToFloat(floatToHalf(v)), v) << v;
  EXPECT_TRUE(std::isinf(halfToFloat(floatToHalf(1e6f))));
  EXPECT_EQ(floatToHalf(1.0f + 1.0f / 4096), floatToHalf(1.0f));  // ties to even
}

TEST(ProbeFile, NewerMinorWithAnUnknownOptionalChunkIsReadAndTheChunkSkipped) {
  ProbeFile f = smallFile();
  f.version_minor = 1;  // a hand-made "v1.1"
  f.extra_chunks.push_back({"XTRA", false, {1, 2, 3, 4, 5}});
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.skipped_chunks.size(), 1u);
  EXPECT_EQ(r.skipped_chunks[0], "XTRA");
  EXPECT_EQ(r.file.positions, f.positions);
}

TEST(ProbeFile, UnknownRequiredChunkIsRefused) {
  ProbeFile f = smallFile();
  f.extra_chunks.push_back({"NEED", true, {9}});
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("chunk NEED"), std::string::npos) << r.error;
}

TEST(ProbeFile, OutOfRangeCellIndexIsRejectedByTheEncoderChecksAndDecoder) {
  ProbeFile f = smallFile();
  f.cells.vertices[1][3] = 99;  // the encoder does not validate topology; the decoder must
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("cell 1 vertex 3"), std::string::npos) << r.error;
}

// SPEC §4 CEL0: tetrahedra positively oriented, and a neighbour slot names a cell that holds
// the facet and names this one back. A crafted file (valid checksums: the encoder does not
// check topology) that breaks either is refused by name.
TEST(ProbeFile, CellsBreakingTheSpecsInvariantsAreRefused) {
  auto refusedWith = [](const ProbeFile& f, const std::string& expect) {
    const auto bytes = encode(f);
    const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
    ASSERT_FALSE(r.ok) << expect;
    EXPECT_NE(r.error.find("chunk CEL0"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find(expect), std::string::npos) << r.error;
  };
  ProbeFile inverted = smallFile();
  std::swap(inverted.cells.vertices[1][1], inverted.cells.vertices[1][2]);
  refusedWith(inverted, "cell 1 is not positively oriented");
  ProbeFile flat = smallFile();
  flat.positions[4] = {0.5f, 0.5f, 0.0f};  // on the plane x + y + z = 1 of probes 1, 2, 3
  refusedWith(flat, "cell 1 is not positively oriented");
  ProbeFile elsewhere = smallFile();
  elsewhere.cells.neighbours[0] = {-1, 1, -1, -1};  // the facet opposite slot 1 is 0, 2, 3
  refusedWith(elsewhere, "cell 0 neighbour 1 is cell 1, which does not share that facet");
  ProbeFile one_way = smallFile();
  one_way.cells.neighbours[1][3] = -1;
  refusedWith(one_way, "cell 0 neighbour 0 is cell 1, which does not share that facet");
  ProbeFile itself = smallFile();
  itself.cells.neighbours[0][0] = 0;
  refusedWith(itself, "cell 0 neighbour 0 is cell 0");
}

TEST(ProbeFile, FuzzFindingsStayFixed) {
  // Each file under tests/fuzz/regressions once crashed the reader (scripts/fuzz.sh).
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(
           std::string(PROBEBAKE_SOURCE_DIR) + "/tests/fuzz/regressions")) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
    EXPECT_FALSE(r.ok) << e.path();
    ++files;
  }
  EXPECT_GT(files, 0u);
}

TEST(ProbeFile, InconsistentArraysAreNotEncoded) {
  ProbeFile f = smallFile();
  f.stats.pop_back();
  std::string error;
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

ProbeFile fileWithHighBands() {
  ProbeFile f = smallFile();
  f.sh_order = {kShOrderL2, kShOrder4, kShOrder6, kShOrderL2, kShOrder4};
  f.sh_high.assign(5, ShHighRgb{});
  for (size_t i = 0; i < 5; ++i) {
    const int floats = f.sh_order[i] == kShOrder6 ? kShHighFloats : f.sh_order[i] == kShOrder4 ? 27 : 0;
    for (int k = 0; k < floats; ++k) f.sh_high[i][size_t(k)] = float(i) - 0.001f * float(k);
  }
  return f;
}

TEST(ProbeFileHighBands, OrdersAndBandsRoundTripAndTheL2PartIsUnchanged) {
  const ProbeFile f = fileWithHighBands();
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.sh_order, f.sh_order);
  EXPECT_EQ(r.file.sh_high, f.sh_high);
  EXPECT_EQ(r.file.radiance_sh, smallFile().radiance_sh);  // what an L2-only reader uses
  EXPECT_EQ(r.file.version_minor, kProbeFileVersionMinor);
  // 5 order bytes padded to 8, then 27 + 66 + 27 floats: the chunk grows the file by that
  // (16-aligned) plus one table entry.
  const auto plain = encode(smallFile());
  EXPECT_GE(bytes.size(), plain.size() + 8 + 120 * 4);
}

TEST(ProbeFileHighBands, AllL2WritesNoChunk) {
  ProbeFile f = smallFile();
  f.sh_order.assign(5, kShOrderL2);
  f.sh_high.assign(5, ShHighRgb{});
  EXPECT_EQ(encode(f), encode(smallFile()));
}

TEST(ProbeFileHighBands, EveryBitFlipIsRefused) {
  const auto bytes = encode(fileWithHighBands());
  expectEveryFlipRefused(bytes, 0x10);
}

TEST(ProbeFileHighBands, TheEncoderRefusesABadOrder) {
  ProbeFile f = fileWithHighBands();
  f.sh_order[1] = 3;
  std::string error;
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  EXPECT_NE(error.find("SH order 3"), std::string::npos) << error;
  f = fileWithHighBands();
  f.sh_high.pop_back();
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
}

// Depth maps in chunk VIS1: float16 multiples of a power-of-two scale, only some probes with
// a map, in probe order.
ProbeFile fileWithCompactMaps() {
  ProbeFile f = smallFile();
  Visibility& v = f.visibility;
  v.resolution = 2;
  v.half = true;
  v.scale = 8.0f;
  v.map_of = {0, kNoVisibilityMap, 1, kNoVisibilityMap, 2};
  for (int k = 0; k < 3 * 8; ++k) v.moments.push_back(v.scale * float(k + 1) / 32.0f);
  return f;
}

TEST(ProbeFileVisibility, CompactMapsRoundTripExactlyAndCostTwoBytesPerValue) {
  const ProbeFile f = fileWithCompactMaps();
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.file.visibility.half);
  EXPECT_EQ(r.file.visibility.scale, 8.0f);
  EXPECT_EQ(r.file.visibility.map_of, f.visibility.map_of);
  EXPECT_EQ(r.file.visibility.moments, f.visibility.moments);
  EXPECT_EQ(encode(r.file), bytes);
  EXPECT_EQ(f.visibility.chunkBytes(5), 12u + 5 * 4 + 24 * 2);
  EXPECT_EQ(r.file.visibility.mapOf(1), nullptr);
  EXPECT_EQ(r.file.visibility.mapOf(4), r.file.visibility.moments.data() + 16);
  // (mean, deviation) reads as mean square deviation^2 + mean^2.
  const auto ms = r.file.visibility.meanAndSquare(r.file.visibility.mapOf(0), 1);
  EXPECT_DOUBLE_EQ(ms[1], 1.0 * 1.0 + 0.75 * 0.75);
}

TEST(ProbeFileVisibility, CompactMapsWhoseScaledValuesOverflowAreRefused) {
  // A fuzz finding: a finite float16 times VIS1's scale can overflow float32, and the decoder
  // took the infinite moment, which no writer can store again.
  ProbeFile f = fileWithCompactMaps();
  f.visibility.scale = std::ldexp(1.0f, 127);
  for (float& m : f.visibility.moments) m = f.visibility.scale * 0.5f;
  auto bytes = encode(f);
  ASSERT_TRUE(decodeProbeFile(bytes.data(), bytes.size()).ok);
  auto u32 = [&](size_t at) {
    return uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 | uint32_t(bytes[at + 2]) << 16 |
           uint32_t(bytes[at + 3]) << 24;
  };
  auto put32 = [&](size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + size_t(i)] = uint8_t(v >> (8 * i));
  };
  // Every stored 0.5 (0x3800) becomes 65504 (0x7BFF), then the chunk's, table's and header's
  // CRCs are made right again (SPEC.md: table at 64, 32 bytes an entry, CRCs at 36 and 60).
  const uint32_t count = u32(16);
  bool patched = false;
  for (uint32_t c = 0; c < count; ++c) {
    const size_t entry = 64 + size_t(c) * 32;
    if (u32(entry) != uint32_t('V' | 'I' << 8 | 'S' << 16 | '1' << 24)) continue;
    const size_t offset = u32(entry + 8), length = u32(entry + 16);
    for (size_t at = offset + 12 + 5 * 4; at + 1 < offset + length; at += 2)
      if (bytes[at] == 0x00 && bytes[at + 1] == 0x38) bytes[at] = 0xFF, bytes[at + 1] = 0x7B, patched = true;
    put32(entry + 24, crc32c(bytes.data() + offset, length));
  }
  ASSERT_TRUE(patched);
  put32(36, crc32c(bytes.data() + 64, size_t(count) * 32));
  put32(60, crc32c(bytes.data(), 60));
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("chunk VIS1"), std::string::npos) << r.error;
}

TEST(ProbeFileVisibility, EveryTruncationAndBitFlipOfCompactMapsIsRefused) {
  const auto bytes = encode(fileWithCompactMaps());
  expectEveryTruncationRefused(bytes);
  expectEveryFlipRefused(bytes, 0x04);
}

TEST(ProbeFileVisibility, TheEncoderRefusesMapsOutOfOrderOrAScaleNotAPowerOfTwo) {
  std::string error;
  ProbeFile f = fileWithCompactMaps();
  f.visibility.map_of = {1, kNoVisibilityMap, 0, kNoVisibilityMap, 2};
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  EXPECT_NE(error.find("maps in probe order"), std::string::npos) << error;
  f = fileWithCompactMaps();
  f.visibility.map_of[4] = kNoVisibilityMap;  // map 2 stored, never read
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  f = fileWithCompactMaps();
  f.visibility.scale = 6.0f;
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  EXPECT_NE(error.find("power of two"), std::string::npos) << error;
  // Both encodings in one file: the reader refuses it by name.
  f = fileWithCompactMaps();
  RawChunk vis0{"VIS0", false, {}};
  const float one = 1.0f;
  vis0.data = {2, 0, 0, 0};
  for (int k = 0; k < 5 * 8; ++k)
    vis0.data.insert(vis0.data.end(), reinterpret_cast<const uint8_t*>(&one),
                     reinterpret_cast<const uint8_t*>(&one) + 4);
  f.extra_chunks.push_back(vis0);
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("VIS0 and VIS1"), std::string::npos) << r.error;
}

// Orders 0 and 1 (chunk SHN0) beside bands 4 and 6 (SHX0): SHX0 keeps 1.1's orders (2, 4, 6),
// so a 1.1 reader still reads the file; SHN0 carries the lower orders.
TEST(ProbeFileHighBands, NeededOrdersZeroAndOneRoundTripBesideTheStoredBands) {
  ProbeFile f = fileWithHighBands();  // orders 2, 4, 6, 2, 4
  f.sh_order[0] = kShOrderL0;
  f.sh_order[3] = kShOrderL1;
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.sh_order, f.sh_order);
  EXPECT_EQ(r.file.sh_high, f.sh_high);
  EXPECT_EQ(encode(r.file), bytes);
  expectEveryFlipRefused(bytes, 0x01);
  // Only lower orders: no SHX0, and the file reads back as L2 bands with those orders.
  ProbeFile low = smallFile();
  low.sh_order = {kShOrderL0, kShOrderL2, kShOrderL1, kShOrderL2, kShOrderL2};
  low.sh_high.assign(5, ShHighRgb{});
  const auto lb = encode(low);
  const DecodeResult lr = decodeProbeFile(lb.data(), lb.size());
  ASSERT_TRUE(lr.ok) << lr.error;
  EXPECT_EQ(lr.file.sh_order, low.sh_order);
  EXPECT_EQ(lb.size(), encode(smallFile()).size() + 32 + 16);  // a table entry and 8 padded bytes
}

// Exact punctual lights beside the SH (chunk PNC0): probe 0 sees two, probe 3 one.
ProbeFile fileWithLobes() {
  ProbeFile f = smallFile();
  f.lobe_begin = {0, 2, 2, 2, 3, 3};
  f.lobes = {{{0, 1, 0}, {1, 2, 3}}, {{0.6f, 0, 0.8f}, {0.5f, 0.5f, 0}}, {{0, 0, -1}, {4, 4, 4}}};
  return f;
}

TEST(ProbeFilePunctual, LobesRoundTripAndEveryTruncationAndBitFlipIsRefused) {
  const ProbeFile f = fileWithLobes();
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.lobe_begin, f.lobe_begin);
  ASSERT_EQ(r.file.lobes.size(), 3u);
  EXPECT_EQ(r.file.lobes[1].direction, f.lobes[1].direction);
  EXPECT_EQ(r.file.lobes[2].illuminance, f.lobes[2].illuminance);
  EXPECT_EQ(r.file.radiance_sh, f.radiance_sh);  // what an L2 reader reads
  EXPECT_EQ(encode(r.file), bytes);
  expectEveryTruncationRefused(bytes);
  expectEveryFlipRefused(bytes, 0x08);
}

TEST(ProbeFilePunctual, TheEncoderRefusesABrokenIndexAndLobesWithAWindow) {
  std::string error;
  ProbeFile f = fileWithLobes();
  f.lobe_begin[2] = 1;  // ends before it begins
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  f = fileWithLobes();
  f.lobe_begin.pop_back();
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  f = fileWithLobes();
  f.window = ShWindow::kPerProbeGaussian;
  EXPECT_TRUE(encodeProbeFile(f, &error).empty());
  EXPECT_NE(error.find("window"), std::string::npos) << error;
}

// Chunk PNL0: lobes 0 and 2 name lights (a point and a spot), lobe 1 none (a sun).
TEST(ProbeFilePunctual, LightsAtThePointRoundTripAndEveryTruncationAndBitFlipIsRefused) {
  ProbeFile f = fileWithLobes();
  PunctualSource point;
  point.position = {0, 3, 0};
  point.intensity = {10, 10, 8};
  PunctualSource spot;
  spot.type = 1;
  spot.position = {1, 2, -4};
  spot.intensity = {1, 2, 3};
  spot.direction = {0, 0, 1};
  spot.cos_inner = 0.9f;
  spot.cos_outer = 0.5f;
  spot.range = 6;
  PunctualSource sun;
  sun.type = 2;
  sun.intensity = {3, 3, 3};
  sun.direction = {0, -1, 0};
  f.punctual_sources = {point, spot, sun};
  f.lobe_source = {0, 2, 1};
  ShadowMap map;
  map.source = 2;
  map.width = 3;
  map.height = 2;
  map.origin = {-1, 5, -1};
  map.u = {2, 0, 0};
  map.v = {0, 0, 2};
  map.direction = {0, -1, 0};
  map.depth = {4.5f, 5.0f, 3.4028235e38f, 1.0f, 0.0f, 2.5f};
  f.shadow_maps = {map};
  const auto bytes = encode(f);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.lobe_source, f.lobe_source);
  ASSERT_EQ(r.file.punctual_sources.size(), 3u);
  EXPECT_EQ(r.file.punctual_sources[1].position, spot.position);
  ASSERT_EQ(r.file.shadow_maps.size(), 1u);
  EXPECT_EQ(r.file.shadow_maps[0].depth, map.depth);
  EXPECT_EQ(r.file.shadow_maps[0].v, map.v);
  EXPECT_EQ(r.file.punctual_sources[1].cos_outer, spot.cos_outer);
  EXPECT_EQ(r.file.punctual_sources[1].range, spot.range);
  EXPECT_EQ(encode(r.file), bytes);
  EXPECT_GE(bytes.size(), encode(fileWithLobes()).size() + 2 * 32 + 4 + 3 * 52 + 3 * 4 + 4 + 60 + 6 * 4);
  expectEveryTruncationRefused(bytes);
  expectEveryFlipRefused(bytes, 0x08);
  std::string error;
  ProbeFile bad = f;
  bad.lobe_source[1] = 3;  // no light 3
  EXPECT_TRUE(encodeProbeFile(bad, &error).empty());
  EXPECT_NE(error.find("names light 3"), std::string::npos) << error;
  bad = f;
  bad.lobe_source.pop_back();
  EXPECT_TRUE(encodeProbeFile(bad, &error).empty());
  bad = f;
  bad.punctual_sources[0].type = 3;
  EXPECT_TRUE(encodeProbeFile(bad, &error).empty());
  bad = f;
  bad.shadow_maps[0].source = 0;  // a point light has no map
  EXPECT_TRUE(encodeProbeFile(bad, &error).empty());
  EXPECT_NE(error.find("not a directional light"), std::string::npos) << error;
  bad = f;
  bad.shadow_maps[0].depth.pop_back();
  EXPECT_TRUE(encodeProbeFile(bad, &error).empty());
}

// SPEC.md §7: the worked example's bytes, read from the SPEC itself, decode to the values the
// SPEC states, and the writer still produces them byte for byte.
// A file of `n` probes whose SH and float32 maps (8 x 8) make chunks of several MB each.
ProbeFile largeFile(size_t n) {
  ProbeFile f;
  f.visibility.resolution = 8;
  for (size_t i = 0; i < n; ++i) {
    f.positions.push_back({float(i % 97), float(i / 97 % 89), float(i / (97 * 89))});
    ShRgb sh;
    for (int k = 0; k < kShFloats; ++k) sh[size_t(k)] = float(i % 1000) * 0.001f + float(k);
    f.radiance_sh.push_back(sh);
    f.stats.push_back({kProbeValid, uint32_t(i % 4096), 0.01f, {0, 0, 0}});
    for (size_t t = 0; t < f.visibility.floatsPerMap(); ++t)
      f.visibility.moments.push_back(float((i + t) % 251) * 0.25f);
  }
  f.cells.dimension = 0;
  f.cells.vertices = {{0, kNoIndex, kNoIndex, kNoIndex}};
  f.cells.neighbours = {{-1, -1, -1, -1}};
  f.metadata = "tool=probebake test\n";
  return f;
}

TEST(ProbeFileStreaming, PiecesOfAtMostAMegabyteDecodeToTheFile) {
  // 20,000 probes: VIS0 is 10 MB, SHR0 2 MB, so chunks cross the writer's 1 MiB flushes.
  const ProbeFile f = largeFile(20000);
  std::vector<uint8_t> bytes;
  size_t pieces = 0, largest = 0;
  std::string error;
  ASSERT_TRUE(writeProbeFile(f, [&](const uint8_t* data, size_t size) {
    bytes.insert(bytes.end(), data, data + size);
    ++pieces;
    largest = std::max(largest, size);
    return true;
  }, &error)) << error;
  EXPECT_GT(pieces, 12u);
  EXPECT_LE(largest, size_t(1) << 20);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.file.positions, f.positions);
  EXPECT_EQ(r.file.radiance_sh, f.radiance_sh);
  EXPECT_EQ(r.file.visibility.moments, f.visibility.moments);
  EXPECT_EQ(encode(r.file), bytes);
}

TEST(ProbeFileStreaming, ASinkThatRefusesStopsTheWrite) {
  const ProbeFile f = largeFile(20000);
  size_t calls = 0;
  std::string error;
  EXPECT_FALSE(writeProbeFile(f, [&](const uint8_t*, size_t) { return ++calls < 3; }, &error));
  EXPECT_EQ(calls, 3u);  // nothing more is offered after the refusal
  EXPECT_FALSE(error.empty());
  // Inconsistent arrays: refused before anything reaches the sink.
  ProbeFile bad = smallFile();
  bad.stats.pop_back();
  calls = 0;
  EXPECT_FALSE(writeProbeFile(bad, [&](const uint8_t*, size_t) { return ++calls > 0; }, &error));
  EXPECT_EQ(calls, 0u);
  EXPECT_FALSE(probeFileStructureError(bad).empty());
  EXPECT_TRUE(probeFileStructureError(smallFile()).empty());
}

// probeFileValueError stands in for decoding the written bytes: whatever it names, the reader
// refuses, and what it passes, the reader reads.
TEST(ProbeFileValues, EveryValueTheReaderRefusesIsNamedBeforeWriting) {
  const float inf = INFINITY, nan = NAN;
  const std::vector<std::pair<std::string, std::function<void(ProbeFile&)>>> cases = {
      {"position", [&](ProbeFile& f) { f.positions[3][1] = nan; }},
      {"SH", [&](ProbeFile& f) { f.radiance_sh[1][7] = inf; }},
      {"SH beyond float16", [&](ProbeFile& f) { f.sh_half = true; f.radiance_sh[4][0] = 1e6f; }},
      {"irradiance error", [&](ProbeFile& f) { f.stats[0].irradiance_error = -1; }},
      {"offset", [&](ProbeFile& f) { f.stats[2].offset[2] = nan; }},
      {"unknown flag", [&](ProbeFile& f) { f.stats[2].flags |= 1u << 7; }},
      {"window without a window", [&](ProbeFile& f) { f.stats[1].window = 0.5f; }},
      {"higher band", [](ProbeFile& f) {
         f.sh_order = {kShOrderL2, kShOrder4, kShOrderL2, kShOrderL2, kShOrderL2};
         f.sh_high.assign(5, ShHighRgb{});
         f.sh_high[1][3] = NAN;
       }},
      {"depth moment", [](ProbeFile& f) {
         f.visibility.resolution = 1;
         f.visibility.moments.assign(10, 1.0f);
         f.visibility.moments[7] = -2.0f;
       }},
      {"depth moment beyond float16", [](ProbeFile& f) {
         f = fileWithCompactMaps();
         f.visibility.moments[5] = 1e9f;
       }},
      {"lobe", [](ProbeFile& f) {
         f = fileWithLobes();
         f.lobes[1].illuminance[0] = INFINITY;
       }},
  };
  for (const auto& [what, mutate] : cases) {
    ProbeFile f = smallFile();
    mutate(f);
    EXPECT_FALSE(probeFileValueError(f).empty()) << what;
    const auto bytes = encode(f);
    EXPECT_FALSE(decodeProbeFile(bytes.data(), bytes.size()).ok) << what;
  }
  for (const ProbeFile& f : {smallFile(), fileWithHighBands(), fileWithCompactMaps(), fileWithLobes(),
                             largeFile(64)}) {
    EXPECT_EQ(probeFileValueError(f), "");
    const auto bytes = encode(f);
    EXPECT_TRUE(decodeProbeFile(bytes.data(), bytes.size()).ok);
  }
  // Bands above L2 are written only when some probe keeps them: then their values count.
  ProbeFile l2 = smallFile();
  l2.sh_order.assign(5, kShOrderL2);
  l2.sh_high.assign(5, ShHighRgb{});
  l2.sh_high[0][0] = NAN;
  EXPECT_EQ(probeFileValueError(l2), "");
}

// SPEC.md's n-th hex dump (0-based), as bytes.
std::vector<uint8_t> specHexDump(size_t n) {
  std::ifstream in(std::string(PROBEBAKE_SOURCE_DIR) + "/formats/SPEC.md");
  const std::string spec((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t begin = spec.find("```hex\n");
  for (size_t k = 0; k < n && begin != std::string::npos; ++k) begin = spec.find("```hex\n", begin + 7);
  if (begin == std::string::npos) return {};
  const size_t end = spec.find("```", begin + 7);
  std::vector<uint8_t> bytes;
  std::istringstream hex(spec.substr(begin + 7, end - begin - 7));
  std::string byte;
  while (hex >> byte) bytes.push_back(uint8_t(std::stoul(byte, nullptr, 16)));
  return bytes;
}

TEST(ProbeFile, TheSpecsWorkedExampleDecodesAsTheSpecSays) {
  const std::vector<uint8_t> bytes = specHexDump(0);
  ASSERT_EQ(bytes.size(), 432u);
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  const ProbeFile& f = r.file;
  ASSERT_EQ(f.positions.size(), 1u);
  EXPECT_EQ(f.positions[0], (std::array<float, 3>{1.0f, 2.0f, -0.5f}));
  ShRgb sh{};
  sh[0] = 1.0f, sh[1] = 0.5f, sh[2] = 0.25f, sh[4] = 0.125f;
  EXPECT_EQ(f.radiance_sh[0], sh);
  EXPECT_EQ(f.stats[0].flags, kProbeValid);
  EXPECT_EQ(f.stats[0].samples, 256u);
  EXPECT_EQ(f.stats[0].irradiance_error, 0.0625f);
  EXPECT_EQ(f.cells.dimension, 0u);
  ASSERT_EQ(f.cells.vertices.size(), 1u);
  EXPECT_TRUE(f.metadata.empty());
  const auto up = irradianceFromRadianceSh(f.radiance_sh[0], 0, 1, 0);
  EXPECT_NEAR(up[0], 0.886227, 1e-6);
  EXPECT_NEAR(up[1], 0.571029, 1e-6);
  EXPECT_NEAR(up[2], 0.221557, 1e-6);
  EXPECT_NEAR(irradianceFromRadianceSh(f.radiance_sh[0], 0, -1, 0)[1], 0.315198, 1e-6);
  std::string error;
  EXPECT_EQ(encodeProbeFile(f, &error), bytes) << error;
}

// SPEC §7.2: four probes in one tetrahedron with outer cells, a point light read at the point
// (PNL0) and a sun with a 2 x 2 shadow map (PSM0), built from the values the SPEC lists.
ProbeFile specExtendedExample() {
  ProbeFile f;
  f.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  PunctualSource lamp;
  lamp.type = 0;
  lamp.position = {0.25f, 0.25f, 2.0f};
  lamp.intensity = {4.0f, 4.0f, 4.0f};
  PunctualSource sun;
  sun.type = 2;
  sun.intensity = {2.0f, 2.0f, 2.0f};
  sun.direction = {0.0f, -1.0f, 0.0f};
  f.punctual_sources = {lamp, sun};
  ShadowMap map;
  map.source = 1;
  map.width = map.height = 2;
  map.origin = {0.0f, 3.0f, 0.0f};
  map.u = {0.5f, 0.0f, 0.0f};
  map.v = {0.0f, 0.0f, 0.5f};
  map.direction = {0.0f, -1.0f, 0.0f};
  map.depth = {1.0f, 3.4028235e38f, 3.4028235e38f, 3.4028235e38f};  // a roof over texel (0, 0)
  f.shadow_maps = {map};
  f.lobe_begin = {0};
  for (uint32_t k = 0; k < 4; ++k) {
    const auto& q = f.positions[k];
    ShRgb sh{};
    for (int c = 0; c < 3; ++c) sh[size_t(c)] = 0.25f * float(k + 1);
    // The lamp from every probe; the sun from the probes the map lights (1 and 3: off it).
    const float d[3] = {lamp.position[0] - q[0], lamp.position[1] - q[1], lamp.position[2] - q[2]};
    const float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], r = std::sqrt(r2);
    std::vector<PunctualLobe> lobes = {{{d[0] / r, d[1] / r, d[2] / r}, {4.0f / r2, 4.0f / r2, 4.0f / r2}}};
    std::vector<uint32_t> sources = {0};
    if (k == 1 || k == 3) lobes.push_back({{0.0f, 1.0f, 0.0f}, {2.0f, 2.0f, 2.0f}}), sources.push_back(1);
    for (const PunctualLobe& l : lobes) {  // the SH hold each lobe's projection, E_perp Y_i(l)
      const auto y = shBasis<float>(l.direction[0], l.direction[1], l.direction[2]);
      for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) sh[size_t(3 * i + c)] += l.illuminance[size_t(c)] * y[size_t(i)];
    }
    f.radiance_sh.push_back(sh);
    f.stats.push_back({kProbeValid, 256u, 0.0625f, {0.0f, 0.0f, 0.0f}});
    f.lobes.insert(f.lobes.end(), lobes.begin(), lobes.end());
    f.lobe_source.insert(f.lobe_source.end(), sources.begin(), sources.end());
    f.lobe_begin.push_back(uint32_t(f.lobes.size()));
  }
  f.cells.dimension = 3;
  f.cells.vertices = {{0, 1, 2, 3}};
  f.cells.neighbours = {{-1, -1, -1, -1}};
  HullCells& h = f.cells.hull;
  h.vertices = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // the facets opposite probes 0..3
  h.neighbours = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  h.inner = {0, 0, 0, 0};
  // Each probe's normal points away from the tetrahedron's centre (0.25, 0.25, 0.25).
  const float a = float(1 / std::sqrt(3.0)), b = float(1 / std::sqrt(11.0));
  h.normals = {{-a, -a, -a}, {3 * b, -b, -b}, {-b, 3 * b, -b}, {-b, -b, 3 * b}};
  return f;
}

TEST(ProbeFile, TheSpecsExtendedExampleReadsAsTheSpecSays) {
  const std::vector<uint8_t> bytes = specHexDump(1);
  ASSERT_EQ(bytes.size(), 1584u);
  std::string error;
  EXPECT_EQ(encodeProbeFile(specExtendedExample(), &error), bytes) << error;
  const DecodeResult r = decodeProbeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.file.lobes.size(), 6u);
  EXPECT_EQ(r.file.lobe_source, (std::vector<uint32_t>{0, 0, 1, 0, 0, 1}));
  EXPECT_EQ(shadowMapVisibility(r.file.shadow_maps[0], {0.25, 0.25, 0.25}), 0.75);
  ProbeInterpolator interp(r.file);
  struct Point {
    std::array<float, 3> p;
    bool inside;
    std::array<uint32_t, 3> probes;
    std::array<double, 3> weights;
    double up, forward;  // E(+Y), E(+Z): the SPEC's table
  };
  const Point points[] = {{{0.25f, 0.25f, 0.25f}, true, {0, 1, 2}, {0.25, 0.25, 0.25}, 2.053892, 1.860014},
                          {{0.8f, 0.5f, 0.1f}, false, {1, 2, 3}, {6.0 / 13, 9.0 / 26, 5.0 / 26}, 2.605020, 1.563997}};
  for (const Point& q : points) {
    const CellWeights w = interp.locate(q.p);
    EXPECT_EQ(w.inside, q.inside);
    EXPECT_EQ(w.outer, q.inside ? -1 : 0);
    for (size_t j = 0; j < 3; ++j) {
      EXPECT_EQ(w.probes[j], q.probes[j]);
      EXPECT_NEAR(w.weights[j], q.weights[j], 1e-7);
    }
    const auto up = interp.irradiance(w, {0.0f, 1.0f, 0.0f}), forward = interp.irradiance(w, {0.0f, 0.0f, 1.0f});
    for (size_t c = 0; c < 3; ++c) {
      EXPECT_NEAR(up[c], q.up, 1e-5 * q.up);  // the conformance tolerance, 1e-5 of the peak
      EXPECT_NEAR(forward[c], q.forward, 1e-5 * q.up);
    }
  }
}

}  // namespace
}  // namespace probebake

namespace probebake {
namespace {

// The head check a reader makes before reading the rest: a file longer than its chunk table
// says gets decodeProbeFile's own error from the head alone; a file of its size, or one whose
// header is at fault, is left to the decoder.
TEST(ProbeFile, AFileLongerThanItsChunksIsRefusedFromItsHead) {
  std::string error;
  const std::vector<uint8_t> bytes = encodeProbeFile(smallFile(), &error);
  ASSERT_FALSE(bytes.empty()) << error;
  const size_t head = std::min(bytes.size(), kProbeFileHeadSize);
  EXPECT_EQ(probeFileHeadError(bytes.data(), head, bytes.size()), "");
  std::vector<uint8_t> padded = bytes;
  padded.resize(bytes.size() + 16);
  const std::string from_head = probeFileHeadError(bytes.data(), head, padded.size());
  EXPECT_EQ(from_head, decodeProbeFile(padded.data(), padded.size()).error);
  EXPECT_EQ(probeFileHeadError(bytes.data(), head, uint64_t(1) << 40),
            "file is 1099511627776 bytes but its chunks end at " + std::to_string(bytes.size()));
  std::vector<uint8_t> bad_header = bytes;
  bad_header[20] ^= 1;  // the probe count, under the header's checksum
  EXPECT_EQ(probeFileHeadError(bad_header.data(), head, uint64_t(1) << 40), "");
  EXPECT_EQ(probeFileHeadError(bytes.data(), 4, 100), decodeProbeFile(bytes.data(), 4).error);
}

}  // namespace
}  // namespace probebake
