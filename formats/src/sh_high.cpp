#include "probebake/sh_high.h"

#include <cmath>

namespace probebake {

void shBasisBand(int l, double x, double y, double z, double* out) {
  constexpr double kInv4Pi = 0.0795774715459476679;
  for (int m = 0; m <= l; ++m) {
    // P~_l^m(z) = P_l^m(z) / sin^m: P~_m^m = (2m-1)!!, P~_(m+1)^m = z (2m+1) P~_m^m, then
    // (l - m) P~_l^m = (2l - 1) z P~_(l-1)^m - (l + m - 1) P~_(l-2)^m.
    double p_mm = 1;
    for (int k = 1; k <= m; ++k) p_mm *= double(2 * k - 1);
    double p = p_mm;
    if (l > m) {
      double prev = p_mm, cur = z * double(2 * m + 1) * p_mm;
      for (int k = m + 2; k <= l; ++k) {
        const double next = (double(2 * k - 1) * z * cur - double(k + m - 1) * prev) / double(k - m);
        prev = cur;
        cur = next;
      }
      p = cur;
    }
    double ratio = 1;  // (l - m)! / (l + m)!
    for (int k = l - m + 1; k <= l + m; ++k) ratio /= double(k);
    const double K = std::sqrt(double(2 * l + 1) * kInv4Pi * ratio);
    if (m == 0) {
      out[l] = K * p;
      continue;
    }
    // (x + iy)^m
    double re = 1, im = 0;
    for (int k = 0; k < m; ++k) {
      const double r = re * x - im * y;
      im = re * y + im * x;
      re = r;
    }
    out[l + m] = std::sqrt(2.0) * K * p * re;
    out[l - m] = std::sqrt(2.0) * K * p * im;
  }
}

std::array<double, kShHighCoefficients> shHighBasis(double x, double y, double z) {
  std::array<double, kShHighCoefficients> out{};
  shBasisBand(4, x, y, z, out.data());
  shBasisBand(6, x, y, z, out.data() + kShBand4Coefficients);
  return out;
}

std::array<float, 3> irradianceFromHighBands(const ShHighRgb& high, float nx, float ny, float nz) {
  const auto y = shHighBasis(nx, ny, nz);
  double e[3] = {0, 0, 0};
  for (int k = 0; k < kShHighCoefficients; ++k) {
    const double w = (k < kShBand4Coefficients ? kShCosineLobe4 : kShCosineLobe6) * y[size_t(k)];
    for (int c = 0; c < kShChannels; ++c) e[c] += w * high[size_t(k * kShChannels + c)];
  }
  return {float(e[0]), float(e[1]), float(e[2])};
}

}  // namespace probebake
