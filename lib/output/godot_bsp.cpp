// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/godot_bsp.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/glm.hpp>

#include "output/provenance.h"

namespace probebake {
namespace {

using D3 = glm::dvec3;

// META space: six finite numbers, min corner then max corner, min <= max.
bool parseSpace(const std::string& text, std::array<float, 6>* out) {
  std::istringstream in(text);
  for (size_t k = 0; k < 6; ++k) {
    if (k > 0 && in.get() != ',') return false;
    if (!(in >> (*out)[k]) || !std::isfinite((*out)[k])) return false;
  }
  if (in.peek() != std::char_traits<char>::eof()) return false;
  for (size_t k = 0; k < 3; ++k)
    if ((*out)[k] > (*out)[k + 3]) return false;
  return true;
}

struct Plane {
  D3 n{0.0};
  double d = 0;
  bool valid = false;
};

Plane through(const D3& a, const D3& b, const D3& c) {
  Plane p;
  const D3 n = glm::cross(b - a, c - a);
  const double len = glm::length(n);
  if (!(len > 0)) return p;
  p.n = n / len;
  p.d = glm::dot(p.n, a);
  p.valid = true;
  return p;
}

class Builder {
 public:
  Builder(const std::vector<std::array<float, 3>>& points,
          const std::vector<std::array<uint32_t, 4>>& tets)
      : tets_(tets) {
    for (const auto& p : points) p_.push_back(D3(p[0], p[1], p[2]));
    double extent = 0;
    for (const auto& p : p_)
      for (int k = 0; k < 3; ++k) extent = std::max(extent, std::abs(p[k]));
    tolerance_ = 1e-7 * std::max(extent, 1e-30);
  }

  // +1 all vertices over (or on) the plane, -1 all under (or on), 0 cut, -2 flat on it.
  int side(const Plane& pl, uint32_t t) const {
    int over = 0, under = 0;
    for (uint32_t v : tets_[t]) {
      const double s = glm::dot(pl.n, p_[v]) - pl.d;
      if (s > tolerance_) ++over;
      else if (s < -tolerance_) ++under;
    }
    if (over == 0 && under == 0) return -2;
    return under == 0 ? 1 : (over == 0 ? -1 : 0);
  }

  int32_t build(const std::vector<uint32_t>& set) {
    const int32_t index = int32_t(nodes_.size());
    nodes_.emplace_back();
    Plane best;
    double best_score = -1;
    // Candidate planes: the faces of up to 48 of the set's tetrahedra, spread over it.
    const size_t stride = std::max<size_t>(1, set.size() / 48);
    for (size_t i = 0; i < set.size(); i += stride) {
      const auto& t = tets_[set[i]];
      for (int f = 0; f < 4; ++f) {
        const Plane pl = through(p_[t[size_t((f + 1) % 4)]], p_[t[size_t((f + 2) % 4)]],
                                 p_[t[size_t((f + 3) % 4)]]);
        if (!pl.valid) continue;
        const double score = scoreOf(pl, set);
        if (score > best_score) best_score = score, best = pl;
      }
    }
    if (best_score <= 0 && set.size() >= 2) best = separating(set[0], set[1], &best_score);
    std::vector<uint32_t> over, under;
    if (best_score > 0) {
      for (uint32_t t : set) {
        const int s = side(best, t);
        if (s == -2) continue;
        if (s <= 0) under.push_back(t);
        if (s >= 0) over.push_back(t);
      }
    }
    if (best_score <= 0 || over.size() == set.size() || under.size() == set.size()) {
      // No face plane separates (degenerate input): split off the lowest tetrahedron along
      // the longest axis. Points near it may reach a neighbour; the weights stay finite.
      int axis = 0;
      double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
      for (uint32_t t : set)
        for (uint32_t v : tets_[t])
          for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p_[v][k]), hi[k] = std::max(hi[k], p_[v][k]);
      for (int k = 1; k < 3; ++k)
        if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
      size_t lowest = 0;
      double lowest_c = 1e300;
      for (size_t i = 0; i < set.size(); ++i) {
        double c = 0;
        for (uint32_t v : tets_[set[i]]) c += p_[v][axis] / 4;
        if (c < lowest_c) lowest_c = c, lowest = i;
      }
      best = Plane{};
      best.n[axis] = 1;
      best.d = lowest_c;
      under = {set[lowest]};
      over.clear();
      for (size_t i = 0; i < set.size(); ++i)
        if (i != lowest) over.push_back(set[i]);
    }
    GodotBspNode node;
    node.plane = {float(best.n[0]), float(best.n[1]), float(best.n[2]), float(best.d)};
    node.under = child(under);
    node.over = child(over);
    nodes_[size_t(index)] = node;
    return index;
  }

  std::vector<GodotBspNode> take() { return std::move(nodes_); }

 private:
  int32_t child(const std::vector<uint32_t>& set) {
    if (set.empty()) return kGodotBspEmptyLeaf;
    if (set.size() == 1) return -int32_t(set[0]) - 1;
    return build(set);
  }

  // Balance times the share not cut, squared; 0 when a side would hold everything.
  double scoreOf(const Plane& pl, const std::vector<uint32_t>& set) const {
    size_t over = 0, under = 0;
    for (uint32_t t : set) {
      const int s = side(pl, t);
      if (s == -2) continue;
      over += s >= 0;
      under += s <= 0;
    }
    if (over == 0 || under == 0 || over == set.size() || under == set.size()) return 0;
    const double cut = double(over + under) - double(set.size());
    const double balance = double(std::min(over, under)) / double(std::max(over, under));
    const double clean = 1.0 - cut / double(set.size());
    return balance * clean * clean + 1e-12;
  }

  // Two tetrahedra with disjoint interiors that no face plane separates: a plane through a
  // vertex of one and two of the other (as Godot's own builder tries).
  Plane separating(uint32_t a, uint32_t b, double* score) const {
    for (int pass = 0; pass < 2; ++pass) {
      const auto& s = tets_[pass ? b : a];
      const auto& o = tets_[pass ? a : b];
      for (uint32_t i : s)
        for (size_t j = 0; j < 4; ++j)
          for (size_t k = j + 1; k < 4; ++k) {
            const Plane pl = through(p_[i], p_[o[j]], p_[o[k]]);
            if (!pl.valid) continue;
            const int sa = side(pl, a), sb = side(pl, b);
            if ((sa == 1 && sb == -1) || (sa == -1 && sb == 1)) {
              *score = 1;
              return pl;
            }
          }
    }
    *score = 0;
    return {};
  }

  const std::vector<std::array<uint32_t, 4>>& tets_;
  std::vector<D3> p_;
  double tolerance_ = 0;
  std::vector<GodotBspNode> nodes_;
};

}  // namespace

std::vector<GodotBspNode> buildGodotBsp(const std::vector<std::array<float, 3>>& points,
                                        const std::vector<std::array<uint32_t, 4>>& tets) {
  if (tets.empty()) return {};
  if (tets.size() == 1) {
    GodotBspNode only;
    only.plane = {1, 0, 0, 0};
    only.over = only.under = -1;
    return {only};
  }
  Builder b(points, tets);
  std::vector<uint32_t> all(tets.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  b.build(all);
  return b.take();
}

int32_t godotBspLocate(const std::vector<GodotBspNode>& bsp, const std::array<float, 3>& p) {
  if (bsp.empty()) return -1;
  int32_t node = 0;
  while (node >= 0) {
    const auto& n = bsp[size_t(node)];
    const float s = n.plane[0] * p[0] + n.plane[1] * p[1] + n.plane[2] * p[2];
    node = s > n.plane[3] ? n.over : n.under;
  }
  if (node == kGodotBspEmptyLeaf) return -1;
  return -node - 1;
}

GodotBounds godotBounds(const std::vector<std::array<float, 3>>& points, const std::string& metadata) {
  GodotBounds b;
  if (!points.empty()) b.lo = b.hi = points[0];
  for (const auto& p : points)
    for (size_t k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], p[k]), b.hi[k] = std::max(b.hi[k], p[k]);
  std::array<float, 6> space;
  if (parseSpace(metadataValue(metadata, "space"), &space))
    for (size_t k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], space[k]), b.hi[k] = std::max(b.hi[k], space[k + 3]);
  return b;
}

bool godotCapture(const std::vector<GodotBspNode>& bsp, const GodotBounds& bounds,
                  const std::vector<std::array<float, 3>>& points,
                  const std::vector<std::array<uint32_t, 4>>& tets, const std::array<float, 3>& p,
                  std::array<uint32_t, 4>* probes, std::array<float, 4>* weights) {
  if (!bounds.contains(p)) return false;
  const int32_t t = godotBspLocate(bsp, p);
  if (t < 0 || size_t(t) >= tets.size()) return false;
  *probes = tets[size_t(t)];
  glm::dvec3 v[4];
  for (int k = 0; k < 4; ++k) {
    const auto& q = points[(*probes)[size_t(k)]];
    v[k] = glm::dvec3(q[0], q[1], q[2]);
  }
  const glm::dvec3 x(p[0], p[1], p[2]);
  const double volume = glm::dot(v[1] - v[0], glm::cross(v[2] - v[0], v[3] - v[0]));
  // Each coordinate is the volume of the tetrahedron with p in that corner's place.
  for (int k = 0; k < 4; ++k) {
    glm::dvec3 w[4] = {v[0], v[1], v[2], v[3]};
    w[k] = x;
    const double b = glm::dot(w[1] - w[0], glm::cross(w[2] - w[0], w[3] - w[0])) / volume;
    (*weights)[size_t(k)] = float(std::clamp(b, 0.0, 1.0));
  }
  return true;
}

}  // namespace probebake
