// SPDX-License-Identifier: AGPL-3.0-or-later
#include "pipeline/plan_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <type_traits>

#include "core/atomic_file.h"
#include "probebake/crc32c.h"

namespace probebake {
namespace {

constexpr char kPlanMagic[8] = {'P', 'B', 'P', 'L', 'A', 'N', '\r', '\n'};
constexpr char kShardMagic[8] = {'P', 'B', 'S', 'H', 'A', 'R', 'D', '\n'};
constexpr uint32_t kFormat = 4;  // 2: a shard holds its cache's bias check; 3: a plan its input files;
                                 // 4: the file's size in its header
constexpr const char* kTool = "probebake " PROBEBAKE_VERSION;
#ifdef PROBEBAKE_FUZZING_SKIP_CHECKSUMS  // (tests/fuzz: mutations reach the parsers)
constexpr bool kVerifyChecksums = false;
#else
constexpr bool kVerifyChecksums = true;
#endif

// Puts values in order, handing them to its sink in pieces of about 1 MiB (large vectors
// straight from their own storage), so a file of any size is written without a copy of it in
// memory.
class Writer {
 public:
  using Sink = std::function<void(const uint8_t* data, size_t size)>;
  explicit Writer(Sink sink) : sink_(std::move(sink)) {}
  // Every byte put so far (a Writer without a sink only counts them).
  uint64_t count() const { return count_; }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(reinterpret_cast<const uint8_t*>(&v), sizeof(T));
  }
  template <class T>
  void putVector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(uint64_t(v.size()));
    if (!v.empty()) append(reinterpret_cast<const uint8_t*>(v.data()), v.size() * sizeof(T));
  }
  void putString(const std::string& s) {
    put(uint64_t(s.size()));
    append(reinterpret_cast<const uint8_t*>(s.data()), s.size());
  }
  // What is still held goes on.
  void drain() {
    if (!bytes_.empty()) sink_(bytes_.data(), bytes_.size());
    bytes_.clear();
  }

 private:
  static constexpr size_t kPiece = size_t(1) << 20;
  void append(const uint8_t* p, size_t n) {
    count_ += n;
    if (!sink_) return;
    if (n >= kPiece) {  // straight from the caller's storage
      drain();
      sink_(p, n);
      return;
    }
    bytes_.insert(bytes_.end(), p, p + n);
    if (bytes_.size() >= kPiece) drain();
  }
  Sink sink_;
  std::vector<uint8_t> bytes_;
  uint64_t count_ = 0;
};

// The header every plan and shard starts with: the magic, the format, the file's size (so a
// reader refuses a file of another size before reading it) and the build that wrote it.
constexpr size_t kHeadSize = 8 + sizeof(uint32_t) + sizeof(uint64_t);
void putHeader(Writer& w, const char (&magic)[8], uint64_t file_size) {
  for (char c : magic) w.put(c);
  w.put(kFormat);
  w.put(file_size);
  w.putString(kTool);
}

// Writes the header and then `put`'s bytes through a Writer into `sink`, with the CRC-32C of
// every byte last; false when the sink refused a piece. `put` runs twice: first only counted,
// for the size the header records.
bool writeChecksummed(const ByteSink& sink, const char (&magic)[8], const std::function<void(Writer&)>& put) {
  Writer counter(nullptr);
  putHeader(counter, magic, 0);
  put(counter);
  const uint64_t file_size = counter.count() + sizeof(uint32_t);
  uint32_t crc = 0;
  bool ok = true;
  Writer w([&](const uint8_t* data, size_t size) {
    crc = crc32c(data, size, crc);
    ok = ok && sink(data, size);
  });
  putHeader(w, magic, file_size);
  put(w);
  w.drain();
  return ok && sink(reinterpret_cast<const uint8_t*>(&crc), sizeof crc);
}

std::vector<uint8_t> collect(const std::function<bool(const ByteSink&)>& write) {
  std::vector<uint8_t> bytes;
  write([&](const uint8_t* data, size_t size) {
    bytes.insert(bytes.end(), data, data + size);
    return true;
  });
  return bytes;
}

// Reads until the first fault; ok() says whether every read was inside the bytes.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    if (!take(sizeof(T))) return v;
    std::memcpy(&v, data_ + at_ - sizeof(T), sizeof(T));
    return v;
  }
  template <class T>
  void getVector(std::vector<T>* v) {
    const uint64_t n = get<uint64_t>();
    if (!ok_ || n > (size_ - at_) / sizeof(T)) {
      ok_ = false;
      return;
    }
    v->resize(size_t(n));
    if (n > 0) std::memcpy(v->data(), data_ + at_, size_t(n) * sizeof(T));
    at_ += size_t(n) * sizeof(T);
  }
  std::string getString() {
    std::vector<char> chars;
    getVector(&chars);
    return std::string(chars.begin(), chars.end());
  }
  bool ok() const { return ok_; }
  bool atEnd() const { return at_ == size_; }
  size_t offset() const { return at_; }

 private:
  bool take(size_t n) {
    if (!ok_ || n > size_ - at_) return ok_ = false;
    at_ += n;
    return true;
  }
  const uint8_t* data_;
  size_t size_, at_ = 0;
  bool ok_ = true;
};

// What the first kHeadSize bytes of a `kind` file of `file_size` bytes say is wrong with it,
// or "": another kind, another format (an incompatible build), another size (truncated or
// appended to). Checked before the rest is read.
std::string headError(const uint8_t* head, size_t n, uint64_t file_size, const char (&magic)[8],
                      const char* kind) {
  if (n < 8 || std::memcmp(head, magic, 8) != 0) return std::string("not a probebake ") + kind + " file";
  if (n < kHeadSize) return std::string("the ") + kind + " file is truncated (" + std::to_string(n) + " bytes)";
  uint32_t format;
  uint64_t size;
  std::memcpy(&format, head + 8, sizeof format);
  std::memcpy(&size, head + 12, sizeof size);
  if (format != kFormat)
    return "written by a build of another " + std::string(kind) + " format (" + std::to_string(format) +
           "; this " + kTool + " reads " + std::to_string(kFormat) + "): re-run it with this build";
  if (size != file_size)
    return "the " + std::string(kind) + " file is " + std::to_string(file_size) + " bytes, but its header says " +
           std::to_string(size) + ": truncated or appended to";
  return "";
}

// The head, the checksum and the build: the faults a file can have before its contents are read.
Status checkHeader(const std::string& path, const std::vector<uint8_t>& bytes,
                   const char (&magic)[8], const char* kind, Reader* r) {
  if (const std::string e = headError(bytes.data(), bytes.size(), bytes.size(), magic, kind); !e.empty())
    return {ErrorCode::kBadInput, path + ": " + e};
  uint32_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 4, 4);
  if (bytes.size() < kHeadSize + 4 || (kVerifyChecksums && crc32c(bytes.data(), bytes.size() - 4) != stored))
    return {ErrorCode::kBadInput,
            path + ": the " + std::string(kind) + " file is truncated or corrupt (checksum mismatch)"};
  for (size_t i = 0; i < kHeadSize; ++i) r->get<char>();
  const std::string tool = r->getString();
  if (tool != kTool)
    return {ErrorCode::kBadInput, path + ": written by " + tool + ", not by this " + kTool +
                                      ": re-run it with this build"};
  return Status::ok();
}

void putPlacement(Writer& w, const Placement& p) {
  w.put(uint8_t(p.mode));
  w.put(p.spacing);
  w.put(uint64_t(p.probes.size()));
  for (const PlacedProbe& q : p.probes) {
    w.put(q.candidate);
    w.put(q.position);
    w.put(q.spacing);
    w.put(uint8_t(q.source));
    w.put(uint8_t(q.status));
    w.put(q.backface_share);
    w.put(q.origin);
  }
}

void getPlacement(Reader& r, Placement* p) {
  p->mode = PlacementMode(r.get<uint8_t>());
  p->spacing = r.get<float>();
  const uint64_t n = r.get<uint64_t>();
  p->probes.clear();
  for (uint64_t i = 0; i < n && r.ok(); ++i) {
    PlacedProbe q;
    q.candidate = r.get<glm::vec3>();
    q.position = r.get<glm::vec3>();
    q.spacing = r.get<float>();
    q.source = ProbeSource(r.get<uint8_t>());
    q.status = ProbeStatus(r.get<uint8_t>());
    q.backface_share = r.get<float>();
    q.origin = r.get<uint32_t>();
    p->probes.push_back(q);
  }
}

void putCells(Writer& w, const Cells& c, const CellReport& report) {
  w.put(c.dimension);
  w.putVector(c.vertices);
  w.putVector(c.neighbours);
  w.putVector(c.hull.vertices);
  w.putVector(c.hull.neighbours);
  w.putVector(c.hull.inner);
  w.putVector(c.hull.normals);
  w.put(report.dimension);
  w.put(report.slivers);
  w.put(report.unused_probes);
}

void getCells(Reader& r, Cells* c, CellReport* report) {
  c->dimension = r.get<uint32_t>();
  r.getVector(&c->vertices);
  r.getVector(&c->neighbours);
  r.getVector(&c->hull.vertices);
  r.getVector(&c->hull.neighbours);
  r.getVector(&c->hull.inner);
  r.getVector(&c->hull.normals);
  report->dimension = r.get<uint32_t>();
  report->slivers = r.get<uint64_t>();
  report->unused_probes = r.get<uint64_t>();
}

// The plan's contents after its header and ids: what plan_id covers.
void putPlanBody(Writer& w, const BakePlan& plan) {
  w.put(uint64_t(plan.input_files.size()));
  for (const InputFile& f : plan.input_files) {
    w.putString(f.path);
    w.put(f.hash);
  }
  w.putString(plan.cwd);
  w.put(uint64_t(plan.args.size()));
  for (const auto& a : plan.args) w.putString(a);
  putPlacement(w, plan.placed);
  putCells(w, plan.cells, plan.cell_report);
  w.put(plan.memory_estimate);
}

void putShard(Writer& w, const BakedSlice& s) {
  w.put(s.plan_id);
  w.put(s.settings_id);
  w.put(s.index);
  w.put(s.count);
  w.put(s.begin);
  w.put(s.end);
  w.put(uint8_t(s.cache_mode));
  w.put(s.cache.cells);
  w.put(s.cache.anchors);
  w.put(s.cache.passes);
  w.put(s.cache.rays);
  w.put(s.cache.cell_size);
  w.put(s.cache.tail_estimate);
  w.put(s.cache.check_probes);
  w.put(s.cache.check_paths);
  w.put(s.cache.check_difference);
  w.put(s.cache.check_error);
  w.put(s.rays);
  w.put(uint64_t(s.baked.size()));
  for (const ProbeBake& b : s.baked) {
    w.put(b.radiance_sh);
    w.put(b.radiance_sh_stderr);
    w.put(b.reflected_sh);
    w.put(b.stats);
    w.putVector(b.irradiance);
    w.putVector(b.irradiance_stderr);
    w.put(b.high);
    w.put(b.high_stderr);
    w.putVector(b.lobes);
    w.putVector(b.lobe_lights);
  }
  w.put(s.visibility_resolution);
  w.putVector(s.moments);
}

}  // namespace

size_t BakePlan::probes() const {
  size_t n = 0;
  for (const auto& p : placed.probes) n += p.kept();
  return n;
}

uint64_t hashBytes(const void* data, size_t size, uint64_t h) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  return h;
}

uint64_t planSettingsId(const std::vector<std::string>& args) {
  uint64_t h = hashBytes(kTool, std::strlen(kTool));
  for (const auto& a : args) {
    const uint64_t n = a.size();
    h = hashBytes(&n, sizeof n, h);
    h = hashBytes(a.data(), a.size(), h);
  }
  return h;
}

namespace {

Status hashFile(const std::string& path, uint64_t* hash) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {ErrorCode::kIo, path + ": cannot open to hash its bytes"};
  uint64_t h = hashBytes("file", 4);
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    h = hashBytes(buffer.data(), size_t(in.gcount()), h);
  }
  if (in.bad()) return {ErrorCode::kIo, path + ": read failed while hashing its bytes"};
  *hash = h;
  return Status::ok();
}

}  // namespace

std::string inputFilePath(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return ec ? path : absolute.lexically_normal().string();
}

Status hashInputFiles(const std::vector<std::string>& paths, std::vector<InputFile>* files) {
  files->clear();
  for (const auto& path : paths) {
    if (path.empty()) continue;
    InputFile f{inputFilePath(path), 0};
    PB_RETURN_IF_ERROR(hashFile(path, &f.hash));
    files->push_back(std::move(f));
  }
  return Status::ok();
}

Status checkPlanInputs(const std::string& plan_path, const BakePlan& plan) {
  for (const InputFile& f : plan.input_files) {
    uint64_t h = 0;
    if (!hashFile(f.path, &h).isOk())
      return {ErrorCode::kBadInput, f.path + ": read when " + plan_path +
                                        " was made, and cannot be read now: make the plan again"};
    if (h != f.hash)
      return {ErrorCode::kBadInput, f.path + ": changed since " + plan_path +
                                        " was made (its bytes differ): make the plan again"};
  }
  return Status::ok();
}

void sealPlan(BakePlan* plan) {
  plan->tool = kTool;
  uint64_t h = 0xCBF29CE484222325ull;
  Writer w([&h](const uint8_t* data, size_t size) { h = hashBytes(data, size, h); });
  w.put(plan->settings_id);
  putPlanBody(w, *plan);
  w.drain();
  plan->plan_id = h;
}

bool writePlan(const BakePlan& plan, const ByteSink& sink) {
  return writeChecksummed(sink, kPlanMagic, [&](Writer& w) {
    w.put(plan.settings_id);
    w.put(plan.plan_id);
    putPlanBody(w, plan);
  });
}

std::vector<uint8_t> encodePlan(const BakePlan& plan) {
  return collect([&](const ByteSink& sink) { return writePlan(plan, sink); });
}

namespace {

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// What a plan holds that its readers index or trace without looking again, checked as strictly
// as a probe file's cells (SPEC §4 CEL0, HUL0): enums in range, positions finite and within
// the 1e18 rays can reach, every cell's vertices among the kept probes, neighbours among the
// cells, outer cells on their inner cell; "" when all hold.
std::string planContentError(const BakePlan& plan) {
  const Placement& p = plan.placed;
  if (uint32_t(p.mode) > uint32_t(PlacementMode::kPositions) || !std::isfinite(p.spacing) || p.spacing < 0)
    return "its placement mode or spacing is out of range";
  uint64_t kept = 0;
  for (size_t i = 0; i < p.probes.size(); ++i) {
    const PlacedProbe& q = p.probes[i];
    if (uint32_t(q.source) > uint32_t(ProbeSource::kWall) || uint32_t(q.status) > uint32_t(ProbeStatus::kPruned))
      return "candidate " + std::to_string(i) + " has an unknown source or status";
    if (!finite3(q.candidate) || !finite3(q.position) ||
        glm::any(glm::greaterThan(glm::abs(q.position), glm::vec3(1e18f))) ||
        !std::isfinite(q.spacing) || !std::isfinite(q.backface_share))
      return "candidate " + std::to_string(i) + " has a position or value out of range";
    kept += q.kept();
  }
  const Cells& c = plan.cells;
  if (c.dimension > 3 || c.vertices.size() != c.neighbours.size())
    return "its cells' dimension or arrays are out of range";
  const int64_t cells = int64_t(c.vertices.size());
  for (size_t i = 0; i < c.vertices.size(); ++i)
    for (uint32_t j = 0; j < 4; ++j) {
      const bool used = j <= c.dimension;
      const uint32_t v = c.vertices[i][j];
      const int32_t n = c.neighbours[i][j];
      if (used ? v >= kept : v != kNoIndex) return "cell " + std::to_string(i) + " has vertex " + std::to_string(v);
      if (used ? (n < -1 || n >= cells) : n != -1)
        return "cell " + std::to_string(i) + " has neighbour " + std::to_string(n);
    }
  const HullCells& h = c.hull;
  if (h.neighbours.size() != h.vertices.size() || h.inner.size() != h.vertices.size() ||
      (!h.vertices.empty() && (c.dimension != 3 || h.normals.size() != kept)))
    return "its outer cells' arrays are out of range";
  for (size_t i = 0; i < h.vertices.size(); ++i) {
    const int32_t in = h.inner[i];
    if (in < 0 || in >= cells) return "outer cell " + std::to_string(i) + " has inner cell " + std::to_string(in);
    const auto& tv = c.vertices[size_t(in)];
    for (int j = 0; j < 3; ++j) {
      const uint32_t v = h.vertices[i][size_t(j)];
      const int32_t n = h.neighbours[i][size_t(j)];
      if (std::find(tv.begin(), tv.end(), v) == tv.end() || v == kNoIndex)
        return "outer cell " + std::to_string(i) + " has vertex " + std::to_string(v);
      if (n < -1 || int64_t(n) >= int64_t(h.vertices.size()))
        return "outer cell " + std::to_string(i) + " has neighbour " + std::to_string(n);
    }
  }
  for (const auto& n : h.normals)
    if (!finite3(glm::vec3(n[0], n[1], n[2]))) return "a hull normal is not finite";
  return "";
}

}  // namespace

Status decodePlan(const std::string& path, const std::vector<uint8_t>& bytes, BakePlan* plan) {
  *plan = BakePlan{};
  Reader r(bytes.data(), bytes.size() - std::min<size_t>(4, bytes.size()));
  PB_RETURN_IF_ERROR(checkHeader(path, bytes, kPlanMagic, "plan", &r));
  plan->tool = kTool;
  plan->settings_id = r.get<uint64_t>();
  plan->plan_id = r.get<uint64_t>();
  const uint64_t files = r.get<uint64_t>();
  for (uint64_t i = 0; i < files && r.ok(); ++i) {
    InputFile f;
    f.path = r.getString();
    f.hash = r.get<uint64_t>();
    plan->input_files.push_back(std::move(f));
  }
  plan->cwd = r.getString();
  const uint64_t args = r.get<uint64_t>();
  for (uint64_t i = 0; i < args && r.ok(); ++i) plan->args.push_back(r.getString());
  getPlacement(r, &plan->placed);
  getCells(r, &plan->cells, &plan->cell_report);
  plan->memory_estimate = r.get<uint64_t>();
  if (!r.ok() || !r.atEnd())
    return {ErrorCode::kBadInput, path + ": the plan file's contents do not parse"};
  const uint64_t stored = plan->plan_id;
  sealPlan(plan);
  if (plan->plan_id != stored)
    return {ErrorCode::kBadInput, path + ": the plan file's id does not match its contents"};
  if (const std::string e = planContentError(*plan); !e.empty())
    return {ErrorCode::kBadInput, path + ": the plan is not one probebake makes: " + e};
  return Status::ok();
}

std::vector<uint8_t> encodeShard(const BakedSlice& s) {
  return collect([&](const ByteSink& sink) { return writeShard(s, sink); });
}

bool writeShard(const BakedSlice& s, const ByteSink& sink) {
  return writeChecksummed(sink, kShardMagic, [&](Writer& w) { putShard(w, s); });
}


Status decodeShard(const std::string& path, const std::vector<uint8_t>& bytes, BakedSlice* s,
                   uint64_t* maps_at) {
  *s = BakedSlice{};
  Reader r(bytes.data(), bytes.size() - std::min<size_t>(4, bytes.size()));
  PB_RETURN_IF_ERROR(checkHeader(path, bytes, kShardMagic, "shard", &r));
  std::memcpy(&s->file_crc, bytes.data() + bytes.size() - 4, 4);
  s->plan_id = r.get<uint64_t>();
  s->settings_id = r.get<uint64_t>();
  s->index = r.get<uint32_t>();
  s->count = r.get<uint32_t>();
  s->begin = r.get<uint64_t>();
  s->end = r.get<uint64_t>();
  s->cache_mode = RadianceCacheMode(r.get<uint8_t>());
  s->cache.cells = r.get<uint64_t>();
  s->cache.anchors = r.get<uint64_t>();
  s->cache.passes = r.get<uint64_t>();
  s->cache.rays = r.get<uint64_t>();
  s->cache.cell_size = r.get<float>();
  s->cache.tail_estimate = r.get<float>();
  s->cache.check_probes = r.get<uint32_t>();
  s->cache.check_paths = r.get<uint32_t>();
  s->cache.check_difference = r.get<float>();
  s->cache.check_error = r.get<float>();
  s->rays = r.get<uint64_t>();
  const uint64_t n = r.get<uint64_t>();
  if (!r.ok() || s->end < s->begin || n != s->end - s->begin ||
      n > bytes.size() / (3 * sizeof(ShRgb)))
    return {ErrorCode::kBadInput, path + ": the shard file's contents do not parse"};
  s->baked.resize(size_t(n));
  for (ProbeBake& b : s->baked) {
    b.radiance_sh = r.get<ShRgb>();
    b.radiance_sh_stderr = r.get<ShRgb>();
    b.reflected_sh = r.get<ShRgb>();
    b.stats = r.get<ProbeStats>();
    r.getVector(&b.irradiance);
    r.getVector(&b.irradiance_stderr);
    b.high = r.get<ShHighRgb>();
    b.high_stderr = r.get<ShHighRgb>();
    r.getVector(&b.lobes);
    r.getVector(&b.lobe_lights);
    if (!r.ok()) break;
  }
  s->visibility_resolution = r.get<uint32_t>();
  if (maps_at) *maps_at = r.offset() + sizeof(uint64_t);  // past the vector's length
  r.getVector(&s->moments);
  if (!r.ok() || !r.atEnd() || s->index >= s->count ||
      s->moments.size() != size_t(n) * s->visibility_resolution * s->visibility_resolution * 2)
    return {ErrorCode::kBadInput, path + ": the shard file's contents do not parse"};
  return Status::ok();
}

Status readPlan(const std::string& path, BakePlan* plan) {
  std::vector<uint8_t> bytes;
  PB_RETURN_IF_ERROR(readFile(path, &bytes, kHeadSize, [](const uint8_t* h, size_t n, uint64_t size) {
    return headError(h, n, size, kPlanMagic, "plan");
  }));
  return decodePlan(path, bytes, plan);
}

Status readShard(const std::string& path, BakedSlice* shard, uint64_t* maps_at) {
  std::vector<uint8_t> bytes;
  PB_RETURN_IF_ERROR(readFile(path, &bytes, kHeadSize, [](const uint8_t* h, size_t n, uint64_t size) {
    return headError(h, n, size, kShardMagic, "shard");
  }));
  return decodeShard(path, bytes, shard, maps_at);
}

namespace {
template <class T>
Status writeStreamed(const std::string& path, const T& value, bool (*write)(const T&, const ByteSink&)) {
  return writeAtomically(path, [&](const std::string& tmp) {
    return writeTemporaryFrom(tmp, path, [&](const ByteSink& sink) { return write(value, sink); });
  });
}
}  // namespace

Status writePlanFile(const std::string& path, const BakePlan& plan) { return writeStreamed(path, plan, writePlan); }

Status writeShardFile(const std::string& path, const BakedSlice& shard) {
  return writeStreamed(path, shard, writeShard);
}

Status readShardMaps(const std::string& path, uint64_t maps_at, size_t floats, std::vector<float>* maps) {
  maps->resize(floats);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  const bool ok = f && fseeko(f, off_t(maps_at), SEEK_SET) == 0 &&
                  std::fread(maps->data(), sizeof(float), floats, f) == floats;
  if (f) std::fclose(f);
  if (!ok) return {ErrorCode::kIo, path + ": cannot read the shard's depth maps again (moved or truncated since)"};
  return Status::ok();
}

}  // namespace probebake
