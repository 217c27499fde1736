// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/sampling.h"

#include <algorithm>
#include <cmath>

#include "probebake/constants.h"

namespace probebake {

uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

Rng::Rng(uint64_t seed, uint64_t stream) : inc_((stream << 1) | 1u) {
  nextU32();
  state_ += seed;
  nextU32();
}

uint32_t Rng::nextU32() {
  const uint64_t old = state_;
  state_ = old * 6364136223846793005ull + inc_;
  const auto xorshifted = uint32_t(((old >> 18) ^ old) >> 27);
  const auto rot = uint32_t(old >> 59);
  return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
}

float Rng::next() { return float(nextU32() >> 8) * (1.0f / 16777216.0f); }

Rng probeStream(uint64_t seed, uint64_t probe_id) {
  return Rng(mix64(seed ^ mix64(probe_id)), mix64(probe_id + 0x632BE59BD9B4E019ull));
}

glm::vec2 shiftedR2(uint32_t k, const glm::vec2& shift) {
  constexpr double kA1 = 0.7548776662466927;  // 1 / g, g = 1.3247... (plastic number)
  constexpr double kA2 = 0.5698402909980532;  // 1 / g^2
  double u = 0.5 + kA1 * double(k) + double(shift.x);
  double v = 0.5 + kA2 * double(k) + double(shift.y);
  u -= std::floor(u);
  v -= std::floor(v);
  // Keep strictly below 1 after rounding to float.
  return {std::min(float(u), 0.99999994f), std::min(float(v), 0.99999994f)};
}

RdSequence::RdSequence(uint32_t d) {
  double phi = 2.0;  // Newton on x^(d+1) - x - 1 from above converges to the positive root
  for (int it = 0; it < 200; ++it) {
    const double f = std::pow(phi, d + 1) - phi - 1, df = (d + 1) * std::pow(phi, d) - 1;
    phi -= f / df;
  }
  double a = 1.0;
  for (uint32_t j = 0; j < d; ++j) {
    a /= phi;
    alpha_.push_back(a);
  }
}

float RdSequence::value(uint64_t k, uint32_t j, float shift) const {
  double v = double(shift) + double(k + 1) * alpha_[j];
  v -= std::floor(v);
  return std::min(float(v), 0.99999994f);
}

size_t pickFromCdf(const std::vector<double>& cdf, double u) {
  return std::min<size_t>(size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                          cdf.size() - 1);
}

glm::vec3 uniformSphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1;
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = 2.0f * float(kPi) * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

glm::vec3 cosineHemisphere(float u1, float u2, const glm::vec3& n) {
  // Malley's method in a frame built from n (Duff et al. 2017, "Building an Orthonormal
  // Basis, Revisited").
  const float r = std::sqrt(u1);
  const float phi = 2.0f * float(kPi) * u2;
  const float x = r * std::cos(phi), y = r * std::sin(phi);
  const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  const glm::vec3 t(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  const glm::vec3 bt(b, sign + n.y * n.y * a, -n.y);
  return x * t + y * bt + z * n;
}

}  // namespace probebake
