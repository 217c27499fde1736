// SPDX-License-Identifier: AGPL-3.0-or-later
// Least-squares probe values: the SH each probe stores chosen so that the field the reader
// interpolates is closest to direct estimates of the light at many points between probes, not
// so that it is exact at the probe's own point (after Kavan, Bargteil and Sloan's least-squares
// vertex baking, here over the reader's cells and weights).
//
// The reader's value at x is sum_j w_j(x) f_j, with its own weights (barycentric in the cell
// holding x, times each probe's visibility of x when the file has depth maps): linear in the
// probe values f. Each direct estimate y_k at x_k, and each probe's own bake y_i (a point where
// w is 1 for that probe), is one observation with confidence a_k. The values minimise
//
//     sum_k a_k |sum_j w_j(x_k) f_j - y_k|^2  +  sum_i a_i |f_i - y_i|^2,
//
// one sparse symmetric positive-definite system (every probe's own term keeps it so) with one
// right-hand side per coefficient and channel. A probe no sample reads keeps its own value
// exactly; a field that is linear across the cells is reproduced exactly. Solved by
// Jacobi-preconditioned conjugate gradients from the probes' own values, each right-hand side
// in one fixed order of sums: the result does not depend on the thread count.
//
// The confidence is that of an observation with the estimate's own noise s^2 (mean over the
// coefficients) plus a model error: a piecewise-linear field misses the light by some fraction
// of its brightness b wherever the light bends, so a_k = 1 / (s_k^2 + (kModelError b_k)^2).
// Without the model term a well-converged probe would pin its cells to itself however far the
// field between probes bends; with only it, every observation would count alike (Kavan's plain
// least squares) however noisy.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "probebake/sh.h"

namespace probebake {

inline constexpr double kModelError = 0.02;

// One direct estimate of the field at a point, with the reader's weights there.
struct FitObservation {
  uint32_t count = 0;  // probes the reader weights (<= 4)
  std::array<uint32_t, 4> probes{};
  std::array<float, 4> weights{};
  ShRgb sh{};
  double confidence = 0;  // a_k; <= 0 leaves the observation out
};

struct FitStats {
  size_t probes = 0;
  size_t observations = 0;  // used
  size_t moved = 0;         // probes some observation reads (the others keep their value)
  uint32_t iterations = 0;  // the most any right-hand side took
  double residual = 0;      // the largest relative residual at the end
  // sum_k a_k |r_k|^2 over the observations, before (the probes' own values) and after.
  double misfit_before = 0, misfit_after = 0;
};

// The mean over coefficients of an estimate's variance, from its standard errors.
double meanVariance(const ShRgb& stderr_sh);
// The confidence of an estimate of that variance and brightness b.
double fitConfidence(double variance, double brightness);

// The probes' fitted values, from their own (`own`, with confidences `own_confidence`) and the
// observations. With no observation `out` is `own`, bit for bit.
void fitProbeValues(const std::vector<ShRgb>& own, const std::vector<double>& own_confidence,
                    const std::vector<FitObservation>& observations, std::vector<ShRgb>* out,
                    FitStats* stats);

}  // namespace probebake
