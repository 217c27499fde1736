// SPDX-License-Identifier: AGPL-3.0-or-later
#include "cells/tetrahedralize.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#define TETLIBRARY  // Debian builds libtet with it: declares the switch-string entry point
#include <tetgen.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <limits>
#include <numeric>

namespace probebake {
namespace {

using glm::dvec3;

// Quiet, zero-based indices, the neighbour of each tetrahedron across each facet: the Delaunay
// tetrahedralization of the point set, and its adjacency for free.
constexpr char kTetgenSwitches[] = "Qzn";

// TetGen on `points` (any 3-vector type) with kTetgenSwitches; throws what TetGen throws.
template <class Points>
void runTetgen(const Points& points, tetgenio* out) {
  tetgenio in;
  in.firstnumber = 0;
  in.numberofpoints = int(points.size());
  in.pointlist = new REAL[points.size() * 3];
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + size_t(k)] = points[i][k];
  char switches[sizeof kTetgenSwitches];
  std::memcpy(switches, kTetgenSwitches, sizeof switches);
  tetrahedralize(switches, &in, out);
}

std::string probeName(size_t i) { return "probe " + std::to_string(i); }

// Computes adjacency: neighbours[c][j] = the cell sharing the facet opposite vertex j.
Status linkNeighbours(uint32_t dim, Cells* cells) {
  struct Facet {
    std::array<uint32_t, 3> key;  // sorted vertex ids, unused slots kNoIndex
    uint32_t cell, slot;
  };
  std::vector<Facet> facets;
  facets.reserve(cells->vertices.size() * (dim + 1));
  for (uint32_t c = 0; c < cells->vertices.size(); ++c)
    for (uint32_t j = 0; j <= dim; ++j) {
      std::array<uint32_t, 3> key = {kNoIndex, kNoIndex, kNoIndex};
      uint32_t k = 0;
      for (uint32_t v = 0; v <= dim; ++v)
        if (v != j) key[k++] = cells->vertices[c][v];
      // Sort the k <= 3 ids (unused slots stay kNoIndex, which sorts last).
      if (key[0] > key[1]) std::swap(key[0], key[1]);
      if (key[1] > key[2]) std::swap(key[1], key[2]);
      if (key[0] > key[1]) std::swap(key[0], key[1]);
      facets.push_back({key, c, j});
    }
  std::sort(facets.begin(), facets.end(), [](const Facet& a, const Facet& b) {
    return a.key != b.key ? a.key < b.key : a.cell < b.cell;
  });
  cells->neighbours.assign(cells->vertices.size(), {-1, -1, -1, -1});
  for (size_t i = 0; i < facets.size();) {
    size_t j = i + 1;
    while (j < facets.size() && facets[j].key == facets[i].key) ++j;
    if (j - i > 2)
      return {ErrorCode::kInternal, "cell complex is not a manifold: a facet is shared by " +
                                        std::to_string(j - i) + " cells"};
    if (j - i == 2) {
      cells->neighbours[facets[i].cell][facets[i].slot] = int32_t(facets[i + 1].cell);
      cells->neighbours[facets[i + 1].cell][facets[i + 1].slot] = int32_t(facets[i].cell);
    }
    i = j;
  }
  return Status::ok();
}

// TetGen's adjacency, checked: each neighbour links back and shares the facet (a bad list
// would send the run time's cell walk astray).
Status checkNeighbours(const Cells& cells) {
  const std::string e = cellsAdjacencyError(cells);  // the reader's own rule (formats)
  if (e.empty()) return Status::ok();
  return {ErrorCode::kInternal, "TetGen's adjacency is inconsistent: " + e};
}

// Reads the child's answer: an int32 count c, then 8c int32s (or whatever arrives: the caller
// checks the size), straight into `out`.
bool readAll(int fd, std::vector<int32_t>* out) {
  auto readInto = [&](char* to, size_t size) -> ssize_t {
    size_t got = 0;
    while (got < size) {
      const ssize_t r = read(fd, to + got, size - got);
      if (r == 0) break;
      if (r < 0) {
        if (errno == EINTR) continue;
        return -1;
      }
      got += size_t(r);
    }
    return ssize_t(got);
  };
  int32_t count = 0;
  if (readInto(reinterpret_cast<char*>(&count), sizeof count) != ssize_t(sizeof count) || count < 0)
    return false;
  out->resize(1 + size_t(count) * 8);
  (*out)[0] = count;
  const size_t want = size_t(count) * 8 * sizeof(int32_t);
  const ssize_t got = readInto(reinterpret_cast<char*>(out->data() + 1), want);
  char extra;
  return got == ssize_t(want) && readInto(&extra, 1) == 0;
}

bool writeAll(int fd, const void* data, size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t put = write(fd, p, size);
    if (put < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += put;
    size -= size_t(put);
  }
  return true;
}

// The first probe (in index order) within `tol` of an earlier one, as an error naming both.
// Probes are binned in voxels of side >= tol (an open-addressing table of packed voxel keys,
// each with a chain of its probes); a probe is compared with the earlier ones in its voxel and
// the 26 around it.
Status checkCoincident(const std::vector<dvec3>& p, const dvec3& lo, const dvec3& hi, double tol) {
  const size_t n = p.size();
  // ~1 probe per voxel, and at most 2^20 voxels along an axis (keys pack into 63 bits).
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const double side = std::max({tol, extent / std::cbrt(double(n)), extent / double(1 << 20),
                                std::numeric_limits<double>::min()});
  auto voxel = [&](const dvec3& q, int axis) { return int64_t((q[axis] - lo[axis]) / side); };
  auto pack = [](int64_t x, int64_t y, int64_t z) { return uint64_t(x) << 42 | uint64_t(y) << 21 | uint64_t(z); };
  size_t slots = 16;
  while (slots < 2 * n) slots *= 2;
  constexpr uint64_t kEmpty = ~0ull;
  std::vector<uint64_t> keys(slots, kEmpty);
  std::vector<uint32_t> head(slots, kNoIndex), next(n, kNoIndex);
  auto slotOf = [&](uint64_t key) {
    size_t h = size_t((key * 0x9E3779B97F4A7C15ull) >> 17) & (slots - 1);
    while (keys[h] != kEmpty && keys[h] != key) h = (h + 1) & (slots - 1);
    return h;
  };
  for (uint32_t i = 0; i < n; ++i) {
    const int64_t vx = voxel(p[i], 0), vy = voxel(p[i], 1), vz = voxel(p[i], 2);
    uint32_t first = kNoIndex;
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          if (vx + dx < 0 || vy + dy < 0 || vz + dz < 0) continue;
          const size_t h = slotOf(pack(vx + dx, vy + dy, vz + dz));
          if (keys[h] == kEmpty) continue;
          for (uint32_t j = head[h]; j != kNoIndex; j = next[j])
            if (glm::length(p[j] - p[i]) <= tol) first = std::min(first, j);
        }
    if (first != kNoIndex)
      return {ErrorCode::kBadInput,
              probeName(first) + " and " + probeName(i) +
                  " coincide (closer than 1e-6 of the probe set's extent); remove one"};
    const size_t h = slotOf(pack(vx, vy, vz));
    keys[h] = pack(vx, vy, vz);
    next[i] = head[h];
    head[h] = i;
  }
  return Status::ok();
}

// TetGen's Delaunay tetrahedralization of `points` in a child process (a crash or a kill of
// TetGen cannot take the baker with it). start() forks the child and returns, so the caller
// can work while it runs; finish() reads its answer: 4 indices per tetrahedron, then (switch
// n) the 4 neighbours of each, neighbour j across the facet opposite corner j, -1 on the hull.
// A child not finished is killed when the object goes.
class TetgenChild {
 public:
  ~TetgenChild() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      reap();
    }
    if (fd_ >= 0) close(fd_);
  }
  Status start(const std::vector<dvec3>& points);
  Status finish(std::vector<int32_t>* tets);

 private:
  int reap() {
    int wstatus = 0;
    while (waitpid(pid_, &wstatus, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return wstatus;
  }
  static std::mutex& serialise() {  // TetGen keeps global state; one call at a time
    static std::mutex m;
    return m;
  }
  std::unique_lock<std::mutex> lock_{serialise(), std::defer_lock};
  pid_t pid_ = -1;
  int fd_ = -1;
  size_t points_ = 0;
};

Status TetgenChild::start(const std::vector<dvec3>& points) {
  lock_.lock();
  points_ = points.size();
  int fds[2];
  if (pipe(fds) != 0) return {ErrorCode::kInternal, "TetGen: cannot create a pipe"};
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return {ErrorCode::kInternal, "TetGen: cannot fork"};
  }
  if (pid == 0) {
    // Child: dies with the baker (a kill -9 of the parent must not orphan a long TetGen run),
    // and TetGen prints to stdout, so silence it. Only async-signal-safe exits from here on.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(70);  // the parent died before prctl took effect
    close(fds[0]);
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDOUT_FILENO);
    int code = 0;
    try {
      tetgenio out;
      runTetgen(points, &out);
      const int32_t count = out.numberoftetrahedra;
      if (out.numberofcorners != 4 || !out.neighborlist ||
          !writeAll(fds[1], &count, sizeof count) ||
          !writeAll(fds[1], out.tetrahedronlist, size_t(count) * 4 * sizeof(int)) ||
          !writeAll(fds[1], out.neighborlist, size_t(count) * 4 * sizeof(int)))
        code = 2;
    } catch (...) {
      code = 3;  // TetGen throws an int on errors it detects
    }
    close(fds[1]);
    _exit(code);
  }
  close(fds[1]);
  pid_ = pid;
  fd_ = fds[0];
  return Status::ok();
}

Status TetgenChild::finish(std::vector<int32_t>* tets) {
  std::vector<int32_t> data;
  const bool read_ok = readAll(fd_, &data);
  close(fd_);
  fd_ = -1;
  const int wstatus = reap();
  if (WIFSIGNALED(wstatus))
    return {ErrorCode::kInternal, "TetGen crashed (signal " + std::to_string(WTERMSIG(wstatus)) +
                                      ", " + strsignal(WTERMSIG(wstatus)) + ") on " +
                                      std::to_string(points_) + " probes"};
  if (!WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0 || !read_ok || data.empty() ||
      data.size() != 1 + size_t(std::max(0, data[0])) * 8)
    return {ErrorCode::kInternal, "TetGen failed on " + std::to_string(points_) +
                                      " probes (exit " + std::to_string(WEXITSTATUS(wstatus)) +
                                      ")"};
  data.erase(data.begin());
  *tets = std::move(data);
  return Status::ok();
}

Status runTetgenIsolated(const std::vector<dvec3>& points, std::vector<int32_t>* tets) {
  TetgenChild child;
  PB_RETURN_IF_ERROR(child.start(points));
  return child.finish(tets);
}

// Coplanar probes: a 2-D Delaunay triangulation, obtained from TetGen by lifting. The points
// are projected exactly onto their plane (so no four of them span volume) and two apexes are
// added at +-2 x the set's diameter along the normal. Then no sphere through both apexes is
// empty (it holds every probe on one side of the centroid), so every tetrahedron has exactly
// one apex, and the bases of the upper ones triangulate the convex hull; a base's empty
// sphere test is its circumcircle test, as in the plane.
Status buildTriangles(const std::vector<dvec3>& p, const dvec3& origin, const dvec3& axis_u,
                      const dvec3& normal, double extent, Cells* cells, CellReport* report) {
  const size_t n = p.size();
  const dvec3 axis_v = glm::normalize(glm::cross(normal, axis_u));
  // An axis-aligned plane (a one-floor grid) keeps its two other coordinates as they are:
  // exact, so collinear rows stay exactly collinear.
  int flat_axis = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(normal[k]) - 1.0) < 1e-12) flat_axis = k;
  std::vector<dvec3> lifted(n + 2);
  glm::dvec2 centroid(0.0);
  for (size_t i = 0; i < n; ++i) {
    const dvec3 d = p[i] - origin;
    lifted[i] = flat_axis >= 0 ? dvec3(p[i][(flat_axis + 1) % 3], p[i][(flat_axis + 2) % 3], 0.0)
                               : dvec3(glm::dot(d, axis_u), glm::dot(d, axis_v), 0.0);
    centroid += glm::dvec2(lifted[i]) / double(n);
  }
  const double h = 2.0 * std::sqrt(3.0) * extent;  // >= 2 x the diameter
  const uint32_t up = uint32_t(n), down = uint32_t(n + 1);
  lifted[up] = dvec3(centroid, h);
  lifted[down] = dvec3(centroid, -h);
  std::vector<int32_t> tets;
  PB_RETURN_IF_ERROR(runTetgenIsolated(lifted, &tets));
  std::vector<char> used(n, 0);
  for (size_t t = 0; t * 8 < tets.size(); ++t) {
    std::array<uint32_t, 4> v{};
    int apexes = 0, k = 0;
    bool upper = false;
    for (int j = 0; j < 4; ++j) {
      const int32_t idx = tets[t * 4 + size_t(j)];
      if (idx < 0 || size_t(idx) > n + 1)
        return {ErrorCode::kInternal, "TetGen returned vertex index " + std::to_string(idx)};
      if (uint32_t(idx) >= up) {
        ++apexes;
        upper = uint32_t(idx) == up;
      } else {
        v[size_t(k++)] = uint32_t(idx);
      }
    }
    if (apexes != 1)
      return {ErrorCode::kInternal, "2-D fallback: lifted tetrahedron " + std::to_string(t) +
                                        " has " + std::to_string(apexes) + " apexes"};
    if (!upper) continue;
    // Counter-clockwise in the plane's (u, v) frame, i.e. about `normal`.
    const auto& A = lifted[v[0]];
    const auto& B = lifted[v[1]];
    const auto& C = lifted[v[2]];
    const double area2 = (B.x - A.x) * (C.y - A.y) - (B.y - A.y) * (C.x - A.x);
    // Rounding in a tilted plane's projection can leave a hull row slightly convex: TetGen
    // then returns a needle triangle there. Drop it (its area is nil) and count it.
    if (std::abs(area2) <= 1e-12 * extent * extent) {
      ++report->slivers;
      continue;
    }
    if (area2 < 0) std::swap(v[1], v[2]);
    v[3] = kNoIndex;
    for (int j = 0; j < 3; ++j) used[v[size_t(j)]] = 1;
    cells->vertices.push_back(v);
  }
  for (char u : used) report->unused_probes += u ? 0 : 1;
  report->dimension = cells->dimension = 2;
  return linkNeighbours(2, cells);
}

// Outer cells over the hull facets of a tetrahedral complex (Cupisz 2012), with angle-weighted
// outward vertex normals.
Status buildHull(const std::vector<dvec3>& p, Cells* cells) {
  HullCells& h = cells->hull;
  h = HullCells{};
  for (uint32_t c = 0; c < cells->vertices.size(); ++c)
    for (uint32_t j = 0; j < 4; ++j) {
      if (cells->neighbours[c][j] >= 0) continue;
      std::array<uint32_t, 3> f;
      uint32_t k = 0;
      for (uint32_t v = 0; v < 4; ++v)
        if (v != j) f[k++] = cells->vertices[c][v];
      const dvec3 n = glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]);
      if (glm::dot(n, p[cells->vertices[c][j]] - p[f[0]]) > 0) std::swap(f[1], f[2]);
      h.vertices.push_back(f);
      h.inner.push_back(int32_t(c));
    }
  std::vector<dvec3> normals(p.size(), dvec3(0.0));
  for (const auto& f : h.vertices) {
    const dvec3 n = glm::normalize(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
    for (int j = 0; j < 3; ++j) {
      const dvec3 e1 = glm::normalize(p[f[(j + 1) % 3]] - p[f[j]]);
      const dvec3 e2 = glm::normalize(p[f[(j + 2) % 3]] - p[f[j]]);
      normals[f[j]] += std::acos(std::clamp(glm::dot(e1, e2), -1.0, 1.0)) * n;
    }
  }
  h.normals.assign(p.size(), {0.0f, 0.0f, 0.0f});
  for (size_t i = 0; i < p.size(); ++i)
    if (glm::length(normals[i]) > 0) {
      const dvec3 n = glm::normalize(normals[i]);
      h.normals[i] = {float(n.x), float(n.y), float(n.z)};
    }
  // Edge adjacency between outer cells: the cell across the edge opposite vertex j.
  struct Edge {
    uint32_t a, b, cell, slot;
  };
  std::vector<Edge> edges;
  for (uint32_t o = 0; o < h.vertices.size(); ++o)
    for (uint32_t j = 0; j < 3; ++j) {
      uint32_t a = h.vertices[o][(j + 1) % 3], b = h.vertices[o][(j + 2) % 3];
      if (a > b) std::swap(a, b);
      edges.push_back({a, b, o, j});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.a != y.a ? x.a < y.a : (x.b != y.b ? x.b < y.b : x.cell < y.cell);
  });
  h.neighbours.assign(h.vertices.size(), {-1, -1, -1});
  for (size_t i = 0; i + 1 < edges.size(); ++i)
    if (edges[i].a == edges[i + 1].a && edges[i].b == edges[i + 1].b) {
      if (i + 2 < edges.size() && edges[i + 2].a == edges[i].a && edges[i + 2].b == edges[i].b)
        return {ErrorCode::kInternal, "hull is not a closed manifold"};
      h.neighbours[edges[i].cell][edges[i].slot] = int32_t(edges[i + 1].cell);
      h.neighbours[edges[i + 1].cell][edges[i + 1].slot] = int32_t(edges[i].cell);
      ++i;
    }
  return Status::ok();
}

}  // namespace

Status buildCells(const std::vector<glm::vec3>& positions, Cells* cells, CellReport* report) {
  *cells = Cells{};
  *report = CellReport{};
  const size_t n = positions.size();
  if (n == 0) return {ErrorCode::kBadInput, "no probes to interpolate between"};
  std::vector<dvec3> p(n);
  for (size_t i = 0; i < n; ++i) {
    p[i] = dvec3(positions[i]);
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z))
      return {ErrorCode::kBadInput, probeName(i) + " has a non-finite position"};
  }
  if (n > 0x7FFFFFFF) return {ErrorCode::kBadInput, "too many probes"};
  dvec3 lo = p[0], hi = p[0];
  for (const auto& q : p) {
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  const double tol = kDegenerateTolerance * extent;

  // Coincident probes (exact or within tol): TetGen would renumber or crash on them. Each
  // probe is compared with the earlier ones in its voxel of side tol and the 26 around it
  // (linear in the probes, where a sweep along x is quadratic on a grid's planes).

  if (n == 1) {
    report->dimension = cells->dimension = 0;
    cells->vertices.push_back({0, kNoIndex, kNoIndex, kNoIndex});
    cells->neighbours.push_back({-1, -1, -1, -1});
    return Status::ok();
  }
  // Affine dimension: a, the farthest point b from a, the farthest c from line ab, the
  // farthest d from plane abc.
  const dvec3 a = p[0];
  size_t ib = 0;
  for (size_t i = 1; i < n; ++i)
    if (glm::length(p[i] - a) > glm::length(p[ib] - a)) ib = i;
  const dvec3 axis = glm::normalize(p[ib] - a);
  double line_dist = 0;
  size_t ic = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = glm::length(glm::cross(p[i] - a, axis));
    if (d > line_dist) line_dist = d, ic = i;
  }
  if (line_dist <= tol) {
    PB_RETURN_IF_ERROR(checkCoincident(p, lo, hi, tol));
    // Collinear: a chain of segments in order along the line.
    std::vector<uint32_t> chain(n);
    std::iota(chain.begin(), chain.end(), 0u);
    std::sort(chain.begin(), chain.end(), [&](uint32_t u, uint32_t v) {
      return glm::dot(p[u] - a, axis) < glm::dot(p[v] - a, axis);
    });
    if (chain.front() > chain.back()) std::reverse(chain.begin(), chain.end());  // canonical
    report->dimension = cells->dimension = 1;
    for (size_t i = 0; i + 1 < n; ++i) cells->vertices.push_back({chain[i], chain[i + 1], kNoIndex, kNoIndex});
    return linkNeighbours(1, cells);
  }
  const dvec3 normal = glm::normalize(glm::cross(p[ib] - a, p[ic] - a));
  double plane_dist = 0;
  for (size_t i = 0; i < n; ++i) plane_dist = std::max(plane_dist, std::abs(glm::dot(p[i] - a, normal)));
  if (plane_dist <= tol) {
    PB_RETURN_IF_ERROR(checkCoincident(p, lo, hi, tol));
    return buildTriangles(p, a, axis, normal, extent, cells, report);
  }

  // TetGen runs in its child while this process checks for coincident probes (on which TetGen
  // would renumber or crash: the child is killed then).
  std::vector<int32_t> tets;
  {
    TetgenChild child;
    PB_RETURN_IF_ERROR(child.start(p));
    PB_RETURN_IF_ERROR(checkCoincident(p, lo, hi, tol));
    PB_RETURN_IF_ERROR(child.finish(&tets));
  }
  report->dimension = cells->dimension = 3;
  cells->vertices.reserve(tets.size() / 8);
  cells->neighbours.reserve(tets.size() / 8);
  std::vector<char> used(n, 0);
  double mean_edge = extent / std::cbrt(double(n));
  const double regular = mean_edge * mean_edge * mean_edge / (6.0 * std::sqrt(2.0));
  for (size_t t = 0; t * 8 < tets.size(); ++t) {
    std::array<uint32_t, 4> v;
    for (int k = 0; k < 4; ++k) {
      const int32_t idx = tets[t * 4 + size_t(k)];
      if (idx < 0 || size_t(idx) >= n)
        return {ErrorCode::kInternal, "TetGen returned vertex index " + std::to_string(idx) +
                                          " for " + std::to_string(n) + " probes"};
      v[size_t(k)] = uint32_t(idx);
      used[size_t(idx)] = 1;
    }
    std::array<int32_t, 4> nb;
    for (int k = 0; k < 4; ++k) {
      nb[size_t(k)] = tets[tets.size() / 2 + t * 4 + size_t(k)];
      if (nb[size_t(k)] < -1 || nb[size_t(k)] >= int32_t(tets.size() / 8))
        return {ErrorCode::kInternal, "TetGen returned neighbour " + std::to_string(nb[size_t(k)]) +
                                          " of tetrahedron " + std::to_string(t)};
    }
    double vol = glm::dot(p[v[1]] - p[v[0]], glm::cross(p[v[2]] - p[v[0]], p[v[3]] - p[v[0]])) / 6.0;
    if (vol < 0) {
      std::swap(v[2], v[3]);
      std::swap(nb[2], nb[3]);
      vol = -vol;
    }
    cells->neighbours.push_back(nb);
    if (!(vol > 0))
      return {ErrorCode::kInternal, "TetGen returned a flat tetrahedron (" + std::to_string(t) + ")"};
    if (vol < 1e-6 * regular) ++report->slivers;
    cells->vertices.push_back(v);
  }
  for (char u : used) report->unused_probes += u ? 0 : 1;
  PB_RETURN_IF_ERROR(checkNeighbours(*cells));
  return buildHull(p, cells);
}

Status rawTetgen(const std::vector<glm::vec3>& positions, size_t* tetrahedra) {
  tetgenio out;
  try {
    runTetgen(positions, &out);
  } catch (...) {
    return {ErrorCode::kInternal, "TetGen failed"};
  }
  *tetrahedra = size_t(out.numberoftetrahedra);
  return Status::ok();
}

}  // namespace probebake
