// SPDX-License-Identifier: MIT
// probes.bin v1 encoder and hostile-input decoder. Layout: formats/SPEC.md.
#include "probebake/probe_file.h"

#include <cmath>
#include <cstring>
#include <algorithm>
#include <functional>
#include <map>

#include "probebake/crc32c.h"

namespace probebake {
namespace {

// A fuzzing build can turn checksum verification off so that mutated files reach the chunk
// parsers behind the checksums (scripts/fuzz.sh builds both ways). Never set in a release.
#ifdef PROBEBAKE_FUZZING_SKIP_CHECKSUMS
constexpr bool kVerifyChecksums = false;
#else
constexpr bool kVerifyChecksums = true;
#endif

constexpr uint8_t kMagic[8] = {0x89, 'P', 'R', 'B', '\r', '\n', 0x1A, '\n'};
constexpr uint32_t kHeaderSize = 64;
constexpr uint32_t kTableEntrySize = 32;
constexpr uint32_t kAlignment = 16;
constexpr uint32_t kChunkRequired = 1u << 0;

constexpr uint32_t fourcc(const char (&s)[5]) {
  return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
         uint32_t(uint8_t(s[3])) << 24;
}
constexpr uint32_t kChunkPositions = fourcc("POS0");
constexpr uint32_t kChunkRadianceSh = fourcc("SHR0");
constexpr uint32_t kChunkRadianceShHalf = fourcc("SHH0");
constexpr uint32_t kChunkStats = fourcc("PST0");
constexpr uint32_t kChunkCells = fourcc("CEL0");
constexpr uint32_t kChunkMetadata = fourcc("META");
constexpr uint32_t kChunkVisibility = fourcc("VIS0");
constexpr uint32_t kChunkVisibilityHalf = fourcc("VIS1");
constexpr uint32_t kChunkHull = fourcc("HUL0");
constexpr uint32_t kChunkShHigh = fourcc("SHX0");
constexpr uint32_t kChunkPunctual = fourcc("PNC0");
constexpr uint32_t kChunkPunctualSources = fourcc("PNL0");
constexpr uint32_t kChunkShadowMaps = fourcc("PSM0");
constexpr uint32_t kMaxShadowMapSide = 16384;
constexpr uint32_t kChunkShNeeded = fourcc("SHN0");
constexpr uint32_t kMaxVisibilityResolution = 64;

// Convention bytes at header offset 24 (SPEC.md §2). Every v1 file states them; a reader that
// finds other values refuses the file rather than guess.
constexpr uint8_t kConventions[7] = {
    1,  // space: glTF world (right-handed, +Y up, metres)
    2,  // SH order (L2, 9 coefficients)
    1,  // coefficient order: ACN, i = l(l+1)+m
    1,  // normalisation: orthonormal real SH, no Condon-Shortley phase
    1,  // quantity: radiance SH
    1,  // colour: linear Rec.709 RGB
    1,  // units: cd/m^2 (irradiance reconstructs in lux)
};

uint64_t alignUp(uint64_t v) { return (v + kAlignment - 1) / kAlignment * kAlignment; }

// Little-endian bytes into a buffer. With a sink, the buffer is handed on whenever it holds
// kFlushBytes, so a chunk of any size streams through a few MB; size() counts every byte.
class Writer {
 public:
  using Sink = std::function<void(const uint8_t*, size_t)>;
  Writer() = default;
  explicit Writer(Sink sink) : sink_(std::move(sink)) { bytes.reserve(kFlushBytes); }
  void u8(uint8_t v) {
    bytes.push_back(v);
    if (sink_ && bytes.size() >= kFlushBytes) flush();
  }
  void u16(uint16_t v) { for (int i = 0; i < 2; ++i) u8(uint8_t(v >> (8 * i))); }
  void u32(uint32_t v) { for (int i = 0; i < 4; ++i) u8(uint8_t(v >> (8 * i))); }
  void u64(uint64_t v) { for (int i = 0; i < 8; ++i) u8(uint8_t(v >> (8 * i))); }
  void i32(int32_t v) { u32(uint32_t(v)); }
  void f32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void raw(const std::vector<uint8_t>& b) { for (uint8_t v : b) u8(v); }
  uint64_t size() const { return flushed_ + bytes.size(); }
  void pad() { while (size() % kAlignment) u8(0); }
  void flush() {
    if (!sink_ || bytes.empty()) return;
    sink_(bytes.data(), bytes.size());
    flushed_ += bytes.size();
    bytes.clear();
  }
  void putU32At(size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + i] = uint8_t(v >> (8 * i));
  }
  void putU64At(size_t at, uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes[at + i] = uint8_t(v >> (8 * i));
  }
  std::vector<uint8_t> bytes;

 private:
  static constexpr size_t kFlushBytes = size_t(1) << 20;
  Sink sink_;
  uint64_t flushed_ = 0;
};

uint16_t getU16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }
uint32_t getU32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t getU64(const uint8_t* p) { return uint64_t(getU32(p)) | uint64_t(getU32(p + 4)) << 32; }
float getF32(const uint8_t* p) {
  const uint32_t u = getU32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

struct ChunkEntry {
  uint32_t type, flags;
  uint64_t offset, length;
  uint32_t crc;
};

std::string hex(uint32_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 7; i >= 0; --i) s += digits[(v >> (4 * i)) & 0xF];
  return s;
}

}  // namespace

uint16_t floatToHalf(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t exp = (x >> 23) & 0xFFu;
  uint32_t mant = x & 0x7FFFFFu;
  if (exp == 0xFF) return uint16_t(sign | 0x7C00u | (mant ? 0x200u : 0u));  // inf / nan
  const int e = int(exp) - 127 + 15;
  if (e >= 31) return uint16_t(sign | 0x7C00u);  // overflow
  if (e <= 0) {                                    // subnormal or zero
    if (e < -10) return uint16_t(sign);
    mant |= 0x800000u;
    const uint32_t shift = uint32_t(14 - e);
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) ++h;
    return uint16_t(sign | h);
  }
  uint32_t h = uint32_t(e) << 10 | mant >> 13;
  const uint32_t rem = mant & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;  // may carry into the exponent
  return uint16_t(sign | h);
}

float halfToFloat(uint16_t h) {
  const uint32_t sign = uint32_t(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu;
  uint32_t x;
  if (exp == 0) {
    if (mant == 0) {
      x = sign;
    } else {  // subnormal: normalise
      int e = -1;
      uint32_t m = mant;
      do {
        ++e;
        m <<= 1;
      } while (!(m & 0x400u));
      x = sign | uint32_t(127 - 15 - e) << 23 | (m & 0x3FFu) << 13;
    }
  } else if (exp == 31) {
    x = sign | 0x7F800000u | mant << 13;
  } else {
    x = sign | (exp + 127 - 15) << 23 | mant << 13;
  }
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

std::string chunkTypeName(uint32_t type) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = char((type >> (8 * i)) & 0xFF);
    if (c < 0x20 || c > 0x7E) return hex(type);
    s += c;
  }
  return s;
}

bool isPowerOfTwo(float s) {
  int e = 0;
  return std::isfinite(s) && s > 0 && std::frexp(s, &e) == 0.5f;
}

// VIS1's map index: each probe's map in probe order (0, 1, 2, ... among the probes that have
// one, kNoVisibilityMap for the rest) and every map used. Empty map_of: one map per probe.
std::string checkMapIndex(const std::vector<uint32_t>& map_of, size_t probes, size_t maps) {
  if (map_of.empty()) return maps == probes ? "" : "visibility maps do not match the probes";
  if (map_of.size() != probes) return "visibility map index does not match the probes";
  uint32_t next = 0;
  for (size_t i = 0; i < probes; ++i) {
    if (map_of[i] == kNoVisibilityMap) continue;
    if (map_of[i] != next)
      return "probe " + std::to_string(i) + " reads map " + std::to_string(map_of[i]) +
             ", expected " + std::to_string(next) + " (maps in probe order)";
    ++next;
  }
  if (next != maps)
    return std::to_string(maps) + " maps stored but " + std::to_string(next) + " read";
  return "";
}

std::string cellsAdjacencyError(const Cells& cells) {
  const uint32_t dim = cells.dimension;
  for (size_t c = 0; c < cells.vertices.size() && dim > 0; ++c) {
    const auto& v = cells.vertices[c];
    for (uint32_t j = 0; j <= dim; ++j) {
      const int32_t nb = cells.neighbours[c][j];
      if (nb < 0) continue;
      const auto& w = cells.vertices[size_t(nb)];
      uint32_t shared = 0, back = 0;
      for (uint32_t k = 0; k <= dim; ++k) {
        back += cells.neighbours[size_t(nb)][k] == int32_t(c);
        for (uint32_t m = 0; m <= dim; ++m) shared += m != j && v[m] == w[k];
      }
      if (size_t(nb) == c || shared != dim || back != 1)
        return "cell " + std::to_string(c) + " neighbour " + std::to_string(j) + " is cell " +
               std::to_string(nb) + ", which does not share that facet with it";
    }
  }
  return "";
}

namespace {

// CEL0's invariants beyond its indices (SPEC §4): tetrahedra positively oriented, computed in
// double from the stored positions as the writer does, and the neighbours' facets
// (cellsAdjacencyError). "" when they hold.
std::string cellsShapeError(const ProbeFile& f) {
  const Cells& cells = f.cells;
  auto at = [&](uint32_t v, int k) { return double(f.positions[v][size_t(k)]); };
  for (size_t c = 0; c < cells.vertices.size() && cells.dimension == 3; ++c) {
    const auto& v = cells.vertices[c];
    double e[3][3];
    for (int k = 1; k <= 3; ++k)
      for (int a = 0; a < 3; ++a) e[k - 1][a] = at(v[size_t(k)], a) - at(v[0], a);
    const double vol = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                       e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                       e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    if (!(vol > 0)) return "cell " + std::to_string(c) + " is not positively oriented";
  }
  return cellsAdjacencyError(cells);
}

}  // namespace

// A probe's statistics as the reader takes them (chunk PST0): known flags, finite values, and
// a window only in a file that has one.
bool statsValid(const ProbeStats& ps, ShWindow window) {
  const bool window_ok = std::isfinite(ps.window) && ps.window >= 0 &&
                         (window != ShWindow::kNone || ps.window == 0);
  return (ps.flags & ~kKnownProbeFlags) == 0 && window_ok && std::isfinite(ps.irradiance_error) &&
         ps.irradiance_error >= 0 && std::isfinite(ps.offset[0] + ps.offset[1] + ps.offset[2]);
}

// The punctual lobes' invariants (chunk PNC0); "" when they hold. The writer checks the
// structure only: values beyond float range (from a scene's inputs) are written, and refused
// by the reader, as non-finite SH are.
std::string checkLobes(const ProbeFile& f, size_t probes, bool values) {
  if (f.lobe_begin.size() != probes + 1) return "punctual lobe index does not match the probes";
  if (f.lobe_begin[0] != 0 || f.lobe_begin[probes] != f.lobes.size())
    return "punctual lobe index does not span the lobes";
  for (size_t i = 0; i < probes; ++i)
    if (f.lobe_begin[i + 1] < f.lobe_begin[i])
      return "probe " + std::to_string(i) + "'s punctual lobes end before they begin";
  if (!f.lobes.empty() && f.window != ShWindow::kNone)
    return "punctual lobes with a window (the window would not apply to them)";
  for (size_t k = 0; values && k < f.lobes.size(); ++k) {
    const auto& d = f.lobes[k].direction;
    const double len = double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2];
    if (!(std::abs(len - 1.0) < 1e-4)) return "punctual lobe " + std::to_string(k) + ": direction is not unit";
    for (float e : f.lobes[k].illuminance)
      if (!std::isfinite(e) || e < 0)
        return "punctual lobe " + std::to_string(k) + ": illuminance is negative or not finite";
  }
  return "";
}

// The lobes' lights' invariants (chunk PNL0); "" when they hold.
std::string checkSources(const ProbeFile& f, bool values) {
  if (f.lobe_source.empty()) {
    if (!f.punctual_sources.empty()) return "punctual lights without lobes that name them";
    return "";
  }
  if (f.lobe_source.size() != f.lobes.size()) return "lobe lights do not match the lobes";
  for (size_t k = 0; k < f.lobe_source.size(); ++k)
    if (f.lobe_source[k] != kNoPunctualSource && f.lobe_source[k] >= f.punctual_sources.size())
      return "lobe " + std::to_string(k) + " names light " + std::to_string(f.lobe_source[k]) +
             " of " + std::to_string(f.punctual_sources.size());
  for (size_t k = 0; k < f.punctual_sources.size(); ++k) {
    const PunctualSource& l = f.punctual_sources[k];
    const std::string at = "punctual light " + std::to_string(k) + ": ";
    if (l.type > 2)
      return at + "type " + std::to_string(l.type) + " (expected 0 point, 1 spot or 2 directional)";
    if (!values) continue;
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(l.position[size_t(a)]) || !std::isfinite(l.direction[size_t(a)]))
        return at + "position or direction not finite";
    for (float e : l.intensity)
      if (!std::isfinite(e) || e < 0) return at + "intensity is negative or not finite";
    const double len = double(l.direction[0]) * l.direction[0] + double(l.direction[1]) * l.direction[1] +
                       double(l.direction[2]) * l.direction[2];
    if (l.type != 0 && !(std::abs(len - 1.0) < 1e-4)) return at + "direction is not unit";
    if (!(l.cos_outer >= -1.0f && l.cos_inner <= 1.0f && l.cos_outer < l.cos_inner))
      return at + "spot cone is not -1 <= cos_outer < cos_inner <= 1";
    if (!(l.range >= 0) || !std::isfinite(l.range)) return at + "range is negative or not finite";
  }
  return "";
}

// The shadow maps' invariants (chunk PSM0); "" when they hold.
std::string checkShadowMaps(const ProbeFile& f, bool values) {
  if (!f.shadow_maps.empty() && f.punctual_sources.empty()) return "shadow maps without punctual lights";
  for (size_t k = 0; k < f.shadow_maps.size(); ++k) {
    const ShadowMap& m = f.shadow_maps[k];
    const std::string at = "shadow map " + std::to_string(k) + ": ";
    if (m.source >= f.punctual_sources.size() || f.punctual_sources[m.source].type != 2)
      return at + "light " + std::to_string(m.source) + " is not a directional light of the file";
    for (size_t j = 0; j < k; ++j)
      if (f.shadow_maps[j].source == m.source) return at + "a second map of light " + std::to_string(m.source);
    if (m.width == 0 || m.height == 0 || m.width > kMaxShadowMapSide || m.height > kMaxShadowMapSide)
      return at + "size " + std::to_string(m.width) + " x " + std::to_string(m.height) +
             " (expected 1 to " + std::to_string(kMaxShadowMapSide) + " a side)";
    if (m.depth.size() != size_t(m.width) * m.height) return at + "depths do not match its size";
    if (!values) continue;
    double len = 0;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(m.origin[size_t(a)]) || !std::isfinite(m.u[size_t(a)]) || !std::isfinite(m.v[size_t(a)]))
        return at + "origin or axes not finite";
      len += double(m.direction[size_t(a)]) * m.direction[size_t(a)];
    }
    if (!(std::abs(len - 1.0) < 1e-4)) return at + "direction is not unit";
    for (float d : m.depth)
      if (!(d >= 0) || std::isinf(d)) return at + "a depth is negative or not finite";
  }
  return "";
}

// Chunk PSM0 into f->shadow_maps (after PNL0).
std::string readShadowMaps(const uint8_t* data, const ChunkEntry& c, ProbeFile* f) {
  const std::string where = "chunk PSM0 at offset " + std::to_string(c.offset);
  if (f->punctual_sources.empty()) return where + ": without chunk PNL0's lights";
  if (c.length < 4) return where + ": shorter than its 4-byte count";
  const uint8_t* p = data + c.offset;
  const uint64_t count = getU32(p);
  uint64_t at = 4;
  if (count > f->punctual_sources.size()) return where + ": " + std::to_string(count) + " maps for " +
                                                 std::to_string(f->punctual_sources.size()) + " lights";
  f->shadow_maps.resize(size_t(count));
  for (uint64_t k = 0; k < count; ++k) {
    if (c.length < at + 60) return where + ": map " + std::to_string(k) + " runs past the chunk";
    ShadowMap& m = f->shadow_maps[size_t(k)];
    const uint8_t* q = p + at;
    m.source = getU32(q);
    m.width = getU32(q + 4);
    m.height = getU32(q + 8);
    for (int a = 0; a < 3; ++a) {
      m.origin[size_t(a)] = getF32(q + 12 + 4 * a);
      m.u[size_t(a)] = getF32(q + 24 + 4 * a);
      m.v[size_t(a)] = getF32(q + 36 + 4 * a);
      m.direction[size_t(a)] = getF32(q + 48 + 4 * a);
    }
    if (m.width > kMaxShadowMapSide || m.height > kMaxShadowMapSide)
      return where + ": map " + std::to_string(k) + " of " + std::to_string(m.width) + " x " +
             std::to_string(m.height) + " texels (at most " + std::to_string(kMaxShadowMapSide) + " a side)";
    const uint64_t texels = uint64_t(m.width) * m.height;
    if (c.length < at + 60 + 4 * texels) return where + ": map " + std::to_string(k) + " runs past the chunk";
    m.depth.resize(size_t(texels));
    for (uint64_t i = 0; i < texels; ++i) m.depth[size_t(i)] = getF32(q + 60 + 4 * i);
    at += 60 + 4 * texels;
  }
  if (at != c.length) return where + ": length " + std::to_string(c.length) + ", expected " + std::to_string(at);
  if (const std::string e = checkShadowMaps(*f, true); !e.empty()) return where + ": " + e;
  return "";
}

// Chunk PNL0 into f->punctual_sources and f->lobe_source (after PNC0).
std::string readPunctualSources(const uint8_t* data, const ChunkEntry& c, ProbeFile* f) {
  const std::string where = "chunk PNL0 at offset " + std::to_string(c.offset);
  if (f->lobes.empty()) return where + ": without chunk PNC0's lobes";
  if (c.length < 4) return where + ": shorter than its 4-byte count";
  const uint8_t* p = data + c.offset;
  const uint64_t count = getU32(p);
  const uint64_t want = 4 + 52 * count + 4 * uint64_t(f->lobes.size());
  if (c.length != want)
    return where + ": length " + std::to_string(c.length) + ", expected " + std::to_string(want);
  f->punctual_sources.resize(size_t(count));
  for (uint64_t k = 0; k < count; ++k) {
    const uint8_t* q = p + 4 + 52 * k;
    PunctualSource& l = f->punctual_sources[size_t(k)];
    l.type = getU32(q);
    for (int a = 0; a < 3; ++a) {
      l.position[size_t(a)] = getF32(q + 4 + 4 * a);
      l.intensity[size_t(a)] = getF32(q + 16 + 4 * a);
      l.direction[size_t(a)] = getF32(q + 28 + 4 * a);
    }
    l.cos_inner = getF32(q + 40);
    l.cos_outer = getF32(q + 44);
    l.range = getF32(q + 48);
  }
  f->lobe_source.resize(f->lobes.size());
  for (size_t k = 0; k < f->lobes.size(); ++k) f->lobe_source[k] = getU32(p + 4 + 52 * count + 4 * k);
  if (const std::string e = checkSources(*f, true); !e.empty()) return where + ": " + e;
  return "";
}

// Chunk PNC0 into f->lobe_begin and f->lobes; the error, or "" when it is valid.
std::string readPunctual(const uint8_t* data, const ChunkEntry& c, uint64_t probe_count, ProbeFile* f) {
  const std::string where = "chunk PNC0 at offset " + std::to_string(c.offset);
  if (c.length < 4) return where + ": shorter than its 4-byte count";
  const uint8_t* p = data + c.offset;
  const uint64_t count = getU32(p);
  const uint64_t want = 4 + 4 * (probe_count + 1) + 24 * count;
  if (c.length != want)
    return where + ": length " + std::to_string(c.length) + ", expected " + std::to_string(want);
  f->lobe_begin.resize(size_t(probe_count + 1));
  for (uint64_t i = 0; i <= probe_count; ++i) f->lobe_begin[size_t(i)] = getU32(p + 4 + 4 * i);
  f->lobes.resize(size_t(count));
  const uint8_t* l = p + 4 + 4 * (probe_count + 1);
  for (uint64_t k = 0; k < count; ++k)
    for (int j = 0; j < 3; ++j) {
      f->lobes[size_t(k)].direction[size_t(j)] = getF32(l + 24 * k + 4 * j);
      f->lobes[size_t(k)].illuminance[size_t(j)] = getF32(l + 24 * k + 12 + 4 * j);
    }
  if (const std::string e = checkLobes(*f, size_t(probe_count), true); !e.empty()) return where + ": " + e;
  return "";
}

// Chunk VIS1 into f->visibility; the error, or "" when it is valid.
std::string readVisibilityHalf(const uint8_t* data, const ChunkEntry& c, uint64_t probe_count,
                               ProbeFile* f) {
  const std::string where = "chunk VIS1 at offset " + std::to_string(c.offset);
  if (c.length < 12) return where + ": shorter than its 12-byte head";
  const uint8_t* p = data + c.offset;
  const uint32_t res = getU32(p), maps = getU32(p + 8);
  const float scale = getF32(p + 4);
  if (res == 0 || res > kMaxVisibilityResolution)
    return where + ": resolution " + std::to_string(res) + " (expected 1.." +
           std::to_string(kMaxVisibilityResolution) + ")";
  if (!isPowerOfTwo(scale)) return where + ": scale is not a positive power of two";
  if (maps > probe_count) return where + ": " + std::to_string(maps) + " maps for " +
                                 std::to_string(probe_count) + " probes";
  const uint64_t halves = uint64_t(maps) * res * res * 2;
  const uint64_t want = 12 + probe_count * 4 + halves * 2;
  if (c.length != want)
    return where + ": length " + std::to_string(c.length) + ", expected " + std::to_string(want);
  Visibility& v = f->visibility;
  v = Visibility{};
  v.resolution = res;
  v.half = true;
  v.scale = scale;
  v.map_of.resize(size_t(probe_count));
  for (uint64_t i = 0; i < probe_count; ++i) v.map_of[size_t(i)] = getU32(p + 12 + i * 4);
  if (const std::string e = checkMapIndex(v.map_of, size_t(probe_count), maps); !e.empty())
    return where + ": " + e;
  v.moments.resize(size_t(halves));
  const uint8_t* h = p + 12 + probe_count * 4;
  for (uint64_t i = 0; i < halves; ++i) {
    const float x = halfToFloat(getU16(h + i * 2)) * scale;  // finite after the scale too
    if (!std::isfinite(x) || x < 0)
      return where + ": value " + std::to_string(i) + " is negative or not finite";
    v.moments[size_t(i)] = x;
  }
  return "";
}

// Chunk SHN0 (after SHX0, if any) into f->sh_order: each probe's needed order, 0 or 1 only
// where SHX0 stores L2; the error, or "" when it is valid.
std::string readShNeeded(const uint8_t* data, const ChunkEntry& c, uint64_t probe_count, ProbeFile* f) {
  const std::string where = "chunk SHN0 at offset " + std::to_string(c.offset);
  const uint64_t want = (probe_count + 3) / 4 * 4;
  if (c.length != want)
    return where + ": length " + std::to_string(c.length) + ", expected " + std::to_string(want);
  if (f->sh_order.empty()) {
    f->sh_order.assign(size_t(probe_count), kShOrderL2);
    f->sh_high.assign(size_t(probe_count), ShHighRgb{});
  }
  for (uint64_t i = 0; i < probe_count; ++i) {
    const uint8_t o = data[c.offset + i], stored = f->sh_order[size_t(i)];
    if (!isShOrder(o) || (o < kShOrderL2 ? stored != kShOrderL2 : o != stored))
      return where + ": probe " + std::to_string(i) + " needs SH order " + std::to_string(int(o)) +
             " but stores order " + std::to_string(int(stored));
    f->sh_order[size_t(i)] = o;
  }
  for (uint64_t b = c.offset + probe_count; b < c.offset + want; ++b)
    if (data[b] != 0) return where + ": non-zero padding";
  return "";
}

// Chunk SHX0 into f->sh_order and f->sh_high; the error, or "" when it is valid.
// Floats SHX0 stores for a probe of SH order `order`.
int highFloats(uint8_t order) { return shHighCoefficientsOf(order) * kShChannels; }

std::string readShHigh(const uint8_t* data, const ChunkEntry& c, uint64_t probe_count, ProbeFile* f) {
  const std::string where = "chunk SHX0 at offset " + std::to_string(c.offset);
  const uint64_t orders_end = (probe_count + 3) / 4 * 4;
  if (c.length < orders_end)
    return where + ": length " + std::to_string(c.length) + ", shorter than its " +
                std::to_string(orders_end) + " bytes of orders";
  f->sh_order.resize(size_t(probe_count));
  f->sh_high.assign(size_t(probe_count), ShHighRgb{});
  uint64_t floats = 0;
  for (uint64_t i = 0; i < probe_count; ++i) {
    const uint8_t o = data[c.offset + i];
    if (o != kShOrderL2 && o != kShOrder4 && o != kShOrder6)
      return where + ": probe " + std::to_string(i) + " has SH order " + std::to_string(o) +
                  " (expected 2, 4 or 6)";
    f->sh_order[size_t(i)] = o;
    floats += uint64_t(highFloats(o));
  }
  if (c.length != orders_end + floats * 4)
    return where + ": length " + std::to_string(c.length) + ", expected " +
                std::to_string(orders_end + floats * 4) + " for its probes' orders";
  const uint8_t* at = data + c.offset + orders_end;
  for (uint64_t i = 0; i < probe_count; ++i) {
    for (int k = 0; k < highFloats(f->sh_order[size_t(i)]); ++k, at += 4) {
      const float v = getF32(at);
      if (!std::isfinite(v))
        return where + ": probe " + std::to_string(i) + " coefficient " + std::to_string(k) +
                    " is not finite";
      f->sh_high[size_t(i)][size_t(k)] = v;
    }
  }
  return "";
}

namespace {

// A chunk: its type and flags, and what writes its bytes (called once to measure, once to write).
struct ChunkWriter {
  uint32_t type, flags;
  std::function<void(Writer&)> emit;
};

// The chunks `f` stores, in file order, after checking that its arrays agree; "" or the error.
std::string chunksOf(const ProbeFile& f, std::vector<ChunkWriter>* chunks) {
  const size_t n = f.positions.size();
  if (f.radiance_sh.size() != n || f.stats.size() != n)
    return "per-probe arrays differ in length (positions " + std::to_string(n) + ", sh " +
           std::to_string(f.radiance_sh.size()) + ", stats " + std::to_string(f.stats.size()) + ")";
  if (f.cells.vertices.size() != f.cells.neighbours.size())
    return "cell vertex and neighbour arrays differ in length";
  if (n > 0xFFFFFFFEu || f.cells.vertices.size() > 0x0FFFFFFFu) return "too many probes";

  chunks->push_back({kChunkPositions, kChunkRequired, [&f](Writer& w) {
                       for (const auto& p : f.positions) for (float v : p) w.f32(v);
                     }});
  if (f.sh_half)
    chunks->push_back({kChunkRadianceShHalf, kChunkRequired, [&f](Writer& w) {
                         for (const auto& sh : f.radiance_sh) for (float v : sh) w.u16(floatToHalf(v));
                       }});
  else
    chunks->push_back({kChunkRadianceSh, kChunkRequired, [&f](Writer& w) {
                         for (const auto& sh : f.radiance_sh) for (float v : sh) w.f32(v);
                       }});
  chunks->push_back({kChunkStats, kChunkRequired, [&f](Writer& w) {
                       for (const auto& s : f.stats) {
                         w.u32(s.flags);
                         w.u32(s.samples);
                         w.f32(s.irradiance_error);
                         for (float v : s.offset) w.f32(v);
                         w.f32(s.window);
                         w.u32(0);
                       }
                     }});
  chunks->push_back({kChunkCells, kChunkRequired, [&f](Writer& w) {
                       w.u32(f.cells.dimension);
                       w.u32(uint32_t(f.cells.vertices.size()));
                       for (const auto& v : f.cells.vertices) for (uint32_t i : v) w.u32(i);
                       for (const auto& nb : f.cells.neighbours) for (int32_t i : nb) w.i32(i);
                     }});
  chunks->push_back({kChunkMetadata, 0, [&f](Writer& w) {
                       for (char ch : f.metadata) w.u8(uint8_t(ch));
                     }});
  if (!f.cells.hull.vertices.empty()) {
    const HullCells& h = f.cells.hull;
    if (h.neighbours.size() != h.vertices.size() || h.inner.size() != h.vertices.size() ||
        h.normals.size() != n)
      return "hull cell arrays differ in length";
    chunks->push_back({kChunkHull, 0, [&h](Writer& w) {
                         w.u32(uint32_t(h.vertices.size()));
                         for (const auto& v : h.vertices) for (uint32_t i : v) w.u32(i);
                         for (const auto& nb : h.neighbours) for (int32_t i : nb) w.i32(i);
                         for (int32_t i : h.inner) w.i32(i);
                         for (const auto& nv : h.normals) for (float v : nv) w.f32(v);
                       }});
  }
  if (!f.sh_order.empty() || !f.sh_high.empty()) {
    if (f.sh_order.size() != n || f.sh_high.size() != n)
      return "SH orders or higher bands do not match the probes";
    bool high = false, low = false;
    for (uint8_t o : f.sh_order) {
      if (!isShOrder(o)) return "SH order " + std::to_string(o) + " (expected 0, 1, 2, 4 or 6)";
      high = high || o > kShOrderL2;
      low = low || o < kShOrderL2;
    }
    if (high)  // SHX0 holds the stored bands: orders 0 and 1 store L2 (SHN0 says the rest)
      chunks->push_back({kChunkShHigh, 0, [&f, n](Writer& w) {
                           for (uint8_t o : f.sh_order) w.u8(std::max(o, kShOrderL2));
                           while (w.size() % 4) w.u8(0);
                           for (size_t i = 0; i < n; ++i)
                             for (int k = 0; k < highFloats(f.sh_order[i]); ++k)
                               w.f32(f.sh_high[i][size_t(k)]);
                         }});
    if (low)
      chunks->push_back({kChunkShNeeded, 0, [&f](Writer& w) {
                           for (uint8_t o : f.sh_order) w.u8(o);
                           while (w.size() % 4) w.u8(0);
                         }});
  }
  if (f.visibility.resolution > 0) {
    const Visibility& v = f.visibility;
    if (v.resolution > kMaxVisibilityResolution || v.moments.size() % v.floatsPerMap() != 0)
      return "visibility moments do not match the resolution";
    if (!v.half) {
      if (v.moments.size() != n * v.floatsPerMap() || !v.map_of.empty())
        return "visibility chunk VIS0 needs one map per probe";
      chunks->push_back({kChunkVisibility, 0, [&v](Writer& w) {
                           w.u32(v.resolution);
                           for (float x : v.moments) w.f32(x);
                         }});
    } else {
      if (const std::string e = checkMapIndex(v.map_of, n, v.maps()); !e.empty()) return e;
      if (!isPowerOfTwo(v.scale)) return "visibility scale is not a power of two";
      chunks->push_back({kChunkVisibilityHalf, 0, [&v, n](Writer& w) {
                           w.u32(v.resolution);
                           w.f32(v.scale);
                           w.u32(uint32_t(v.maps()));
                           for (size_t i = 0; i < n; ++i)
                             w.u32(v.map_of.empty() ? uint32_t(i) : v.map_of[i]);
                           for (float x : v.moments) w.u16(floatToHalf(x / v.scale));
                         }});
    }
  }
  if (!f.lobe_begin.empty() || !f.lobes.empty()) {
    if (const std::string e = checkLobes(f, n, false); !e.empty()) return e;
    if (!f.lobes.empty())
      chunks->push_back({kChunkPunctual, 0, [&f](Writer& w) {
                           w.u32(uint32_t(f.lobes.size()));
                           for (uint32_t b : f.lobe_begin) w.u32(b);
                           for (const auto& l : f.lobes) {
                             for (float v : l.direction) w.f32(v);
                             for (float v : l.illuminance) w.f32(v);
                           }
                         }});
  }
  if (const std::string e = checkSources(f, false); !e.empty()) return e;
  if (!f.lobe_source.empty())
    chunks->push_back({kChunkPunctualSources, 0, [&f](Writer& w) {
                         w.u32(uint32_t(f.punctual_sources.size()));
                         for (const auto& l : f.punctual_sources) {
                           w.u32(l.type);
                           for (float v : l.position) w.f32(v);
                           for (float v : l.intensity) w.f32(v);
                           for (float v : l.direction) w.f32(v);
                           w.f32(l.cos_inner);
                           w.f32(l.cos_outer);
                           w.f32(l.range);
                         }
                         for (uint32_t k : f.lobe_source) w.u32(k);
                       }});
  if (const std::string e = checkShadowMaps(f, false); !e.empty()) return e;
  if (!f.shadow_maps.empty())
    chunks->push_back({kChunkShadowMaps, 0, [&f](Writer& w) {
                         w.u32(uint32_t(f.shadow_maps.size()));
                         for (const auto& m : f.shadow_maps) {
                           w.u32(m.source);
                           w.u32(m.width);
                           w.u32(m.height);
                           for (const auto* v : {&m.origin, &m.u, &m.v, &m.direction})
                             for (float x : *v) w.f32(x);
                           for (float d : m.depth) w.f32(d);
                         }
                       }});
  for (const auto& extra : f.extra_chunks) {
    if (extra.type.size() != 4) return "extra chunk type '" + extra.type + "' is not 4 characters";
    chunks->push_back({uint32_t(uint8_t(extra.type[0])) | uint32_t(uint8_t(extra.type[1])) << 8 |
                           uint32_t(uint8_t(extra.type[2])) << 16 |
                           uint32_t(uint8_t(extra.type[3])) << 24,
                       extra.required ? kChunkRequired : 0u,
                       [&extra](Writer& w) { w.raw(extra.data); }});
  }
  return "";
}

}  // namespace

std::string probeFileStructureError(const ProbeFile& f) {
  std::vector<ChunkWriter> chunks;
  return chunksOf(f, &chunks);
}

std::string probeFileValueError(const ProbeFile& f) {
  const auto finite3 = [](const std::array<float, 3>& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  };
  for (size_t p = 0; p < f.positions.size(); ++p)
    if (!finite3(f.positions[p])) return "probe " + std::to_string(p) + " has a non-finite position";
  for (size_t p = 0; p < f.radiance_sh.size(); ++p)
    for (int k = 0; k < kShFloats; ++k) {
      const float v = f.radiance_sh[p][size_t(k)];
      if (!std::isfinite(f.sh_half ? halfToFloat(floatToHalf(v)) : v))
        return "probe " + std::to_string(p) + " SH coefficient " + std::to_string(k) +
               (f.sh_half ? " is not finite in float16" : " is not finite");
    }
  for (size_t p = 0; p < f.stats.size(); ++p)
    if (!statsValid(f.stats[p], f.window)) return "probe " + std::to_string(p) + " has invalid statistics";
  for (size_t p = 0; p < f.cells.hull.normals.size(); ++p)
    if (!finite3(f.cells.hull.normals[p])) return "hull normal of probe " + std::to_string(p) + " is not finite";
  const bool writes_high = std::any_of(f.sh_order.begin(), f.sh_order.end(),
                                       [](uint8_t o) { return o > kShOrderL2; });
  for (size_t p = 0; writes_high && p < f.sh_high.size() && p < f.sh_order.size(); ++p)
    for (int k = 0; k < highFloats(f.sh_order[p]); ++k)
      if (!std::isfinite(f.sh_high[p][size_t(k)]))
        return "probe " + std::to_string(p) + " higher-band coefficient " + std::to_string(k) + " is not finite";
  const Visibility& v = f.visibility;
  if (v.resolution > 0)
    for (size_t i = 0; i < v.moments.size(); ++i) {
      const float x = v.half ? halfToFloat(floatToHalf(v.moments[i] / v.scale)) : v.moments[i];
      if (!std::isfinite(x) || x < 0)
        return "depth moment " + std::to_string(i) + " is negative or not finite" +
               (v.half ? " in float16" : "");
    }
  if (!f.lobes.empty())
    if (const std::string e = checkLobes(f, f.positions.size(), true); !e.empty()) return e;
  if (const std::string e = checkSources(f, true); !e.empty()) return e;
  if (const std::string e = checkShadowMaps(f, true); !e.empty()) return e;
  return "";
}

bool writeProbeFile(const ProbeFile& f, const ProbeFileSink& sink, std::string* error) {
  std::vector<ChunkWriter> chunks;
  if (const std::string e = chunksOf(f, &chunks); !e.empty()) {
    if (error) *error = e;
    return false;
  }
  // First pass: each chunk's length and CRC, for the table that precedes the data.
  std::vector<std::pair<uint64_t, uint32_t>> measured;
  for (const auto& c : chunks) {
    uint32_t crc = 0;
    Writer m([&crc](const uint8_t* data, size_t size) { crc = crc32c(data, size, crc); });
    c.emit(m);
    m.flush();
    measured.emplace_back(m.size(), crc);
  }
  Writer w;
  for (uint8_t b : kMagic) w.u8(b);
  w.u16(f.version_major);
  w.u16(f.version_minor);
  w.u32(kHeaderSize);
  w.u32(uint32_t(chunks.size()));
  w.u32(uint32_t(f.positions.size()));
  for (uint8_t b : kConventions) w.u8(b);
  w.u8(uint8_t(f.window));
  w.u32(0);  // flags
  const size_t table_crc_at = w.bytes.size();
  w.u32(0);  // table CRC, patched below
  while (w.bytes.size() < kHeaderSize - 4) w.u8(0);
  const size_t header_crc_at = w.bytes.size();
  w.u32(0);
  const size_t table_at = w.bytes.size();
  uint64_t offset = alignUp(table_at + chunks.size() * kTableEntrySize);
  for (size_t i = 0; i < chunks.size(); ++i) {
    w.u32(chunks[i].type);
    w.u32(chunks[i].flags);
    w.u64(offset);
    w.u64(measured[i].first);
    w.u32(measured[i].second);
    w.u32(0);
    offset = alignUp(offset + measured[i].first);
  }
  w.pad();
  w.putU32At(table_crc_at, crc32c(w.bytes.data() + table_at, chunks.size() * kTableEntrySize));
  w.putU32At(header_crc_at, crc32c(w.bytes.data(), header_crc_at));
  // Second pass: the header and table, then each chunk streamed to the sink, padded.
  bool ok = sink(w.bytes.data(), w.bytes.size());
  uint64_t written = w.bytes.size();
  for (size_t i = 0; i < chunks.size() && ok; ++i) {
    Writer out([&](const uint8_t* data, size_t size) { ok = ok && sink(data, size); });
    chunks[i].emit(out);
    if (out.size() != measured[i].first) {  // the file changed between the passes
      if (error) *error = "chunk " + chunkTypeName(chunks[i].type) + " changed while written";
      return false;
    }
    while ((written + out.size()) % kAlignment) out.u8(0);
    out.flush();
    written += out.size();
  }
  if (!ok && error) *error = "the sink refused the bytes";
  return ok;
}

std::vector<uint8_t> encodeProbeFile(const ProbeFile& f, std::string* error) {
  std::vector<uint8_t> bytes;
  const bool ok = writeProbeFile(f, [&bytes](const uint8_t* data, size_t size) {
    bytes.insert(bytes.end(), data, data + size);
    return true;
  }, error);
  if (!ok) bytes.clear();
  return bytes;
}

std::string probeFileMagicError(const uint8_t* data, size_t size) {
  if (size < kProbeFileMagicSize || data == nullptr)
    return "header: file is " + std::to_string(size) + " bytes, a header needs " +
           std::to_string(kHeaderSize);
  if (std::memcmp(data, kMagic, kProbeFileMagicSize) == 0) return {};
  if (data[0] == 0x89 && data[1] == 'P' && data[2] == 'R' && data[3] == 'B')
    return "header offset 4: magic line-ending bytes changed (expected 0d 0a 1a 0a): "
           "the file went through a text-mode transfer";
  return "header offset 0: not a probes.bin file (magic mismatch)";
}

std::string probeFileHeadError(const uint8_t* head, size_t n, uint64_t file_size) {
  if (const std::string magic = probeFileMagicError(head, n); !magic.empty()) return magic;
  if (n < kHeaderSize) return {};
  const uint32_t header_size = getU32(head + 12), chunk_count = getU32(head + 16);
  if (header_size < kHeaderSize || header_size % 4 != 0 || header_size > n) return {};
  const uint64_t table_end = uint64_t(header_size) + uint64_t(chunk_count) * kTableEntrySize;
  // Only a header and table that hold (fit in the head, checksums right) say where the file
  // ends; any other fault is decodeProbeFile's to name.
  if (table_end > n || (kVerifyChecksums && (crc32c(head, header_size - 4) != getU32(head + header_size - 4) ||
                                             crc32c(head + header_size, size_t(table_end - header_size)) !=
                                                 getU32(head + 36))))
    return {};
  uint64_t cursor = alignUp(table_end);
  for (uint32_t i = 0; i < chunk_count; ++i) {
    const uint8_t* e = head + header_size + size_t(i) * kTableEntrySize;
    const uint64_t offset = getU64(e + 8), length = getU64(e + 16);
    if (offset != cursor || length > UINT64_MAX - offset - kAlignment) return {};
    cursor = alignUp(offset + length);
  }
  if (file_size > cursor)
    return "file is " + std::to_string(file_size) + " bytes but its chunks end at " + std::to_string(cursor);
  return {};
}

DecodeResult decodeProbeFile(const uint8_t* data, size_t size) {
  DecodeResult r;
  auto fail = [&](const std::string& m) {
    r.ok = false;
    r.error = m;
    r.file = ProbeFile{};
    return r;
  };
  if (data == nullptr && size != 0) return fail("no data");
  if (size < kHeaderSize)
    return fail("header: file is " + std::to_string(size) + " bytes, a header needs " +
                std::to_string(kHeaderSize));
  if (const std::string magic = probeFileMagicError(data, size); !magic.empty()) return fail(magic);
  const uint16_t major = getU16(data + 8), minor = getU16(data + 10);
  if (major != kProbeFileVersionMajor)
    return fail("header offset 8: version " + std::to_string(major) + "." +
                std::to_string(minor) + " is not readable by this reader (reads " +
                std::to_string(kProbeFileVersionMajor) + ".x)");
  const uint32_t header_size = getU32(data + 12);
  if (header_size < kHeaderSize || header_size % 4 != 0 || header_size > size)
    return fail("header offset 12: header size " + std::to_string(header_size) +
                " invalid (expected a multiple of 4, at least 64, within the " +
                std::to_string(size) + "-byte file)");
  const uint32_t header_crc = getU32(data + header_size - 4);
  if (kVerifyChecksums && crc32c(data, header_size - 4) != header_crc)
    return fail("header: checksum mismatch (stored " + hex(header_crc) + ", computed " +
                hex(crc32c(data, header_size - 4)) + ")");
  for (int i = 0; i < 7; ++i)
    if (data[24 + i] != kConventions[i])
      return fail("header offset " + std::to_string(24 + i) + ": convention byte " +
                  std::to_string(data[24 + i]) + " is not the v1 convention " +
                  std::to_string(kConventions[i]));
  if (data[31] > uint8_t(ShWindow::kPerProbeGaussian))
    return fail("header offset 31: unknown SH window " + std::to_string(data[31]));
  r.file.version_major = major;
  r.file.version_minor = minor;
  r.file.window = ShWindow(data[31]);

  const uint32_t chunk_count = getU32(data + 16);
  const uint64_t probe_count = getU32(data + 20);
  if (uint64_t(chunk_count) > (size - header_size) / kTableEntrySize)
    return fail("header offset 16: chunk count " + std::to_string(chunk_count) +
                " needs more bytes than the file holds");
  const uint8_t* table = data + header_size;
  const uint32_t table_crc = getU32(data + 36);
  if (kVerifyChecksums && crc32c(table, size_t(chunk_count) * kTableEntrySize) != table_crc)
    return fail("chunk table: checksum mismatch");

  // Every chunk lies after the table, in increasing order, 16-aligned, with zero padding in
  // between; the file ends at the last chunk's padded end. So every byte is covered by a
  // checksum or must be zero.
  uint64_t cursor = uint64_t(header_size) + uint64_t(chunk_count) * kTableEntrySize;
  for (uint64_t i = cursor; i < std::min<uint64_t>(alignUp(cursor), size); ++i)
    if (data[i] != 0) return fail("offset " + std::to_string(i) + ": non-zero padding");
  cursor = alignUp(cursor);
  std::map<uint32_t, ChunkEntry> known;
  for (uint32_t i = 0; i < chunk_count; ++i) {
    const uint8_t* e = table + size_t(i) * kTableEntrySize;
    ChunkEntry c{getU32(e), getU32(e + 4), getU64(e + 8), getU64(e + 16), getU32(e + 24)};
    const std::string where = "chunk " + chunkTypeName(c.type) + " (table entry " +
                              std::to_string(i) + ")";
    if (getU32(e + 28) != 0) return fail(where + ": reserved field is not zero");
    if (c.offset != cursor)
      return fail(where + ": offset " + std::to_string(c.offset) + ", expected " +
                  std::to_string(cursor));
    if (c.offset > size || c.length > size - c.offset)
      return fail(where + ": length " + std::to_string(c.length) + " runs past the end of the " +
                  std::to_string(size) + "-byte file");
    if (kVerifyChecksums && crc32c(data + c.offset, size_t(c.length)) != c.crc)
      return fail(where + " at offset " + std::to_string(c.offset) + ": checksum mismatch");
    const uint64_t end = c.offset + c.length;
    for (uint64_t b = end; b < std::min<uint64_t>(alignUp(end), size); ++b)
      if (data[b] != 0) return fail("offset " + std::to_string(b) + ": non-zero padding");
    cursor = alignUp(end);
    const bool is_known = c.type == kChunkPositions || c.type == kChunkRadianceSh ||
                          c.type == kChunkRadianceShHalf || c.type == kChunkStats ||
                          c.type == kChunkVisibility || c.type == kChunkVisibilityHalf || c.type == kChunkHull || c.type == kChunkCells ||
                          c.type == kChunkShHigh || c.type == kChunkPunctual || c.type == kChunkShNeeded ||
                          c.type == kChunkPunctualSources || c.type == kChunkShadowMaps ||
                          c.type == kChunkMetadata;
    if (!is_known) {
      if (c.flags & kChunkRequired)
        return fail(where + ": unknown chunk is marked required");
      r.skipped_chunks.push_back(chunkTypeName(c.type));
      continue;
    }
    if (!known.emplace(c.type, c).second) return fail(where + ": appears twice");
  }
  if (cursor != size)
    return fail("file is " + std::to_string(size) + " bytes but its chunks end at " +
                std::to_string(cursor));

  auto sized = [&](uint32_t type, uint64_t each, const ChunkEntry** out) -> std::string {
    auto it = known.find(type);
    if (it == known.end()) return "chunk " + chunkTypeName(type) + ": missing";
    if (it->second.length != probe_count * each)
      return "chunk " + chunkTypeName(type) + " at offset " + std::to_string(it->second.offset) +
             ": length " + std::to_string(it->second.length) + ", expected " +
             std::to_string(probe_count * each) + " for " + std::to_string(probe_count) +
             " probes";
    *out = &it->second;
    return "";
  };
  const ChunkEntry *pos = nullptr, *sh = nullptr, *st = nullptr;
  const bool has_f32 = known.count(kChunkRadianceSh), has_f16 = known.count(kChunkRadianceShHalf);
  if (has_f32 && has_f16) return fail("chunks SHR0 and SHH0: both present, expected one");
  const bool half = has_f16;
  for (const std::string& m :
       {sized(kChunkPositions, 12, &pos),
        half ? sized(kChunkRadianceShHalf, uint64_t(kShFloats) * 2, &sh)
             : sized(kChunkRadianceSh, uint64_t(kShFloats) * 4, &sh),
        sized(kChunkStats, 32, &st)})
    if (!m.empty()) return fail(m);
  r.file.sh_half = half;
  auto& f = r.file;
  f.positions.resize(probe_count);
  f.radiance_sh.resize(probe_count);
  f.stats.resize(probe_count);
  for (uint64_t p = 0; p < probe_count; ++p) {
    for (int k = 0; k < 3; ++k) {
      f.positions[p][k] = getF32(data + pos->offset + p * 12 + k * 4);
      if (!std::isfinite(f.positions[p][k]))
        return fail("chunk POS0: probe " + std::to_string(p) + " has a non-finite position");
    }
    for (int k = 0; k < kShFloats; ++k) {
      f.radiance_sh[p][k] =
          half ? halfToFloat(getU16(data + sh->offset + (p * kShFloats + k) * 2))
               : getF32(data + sh->offset + (p * kShFloats + k) * 4);
      if (!std::isfinite(f.radiance_sh[p][k]))
        return fail(std::string("chunk ") + (half ? "SHH0" : "SHR0") + ": probe " +
                    std::to_string(p) + " coefficient " + std::to_string(k) + " is not finite");
    }
    const uint8_t* s = data + st->offset + p * 32;
    f.stats[p] = {getU32(s), getU32(s + 4), getF32(s + 8),
                  {getF32(s + 12), getF32(s + 16), getF32(s + 20)}, getF32(s + 24)};
    if (!statsValid(f.stats[p], f.window) || getU32(s + 28) != 0)
      return fail("chunk PST0 at offset " + std::to_string(st->offset + p * 32) + ": probe " +
                  std::to_string(p) + " has invalid statistics (flags " +
                  std::to_string(f.stats[p].flags) + ")");
  }

  auto cel = known.find(kChunkCells);
  if (cel == known.end()) return fail("chunk CEL0: missing");
  {
    const ChunkEntry& c = cel->second;
    const std::string where = "chunk CEL0 at offset " + std::to_string(c.offset);
    if (c.length < 8) return fail(where + ": shorter than its 8-byte count header");
    const uint32_t dim = getU32(data + c.offset), count = getU32(data + c.offset + 4);
    if (dim > 3) return fail(where + ": dimension " + std::to_string(dim) + " (expected 0..3)");
    if (c.length != 8 + uint64_t(count) * 32)
      return fail(where + ": length " + std::to_string(c.length) + ", expected " +
                  std::to_string(8 + uint64_t(count) * 32) + " for " + std::to_string(count) +
                  " cells");
    if (probe_count == 0 && count != 0) return fail(where + ": cells without probes");
    f.cells.dimension = dim;
    f.cells.vertices.resize(count);
    f.cells.neighbours.resize(count);
    const uint8_t* v = data + c.offset + 8;
    const uint8_t* nb = v + uint64_t(count) * 16;
    for (uint32_t i = 0; i < count; ++i) {
      for (uint32_t j = 0; j < 4; ++j) {
        const uint32_t vi = getU32(v + (uint64_t(i) * 4 + j) * 4);
        const int32_t ni = int32_t(getU32(nb + (uint64_t(i) * 4 + j) * 4));
        const bool used = j <= dim;
        if (used ? vi >= probe_count : vi != kNoIndex)
          return fail(where + ": cell " + std::to_string(i) + " vertex " + std::to_string(j) +
                      " is " + std::to_string(vi) + " (expected " +
                      (used ? "< " + std::to_string(probe_count) : std::string("unused")) + ")");
        if (used ? (ni < -1 || ni >= int64_t(count)) : ni != -1)
          return fail(where + ": cell " + std::to_string(i) + " neighbour " + std::to_string(j) +
                      " is " + std::to_string(ni));
        f.cells.vertices[i][j] = vi;
        f.cells.neighbours[i][j] = ni;
      }
    }
    if (const std::string e = cellsShapeError(f); !e.empty()) return fail(where + ": " + e);
  }
  if (auto hul = known.find(kChunkHull); hul != known.end()) {
    const ChunkEntry& c = hul->second;
    const std::string where = "chunk HUL0 at offset " + std::to_string(c.offset);
    if (c.length < 4) return fail(where + ": shorter than its 4-byte count");
    const uint64_t count = getU32(data + c.offset);
    if (c.length != 4 + count * 28 + probe_count * 12)
      return fail(where + ": length " + std::to_string(c.length) + ", expected " +
                  std::to_string(4 + count * 28 + probe_count * 12) + " for " +
                  std::to_string(count) + " outer cells");
    if (f.cells.dimension != 3 && count > 0)
      return fail(where + ": outer cells need tetrahedra");
    HullCells& h = f.cells.hull;
    h.vertices.resize(size_t(count));
    h.neighbours.resize(size_t(count));
    h.inner.resize(size_t(count));
    h.normals.resize(size_t(probe_count));
    const uint8_t* v = data + c.offset + 4;
    const uint8_t* nb = v + count * 12;
    const uint8_t* in = nb + count * 12;
    const uint8_t* nm = in + count * 4;
    const uint64_t tets = f.cells.vertices.size();
    for (uint64_t i = 0; i < count; ++i) {
      const int32_t tet = int32_t(getU32(in + i * 4));
      if (tet < 0 || uint64_t(tet) >= tets)
        return fail(where + ": outer cell " + std::to_string(i) + " has inner cell " + std::to_string(tet));
      h.inner[size_t(i)] = tet;
      for (int j = 0; j < 3; ++j) {
        const uint32_t vi = getU32(v + (i * 3 + uint64_t(j)) * 4);
        const int32_t ni = int32_t(getU32(nb + (i * 3 + uint64_t(j)) * 4));
        const auto& tv = f.cells.vertices[size_t(tet)];
        if (vi >= probe_count || std::find(tv.begin(), tv.end(), vi) == tv.end())
          return fail(where + ": outer cell " + std::to_string(i) + " vertex " + std::to_string(j) +
                      " is " + std::to_string(vi) + ", not a vertex of its inner cell");
        if (ni < -1 || int64_t(ni) >= int64_t(count))
          return fail(where + ": outer cell " + std::to_string(i) + " neighbour " + std::to_string(ni));
        h.vertices[size_t(i)][size_t(j)] = vi;
        h.neighbours[size_t(i)][size_t(j)] = ni;
      }
    }
    for (uint64_t p = 0; p < probe_count; ++p)
      for (int k = 0; k < 3; ++k) {
        h.normals[size_t(p)][size_t(k)] = getF32(nm + (p * 3 + uint64_t(k)) * 4);
        if (!std::isfinite(h.normals[size_t(p)][size_t(k)]))
          return fail(where + ": hull normal of probe " + std::to_string(p) + " is not finite");
      }
  }
  if (auto vis = known.find(kChunkVisibility); vis != known.end()) {
    const ChunkEntry& c = vis->second;
    const std::string where = "chunk VIS0 at offset " + std::to_string(c.offset);
    if (c.length < 4) return fail(where + ": shorter than its 4-byte resolution");
    const uint32_t res = getU32(data + c.offset);
    if (res == 0 || res > kMaxVisibilityResolution)
      return fail(where + ": resolution " + std::to_string(res) + " (expected 1.." +
                  std::to_string(kMaxVisibilityResolution) + ")");
    const uint64_t count = probe_count * res * res * 2;
    if (c.length != 4 + count * 4)
      return fail(where + ": length " + std::to_string(c.length) + ", expected " +
                  std::to_string(4 + count * 4));
    f.visibility.resolution = res;
    f.visibility.moments.resize(size_t(count));
    for (uint64_t i = 0; i < count; ++i) {
      const float v = getF32(data + c.offset + 4 + i * 4);
      if (!std::isfinite(v) || v < 0)
        return fail(where + ": moment " + std::to_string(i) + " is negative or not finite");
      f.visibility.moments[size_t(i)] = v;
    }
  }
  if (auto vis = known.find(kChunkVisibilityHalf); vis != known.end()) {
    if (known.count(kChunkVisibility)) return fail("chunks VIS0 and VIS1: both present, expected one");
    if (const std::string e = readVisibilityHalf(data, vis->second, probe_count, &f); !e.empty())
      return fail(e);
  }
  if (auto pnc = known.find(kChunkPunctual); pnc != known.end())
    if (const std::string e = readPunctual(data, pnc->second, probe_count, &f); !e.empty()) return fail(e);
  if (auto pnl = known.find(kChunkPunctualSources); pnl != known.end())
    if (const std::string e = readPunctualSources(data, pnl->second, &f); !e.empty()) return fail(e);
  if (auto psm = known.find(kChunkShadowMaps); psm != known.end())
    if (const std::string e = readShadowMaps(data, psm->second, &f); !e.empty()) return fail(e);
  if (auto high = known.find(kChunkShHigh); high != known.end())
    if (const std::string e = readShHigh(data, high->second, probe_count, &f); !e.empty()) return fail(e);
  if (auto needed = known.find(kChunkShNeeded); needed != known.end())
    if (const std::string e = readShNeeded(data, needed->second, probe_count, &f); !e.empty()) return fail(e);
  if (auto meta = known.find(kChunkMetadata); meta != known.end()) {
    const auto& c = meta->second;
    f.metadata.assign(reinterpret_cast<const char*>(data + c.offset), size_t(c.length));
    if (f.metadata.find('\0') != std::string::npos)
      return fail("chunk META at offset " + std::to_string(c.offset) + ": contains a NUL byte");
  }
  r.ok = true;
  return r;
}

}  // namespace probebake
