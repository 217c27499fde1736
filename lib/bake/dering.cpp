// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/dering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "probebake/constants.h"

namespace probebake {
namespace {

const std::vector<std::array<double, 3>>& searchDirections() {
  static const std::vector<std::array<double, 3>> dirs = [] {
    std::vector<std::array<double, 3>> d;
    const int n = 2562;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
      d.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
    }
    return d;
  }();
  return dirs;
}

// The basis at the search directions: 9 L2 then 22 band-4/6 values per direction, times each
// coefficient's A_l, so that E at a direction is one dot product.
constexpr int kBasisStride = kShCoefficients + kShHighCoefficients;
const std::vector<double>& searchBasis() {
  static const std::vector<double> table = [] {
    std::vector<double> t;
    for (const auto& n : searchDirections()) {
      const auto y = shBasis<double>(n[0], n[1], n[2]);
      for (int i = 0; i < kShCoefficients; ++i) t.push_back(kShCosineLobe[shBand(i)] * y[size_t(i)]);
      const auto yh = shHighBasis(n[0], n[1], n[2]);
      for (int k = 0; k < kShHighCoefficients; ++k)
        t.push_back((k < kShBand4Coefficients ? kShCosineLobe4 : kShCosineLobe6) * yh[size_t(k)]);
    }
    return t;
  }();
  return table;
}

// Bands 4 and 6 as (band, coefficient) pairs, for the window.
constexpr int bandOfHigh(int k) { return k < kShBand4Coefficients ? 4 : 6; }

double irradiance(const ShRgb& sh, const ShHighRgb* high, int c, const std::array<double, 3>& n) {
  const auto y = shBasis<double>(n[0], n[1], n[2]);
  double e = 0;
  for (int i = 0; i < kShCoefficients; ++i) e += kShCosineLobe[shBand(i)] * y[size_t(i)] * sh[size_t(i * 3 + c)];
  if (high) {
    const auto yh = shHighBasis(n[0], n[1], n[2]);
    for (int k = 0; k < kShHighCoefficients; ++k)
      e += (bandOfHigh(k) == 4 ? kShCosineLobe4 : kShCosineLobe6) * yh[size_t(k)] *
           (*high)[size_t(k * 3 + c)];
  }
  return e;
}

ShRgb windowed(const ShRgb& sh, double s) {
  ShRgb out = sh;
  const double w1 = std::exp(-2.0 * s), w2 = std::exp(-6.0 * s);
  for (int i = 1; i < kShCoefficients; ++i)
    for (int c = 0; c < 3; ++c) out[size_t(i * 3 + c)] = float(sh[size_t(i * 3 + c)] * (i < 4 ? w1 : w2));
  return out;
}

ShHighRgb windowedHigh(const ShHighRgb& high, double s) {
  ShHighRgb out = high;
  for (int k = 0; k < kShHighCoefficients; ++k) {
    const double l = bandOfHigh(k), w = std::exp(-s * l * (l + 1));
    for (int c = 0; c < 3; ++c) out[size_t(k * 3 + c)] = float(high[size_t(k * 3 + c)] * w);
  }
  return out;
}

bool anyNonZero(const ShHighRgb& high) {
  for (float v : high)
    if (v != 0.0f) return true;
  return false;
}

}  // namespace

bool negativeWhereNot(const ShRgb& before, const ShRgb& after) {
  for (int c = 0; c < 3; ++c) {
    // A bound settles most channels at once: by the addition theorem
    // |sum_m L_lm Y_lm(n)| <= |L_l| sqrt((2l + 1) / 4pi), so E(n) >= A_0 Y_00 L_00 - A_1 |L_1|
    // sqrt(3 / 4pi) - A_2 |L_2| sqrt(5 / 4pi).
    double l1 = 0, l2 = 0;
    for (int i = 1; i < 4; ++i) l1 += double(after[size_t(i * 3 + c)]) * double(after[size_t(i * 3 + c)]);
    for (int i = 4; i < 9; ++i) l2 += double(after[size_t(i * 3 + c)]) * double(after[size_t(i * 3 + c)]);
    const double bound = kShCosineLobe[0] * 0.28209479177387814 * double(after[size_t(c)]) -
                         kShCosineLobe[1] * std::sqrt(l1 * 3 / (4 * kPi)) -
                         kShCosineLobe[2] * std::sqrt(l2 * 5 / (4 * kPi));
    if (bound >= 0) continue;
    if (minimumIrradiance(before, c) >= 0) {
      if (minimumIrradiance(after, c, nullptr, 0.0) < 0) return true;
      continue;
    }
    const std::vector<double>& t = searchBasis();
    for (size_t d = 0; d < searchDirections().size(); ++d) {
      double eb = 0, ea = 0;
      for (int i = 0; i < kShCoefficients; ++i) {
        eb += t[d * kBasisStride + size_t(i)] * double(before[size_t(i * 3 + c)]);
        ea += t[d * kBasisStride + size_t(i)] * double(after[size_t(i * 3 + c)]);
      }
      if (eb >= 0 && ea < 0) return true;
    }
  }
  return false;
}

double minimumIrradiance(const ShRgb& sh, int c, const ShHighRgb* high, double enough) {
  const auto& dirs = searchDirections();
  // The 4 best starting points, then projected gradient descent with a numerical gradient.
  thread_local std::vector<std::pair<double, size_t>> best;
  best.clear();
  double largest = 0;
  const auto& basis = searchBasis();
  for (size_t i = 0; i < dirs.size(); ++i) {
    const double* b = basis.data() + i * kBasisStride;
    double e = 0;
    for (int k = 0; k < kShCoefficients; ++k) e += b[k] * sh[size_t(k * 3 + c)];
    if (high)
      for (int k = 0; k < kShHighCoefficients; ++k) e += b[kShCoefficients + k] * (*high)[size_t(k * 3 + c)];
    if (e < enough) return e;  // the caller needs no more
    best.push_back({e, i});
    largest = std::max(largest, std::abs(e));
  }
  std::partial_sort(best.begin(), best.begin() + 4, best.end());
  double lowest = best[0].first;
  // Between the directions (about 4 degrees apart) a function of bands up to 6 dips below its
  // sampled values by at most ~2% of its largest magnitude: a minimum well above that is
  // positive, and the descent would only refine it.
  if (lowest > 0.05 * largest) return lowest;
  for (int k = 0; k < 4; ++k) {
    std::array<double, 3> n = dirs[best[size_t(k)].second];
    double e = best[size_t(k)].first, step = 0.05;
    for (int it = 0; it < 200 && step > 1e-9; ++it) {
      std::array<double, 3> g{};
      const double h = 1e-6;
      for (int a = 0; a < 3; ++a) {
        auto p = n;
        p[size_t(a)] += h;
        g[size_t(a)] = (irradiance(sh, high, c, p) - e) / h;  // E extended off the sphere
      }
      const double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
      for (int a = 0; a < 3; ++a) g[size_t(a)] -= gn * n[size_t(a)];  // tangent part
      const double glen = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      if (glen < 1e-15) break;
      std::array<double, 3> m;
      for (int a = 0; a < 3; ++a) m[size_t(a)] = n[size_t(a)] - step * g[size_t(a)] / glen;
      const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
      for (auto& v : m) v /= len;
      const double em = irradiance(sh, high, c, m);
      if (em < e) {
        n = m;
        e = em;
        step *= 1.2;
      } else {
        step *= 0.5;
      }
    }
    lowest = std::min(lowest, e);
  }
  return lowest;
}

float deringToNonNegative(ShRgb* sh, ShHighRgb* high) {
  for (int c = 0; c < 3; ++c) (*sh)[size_t(c)] = std::max(0.0f, (*sh)[size_t(c)]);
  if (high && !anyNonZero(*high)) high = nullptr;
  auto ok = [&](double s) {
    const ShRgb w = windowed(*sh, s);
    const ShHighRgb wh = high ? windowedHigh(*high, s) : ShHighRgb{};
    double l00 = 0;
    for (int c = 0; c < 3; ++c) l00 = std::max(l00, double(w[size_t(c)]));
    // Tolerance: float rounding of the stored coefficients.
    const double tolerance = -1e-6 * (kPi * 0.2820948 * l00 + 1e-30);
    for (int c = 0; c < 3; ++c) {
      if (minimumIrradiance(w, c, nullptr, tolerance) < tolerance) return false;
      if (high && minimumIrradiance(w, c, &wh, tolerance) < tolerance) return false;
    }
    return true;
  };
  if (ok(0)) return 0.0f;
  double lo = 0, hi = 1;
  while (!ok(hi) && hi < 64) hi *= 2;
  for (int it = 0; it < 24; ++it) {  // s to 2^-24 of its bracket
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? hi : lo) = mid;
  }
  *sh = windowed(*sh, hi);
  if (high) *high = windowedHigh(*high, hi);
  return float(hi);
}

}  // namespace probebake
