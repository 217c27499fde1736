// SPDX-License-Identifier: AGPL-3.0-or-later
// Interpolation cells over the probe positions, falling back with the set's dimension (the
// source article's rule): tetrahedra for 3-D sets, triangles for coplanar ones, a chain of
// segments for collinear ones, a single cell for one probe. The only file that includes
// tetgen.h.
//
// Debian's TetGen 1.5.0 kills the process (SIGABRT / SIGSEGV, no exception) on fewer than 4
// points, coplanar, collinear or identical points, NaN/Inf, and extreme extent ratios, and it
// is not thread-safe (docs/DESIGN.md, "traps"). So input is classified first, calls are serialised, and
// TetGen runs in a forked child: whatever it does, this process survives and reports.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/status.h"
#include "probebake/probe_file.h"

namespace probebake {

struct CellReport {
  uint32_t dimension = 0;
  uint64_t slivers = 0;  // tetrahedra with volume below 1e-6 of the regular one at mean edge
  uint64_t unused_probes = 0;
};

// Probes closer than this fraction of the set's extent count as coincident, and a set whose
// points lie this close to a line or plane counts as collinear or coplanar.
constexpr double kDegenerateTolerance = 1e-6;

Status buildCells(const std::vector<glm::vec3>& positions, Cells* cells, CellReport* report);

// TetGen alone on `positions`, in this process, with the switches buildCells gives it (no
// checks, no child, no hull): the baseline `probebake_bench --cells` compares buildCells with.
Status rawTetgen(const std::vector<glm::vec3>& positions, size_t* tetrahedra);

}  // namespace probebake
