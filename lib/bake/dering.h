// SPDX-License-Identifier: AGPL-3.0-or-later
// Deringing: the smallest per-probe window that makes reconstructed irradiance non-negative.
//
// L2 SH of a concentrated light rings: E(n) goes negative behind it (about -4% of the peak
// for a single sun, docs/DESIGN.md, "traps"), and a fixed window can make that worse. Here each probe
// gets the Gaussian window w_l = exp(-s l(l+1)) (bands 0, 1, 2 scaled by 1, e^-2s, e^-6s;
// bands 4 and 6, when the probe stores them, by e^-20s and e^-42s) with the smallest s >= 0
// for which min over all directions and channels of E(n) >= 0, found by bisection. With
// higher bands both readings must be non-negative: the L2 part alone (what an L2 reader
// sees) and the full encoding. s -> infinity leaves band 0 only, so a solution exists
// whenever every L00 >= 0 (a negative L00, possible from noise, is set to 0 first).
#pragma once

#include "probebake/sh.h"
#include "probebake/sh_high.h"

namespace probebake {

// The minimum over unit directions n of E(n) for channel `c`, through L2 and, when `high` is
// given, bands 4 and 6 (a global search over 2562 directions refined by projected gradient
// steps). It may stop early, returning a value below `enough`, once one direction is below it.
double minimumIrradiance(const ShRgb& sh, int channel, const ShHighRgb* high = nullptr,
                         double enough = -1e300);

// Whether `after` reads a negative E(n) where `before` does not: anywhere in a channel where
// `before` is non-negative everywhere (the search above); in a channel where `before` already
// dips below zero, at a search direction where `before` is non-negative.
bool negativeWhereNot(const ShRgb& before, const ShRgb& after);

// Windows `sh` (and `high`, when given) in place and returns s (0 when it already was
// non-negative).
float deringToNonNegative(ShRgb* sh, ShHighRgb* high = nullptr);

}  // namespace probebake
