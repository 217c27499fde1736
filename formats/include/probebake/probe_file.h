// SPDX-License-Identifier: MIT
// probes.bin: the versioned, checksummed probe file (byte layout in formats/SPEC.md).
// Encoding and decoding work on memory only; the caller owns file I/O. The decoder treats its
// input as hostile: every count is bounded by the bytes that remain before anything is
// allocated, every checksum is verified and every invariant checked.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "probebake/punctual.h"
#include "probebake/sh.h"
#include "probebake/sh_high.h"

namespace probebake {

constexpr uint16_t kProbeFileVersionMajor = 1;
constexpr uint16_t kProbeFileVersionMinor = 4;  // 1.1: optional chunk SHX0 (bands 4, 6); 1.2: VIS1, SHN0, PNC0; 1.3: PNL0; 1.4: META names the preset, noise target, cache and denoising

// Deringing window applied to the stored SH (header byte; SPEC.md).
enum class ShWindow : uint8_t {
  kNone = 0,
  // Per-probe Gaussian window: band l scaled by exp(-s l(l+1)), s in ProbeStats::window,
  // chosen per probe as the smallest that makes irradiance non-negative everywhere.
  kPerProbeGaussian = 1,
};

// Per-probe flags (PST0 chunk).
enum ProbeFlags : uint32_t {
  kProbeValid = 1u << 0,
  kProbeRelocated = 1u << 1,  // moved from its placement point by `offset`
};
constexpr uint32_t kKnownProbeFlags = kProbeValid | kProbeRelocated;

struct ProbeStats {
  uint32_t flags = kProbeValid;
  uint32_t samples = 0;        // Monte Carlo paths traced for this probe
  float irradiance_error = 0;  // standard error of E(n) over the 6 axes, relative to max E
  std::array<float, 3> offset{};  // position minus the placement point (metres); 0 if not moved
  float window = 0;  // deringing strength s applied to this probe's SH (ShWindow); 0: none
};

// Interpolation cells over the probes. dimension 0: one cell {p, -, -, -} (a single probe);
// 1: segments {a, b, -, -}; 2: triangles {a, b, c, -}; 3: positively oriented tetrahedra.
// Unused vertex slots hold kNoIndex. neighbours[c][j] is the cell across the facet opposite
// vertex j, or -1 on the hull.
constexpr uint32_t kNoIndex = 0xFFFFFFFFu;

// Outer cells over the hull of a 3-D cell set (Cupisz, "Light Probe Interpolation Using
// Tetrahedral Tessellations", GDC 2012): hull facet f with vertices a, b, c and unit hull
// vertex normals na, nb, nc covers the points a + t na, b + t nb, c + t nc mixed
// barycentrically, t >= 0. Interpolation outside the hull uses the facet's three probes with
// the barycentric coordinates of the point in the triangle swept to its t (a cubic in t), so
// it joins the interior continuously on the hull and the neighbouring outer cells on edges.
struct HullCells {
  std::vector<std::array<uint32_t, 3>> vertices;  // counter-clockwise seen from outside
  std::vector<std::array<int32_t, 3>> neighbours;  // outer cell across the edge opposite j
  std::vector<int32_t> inner;                      // the tetrahedron the facet belongs to
  std::vector<std::array<float, 3>> normals;       // per probe; zero for interior probes
};

struct Cells {
  uint32_t dimension = 3;
  std::vector<std::array<uint32_t, 4>> vertices;
  std::vector<std::array<int32_t, 4>> neighbours;
  HullCells hull;  // 3-D sets only; empty otherwise
};

// Per-probe depth moments for visibility-aware interpolation (optional): octahedral maps
// (probebake/octahedral.h) of resolution x resolution texels of the distance (metres) to the
// first surface in each texel's directions. Empty when resolution is 0. Two encodings:
// - chunk VIS0 (`half` false): every probe has a map, texels hold [mean, mean square] as
//   float32; `map_of` is empty and probe i reads map i;
// - chunk VIS1 (`half` true, v1.2): only the probes whose cells something occludes have a
//   map (`map_of[i]`, or kNoVisibilityMap: the probe is visible everywhere it is weighted),
//   texels hold [mean, standard deviation] as float16 multiples of `scale`, a power of two.
//   In memory the values are already rounded to what the file holds.
constexpr uint32_t kNoVisibilityMap = 0xFFFFFFFFu;
struct Visibility {
  uint32_t resolution = 0;
  std::vector<float> moments;  // [map][texel row][texel column][mean, mean^2 or deviation]
  bool half = false;
  float scale = 0;                // VIS1: metres per unit of the stored halves
  std::vector<uint32_t> map_of;   // VIS1: per probe, its map or kNoVisibilityMap
  size_t floatsPerMap() const { return size_t(resolution) * resolution * 2; }
  size_t maps() const { return resolution ? moments.size() / floatsPerMap() : 0; }
  // The bytes its chunk holds for `probes` probes (VIS0 or VIS1), 0 without maps.
  size_t chunkBytes(size_t probes) const {
    if (resolution == 0) return 0;
    return half ? 12 + 4 * probes + moments.size() * 2 : 4 + moments.size() * 4;
  }
  // Probe i's map (2 floats per texel), or nullptr when it has none.
  const float* mapOf(size_t probe) const {
    if (resolution == 0) return nullptr;
    if (map_of.empty()) return moments.data() + probe * floatsPerMap();
    return map_of[probe] == kNoVisibilityMap ? nullptr : moments.data() + map_of[probe] * floatsPerMap();
  }
  // Texel t of a map as (mean, mean square), whichever the encoding.
  std::array<double, 2> meanAndSquare(const float* map, size_t texel) const {
    const double m = map[texel * 2], second = map[texel * 2 + 1];
    return {m, half ? second * second + m * m : second};
  }
};

// A chunk the encoder writes verbatim after the known ones (extensions, tests of forward
// compatibility). `type` is four ASCII characters.
struct RawChunk {
  std::string type;
  bool required = false;
  std::vector<uint8_t> data;
};

struct ProbeFile {
  uint16_t version_major = kProbeFileVersionMajor;
  uint16_t version_minor = kProbeFileVersionMinor;
  ShWindow window = ShWindow::kNone;
  std::vector<std::array<float, 3>> positions;  // glTF world space, metres
  std::vector<ShRgb> radiance_sh;               // cd/m^2, linear Rec.709
  // Store the SH as IEEE half floats (chunk SHH0, half the size) instead of float32 (SHR0).
  // Decoding sets it from what the file holds; values then carry half precision.
  bool sh_half = false;
  std::vector<ProbeStats> stats;
  // Per-probe SH order and bands 4 and 6 (chunks SHX0 and SHN0, optional; probebake/sh_high.h).
  // Both empty: every probe is L2. Otherwise sized like positions; bands above a probe's order
  // are zero. Orders 0 and 1 (SHN0) store L2 like order 2.
  std::vector<uint8_t> sh_order;
  std::vector<ShHighRgb> sh_high;
  // Punctual lights seen from each probe, stored exactly (chunk PNC0, optional;
  // probebake/punctual.h): probe i's are lobes[lobe_begin[i] .. lobe_begin[i + 1]). Both empty:
  // none stored. Never with a window (header byte 31 = 1).
  std::vector<uint32_t> lobe_begin;
  std::vector<PunctualLobe> lobes;
  // The point and spot lights the lobes come from (chunk PNL0, optional, with PNC0): empty, or
  // lobe_source sized like lobes, each an index into punctual_sources or kNoPunctualSource.
  std::vector<PunctualSource> punctual_sources;
  std::vector<uint32_t> lobe_source;
  // Shadow maps of directional sources (chunk PSM0, optional, with PNL0): a reader takes such a
  // light's visibility at the point from its map instead of interpolating it.
  std::vector<ShadowMap> shadow_maps;
  Cells cells;
  Visibility visibility;
  // Provenance: UTF-8 "key=value\n" lines (tool version, settings, hashes). Never
  // timestamps, host names or absolute paths.
  std::string metadata;
  std::vector<RawChunk> extra_chunks;  // encoder only
};

// The bytes chunk PNC0 holds (0 when the file stores no punctual lobes).
inline size_t punctualChunkBytes(const ProbeFile& f) {
  return f.lobes.empty() ? 0 : 4 + 4 * f.lobe_begin.size() + 24 * f.lobes.size();
}

// The bytes chunk PNL0 holds (0 when the file names no lobe's light).
inline size_t punctualSourceChunkBytes(const ProbeFile& f) {
  return f.lobe_source.empty() ? 0 : 4 + 52 * f.punctual_sources.size() + 4 * f.lobe_source.size();
}

// The bytes chunk PSM0 holds (0 without shadow maps).
inline size_t shadowMapChunkBytes(const ProbeFile& f) {
  size_t n = f.shadow_maps.empty() ? 0 : 4;
  for (const auto& m : f.shadow_maps) n += 60 + 4 * m.depth.size();
  return n;
}

struct DecodeResult {
  bool ok = false;
  std::string error;  // "chunk SHR0 at offset 96: ..." when !ok
  ProbeFile file;
  std::vector<std::string> skipped_chunks;  // unknown optional chunks, by type
};

// Serialises `file`. The caller must pass consistent data (every per-probe array sized like
// positions); violations are reported as an empty result with `error` set.
std::vector<uint8_t> encodeProbeFile(const ProbeFile& file, std::string* error);

// What encodeProbeFile refuses in `file` (arrays that disagree), without encoding it; "" if none.
std::string probeFileStructureError(const ProbeFile& file);

// The first neighbour slot of `cells` that breaks CEL0's rule (SPEC §4: the cell it names holds
// the facet opposite the slot, is another cell, and names this one back exactly once), as
// "cell c neighbour j is cell n, ..."; "" when none does. Indices must be in range.
std::string cellsAdjacencyError(const Cells& cells);

// What decodeProbeFile would refuse among the values of `file` once written: a non-finite
// position, SH coefficient (float16 too, with sh_half), statistic, hull normal, higher band or
// depth moment (after VIS1's scale and float16), or a punctual lobe, light or shadow map out
// of range; "" when there is none. Safe on inconsistent arrays (the encoder refuses those).
// A writer checks this instead of decoding its own bytes.
std::string probeFileValueError(const ProbeFile& file);

// encodeProbeFile's bytes, handed to `sink` in pieces of at most 1 MiB as they are made, so that a
// file of any size is written without a copy of it in memory (each chunk is generated twice:
// once for its length and CRC, which the table before it holds). The sink returns false to
// stop. False with `error` set on inconsistent data (nothing passed on) or a refusing sink.
using ProbeFileSink = std::function<bool(const uint8_t* data, size_t size)>;
bool writeProbeFile(const ProbeFile& file, const ProbeFileSink& sink, std::string* error);

DecodeResult decodeProbeFile(const uint8_t* data, size_t size);

// The first check decodeProbeFile makes, on the first kProbeFileMagicSize bytes alone: empty
// when they are probes.bin's magic, else the error decodeProbeFile would give. Lets a reader
// refuse a file that is not a probe file before reading all of it.
constexpr size_t kProbeFileMagicSize = 8;
std::string probeFileMagicError(const uint8_t* data, size_t size);
// The same on the first kProbeFileHeadSize bytes (fewer in a shorter file) of a file of
// `file_size` bytes, and a file longer than its chunk table says it is (a probe file appended
// to, or padded to gigabytes) refused too, with decodeProbeFile's error: a reader checks this
// before it reads the rest.
constexpr size_t kProbeFileHeadSize = 65536;
std::string probeFileHeadError(const uint8_t* head, size_t n, uint64_t file_size);

// IEEE 754 binary16 conversions (round to nearest even; overflow to infinity).
uint16_t floatToHalf(float f);
float halfToFloat(uint16_t h);

// Four-character chunk type as printed in messages, e.g. "POS0".
std::string chunkTypeName(uint32_t type);

}  // namespace probebake
