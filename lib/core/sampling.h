// SPDX-License-Identifier: AGPL-3.0-or-later
// Random streams and direction samplers for the bake.
// Determinism (docs/DESIGN.md "Conventions"): every probe draws from its own stream, derived only from
// (seed, stable probe id), so results do not depend on thread count or scheduling.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace probebake {

// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
uint64_t mix64(uint64_t x);

// PCG32 (O'Neill 2014, XSH-RR output): small state, good statistics, cheap.
class Rng {
 public:
  Rng(uint64_t seed, uint64_t stream);
  uint32_t nextU32();
  // Uniform in [0, 1), 24 bits of precision: never returns 1.
  float next();

 private:
  uint64_t state_ = 0, inc_ = 1;
};

// The stream of probe `probe_id` under `seed`.
Rng probeStream(uint64_t seed, uint64_t probe_id);

// Point k of the R2 sequence in [0,1)^2 (additive recurrence with the plastic number,
// Roberts 2018), Cranley-Patterson rotated by `shift`: each point is uniformly distributed, so
// estimates stay unbiased, while any prefix covers the square evenly (randomised quasi-Monte
// Carlo that can be extended one sample at a time, as adaptive sampling needs).
glm::vec2 shiftedR2(uint32_t k, const glm::vec2& shift);

// The d-dimensional additive-recurrence sequence R_d (Roberts 2018): point k has coordinate
// j = frac(shift_j + (k + 1) alpha_j), alpha_j = phi_d^-(j+1), phi_d the positive root of
// x^(d+1) = x + 1. Each point is uniform for a uniform random shift (unbiased RQMC); any
// prefix of the sequence is evenly spread, so it can be extended sample by sample.
class RdSequence {
 public:
  explicit RdSequence(uint32_t dimensions);
  uint32_t dimensions() const { return uint32_t(alpha_.size()); }
  float value(uint64_t k, uint32_t j, float shift) const;

 private:
  std::vector<double> alpha_;
};

// The index i of the first entry of non-decreasing `cdf` above u (u in the cdf's own units),
// by binary search; u at or beyond the last entry picks the last. Deterministic, O(log n).
size_t pickFromCdf(const std::vector<double>& cdf, double u);

// Uniform direction on the unit sphere from (u1, u2) in [0,1)^2. pdf = 1 / (4 pi).
glm::vec3 uniformSphere(float u1, float u2);
// Cosine-weighted direction about unit normal n. pdf = cos(theta) / pi.
glm::vec3 cosineHemisphere(float u1, float u2, const glm::vec3& n);

}  // namespace probebake
