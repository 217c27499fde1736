// SPDX-License-Identifier: AGPL-3.0-or-later
// The BSP over a tetrahedral complex that Godot 4's LightmapGIData stores beside its probes
// ("bsp" in its probe data): Godot finds a point's tetrahedron by descending it, never by
// walking the cells. Layout (Godot's light storage, read from its source): 6 int32 a node,
// the plane's normal x, y, z and d as float bits, then `over` and `under`; a point p goes over
// when n·p > d; a child >= 0 is a node (always after its parent), -(t + 1) is tetrahedron t,
// INT32_MIN an empty leaf. The root is node 0.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace probebake {

struct GodotBspNode {
  std::array<float, 4> plane{};  // normal x, y, z, d
  int32_t over = INT32_MIN, under = INT32_MIN;
};
constexpr int32_t kGodotBspEmptyLeaf = INT32_MIN;

// Builds it: each node splits the tetrahedra by one of their face planes (a tetrahedron the
// plane cuts goes to both sides), chosen for balance and few cuts, until each leaf holds one.
// A point inside tetrahedron t reaches leaf t, since t is on the point's side of every plane.
// With a single tetrahedron the tree is one node whose both sides lead to it.
std::vector<GodotBspNode> buildGodotBsp(const std::vector<std::array<float, 3>>& points,
                                        const std::vector<std::array<uint32_t, 4>>& tets);

// Godot's descent (lightmap_tap_sh_light): the tetrahedron for p, or -1 at an empty leaf.
int32_t godotBspLocate(const std::vector<GodotBspNode>& bsp, const std::array<float, 3>& p);

// The `bounds` the Godot export writes: the probes' box joined with the scene's space (META
// space). Godot gives no probe light to an object whose centre lies outside it.
struct GodotBounds {
  std::array<float, 3> lo{}, hi{};
  bool contains(const std::array<float, 3>& p) const {
    return p[0] >= lo[0] && p[1] >= lo[1] && p[2] >= lo[2] && p[0] <= hi[0] && p[1] <= hi[1] && p[2] <= hi[2];
  }
};
GodotBounds godotBounds(const std::vector<std::array<float, 3>>& points, const std::string& metadata);

// What Godot 4 reads at p from the exported data (lightmap_tap_sh_light): the tetrahedron
// its BSP leads p to, and p's barycentric coordinates in it each clamped to [0, 1], not
// renormalized (outside the hull they sum to less or more than 1). false where Godot reads
// nothing: outside `bounds` or at an empty leaf.
bool godotCapture(const std::vector<GodotBspNode>& bsp, const GodotBounds& bounds,
                  const std::vector<std::array<float, 3>>& points,
                  const std::vector<std::array<uint32_t, 4>>& tets, const std::array<float, 3>& p,
                  std::array<uint32_t, 4>* probes, std::array<float, 4>* weights);

}  // namespace probebake
