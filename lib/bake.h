// Path tracing from each probe and projection of the incoming radiance onto L2 SH.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "probebake/probe_file.h"
#include "progress.h"
#include "ray_tracer.h"
#include "scene.h"
#include "status.h"

namespace probebake {

struct BakeSettings {
  uint32_t samples = 1024;   // directions per probe
  uint64_t seed = 0;
  uint32_t max_bounces = 64;  // hard cap; Russian roulette ends most paths far earlier
  uint32_t roulette_depth = 3;
  const std::atomic<bool>* cancel = nullptr;  // polled between probes
};

struct ProbeBake {
  ShRgb radiance_sh{};
  ShRgb radiance_sh_stderr{};  // standard error of each coefficient (not stored in probes.bin)
  ProbeStats stats;
};

// Estimator (plain Monte Carlo): N uniform directions w_k on the sphere, radiance L(w_k)
// from a path traced from the probe, L_i = (4 pi / N) sum_k L(w_k) Y_i(w_k). Each sample's
// contribution is accumulated in double in sample order, so the result is independent of
// threads. stats.irradiance_error is the standard error of E(n) (luminance) over the 6
// axis normals, relative to the largest of the 6 irradiances.
//
// Runs over probes in parallel with TBB (limit threads with tbb::global_control).
Status bakeProbes(const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, const BakeSettings& settings,
                  Reporter& reporter, std::vector<ProbeBake>* out, uint64_t* rays_traced);

}  // namespace probebake
