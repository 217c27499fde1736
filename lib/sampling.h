// Random streams and direction samplers for the bake.
// Determinism (DESIGN.md §1): every probe draws from its own stream, derived only from
// (seed, stable probe id), so results do not depend on thread count or scheduling.
#pragma once

#include <cstdint>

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

// Point k of n of a randomly shifted Fibonacci lattice in [0,1)^2 (a rank-1 lattice with
// generator (1/n, 1/phi), Cranley-Patterson rotated by `shift`): each point is uniformly
// distributed, so estimates stay unbiased, while the set covers the square evenly
// (randomised quasi-Monte Carlo).
glm::vec2 shiftedFibonacci(uint32_t k, uint32_t n, const glm::vec2& shift);

// Uniform direction on the unit sphere from (u1, u2) in [0,1)^2. pdf = 1 / (4 pi).
glm::vec3 uniformSphere(float u1, float u2);
// Cosine-weighted direction about unit normal n. pdf = cos(theta) / pi.
glm::vec3 cosineHemisphere(float u1, float u2, const glm::vec3& n);

}  // namespace probebake
