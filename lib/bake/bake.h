// SPDX-License-Identifier: AGPL-3.0-or-later
// Path tracing from each probe and projection of the incoming radiance onto L2 SH.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "bake/ray_tracer.h"
#include "core/enum_names.h"
#include "core/progress.h"
#include "core/status.h"
#include "import/scene.h"
#include "probebake/interpolation.h"
#include "probebake/probe_file.h"
#include "probebake/sh_high.h"

namespace probebake {

// How each probe's integral is estimated, each adding to the one before:
//  - plain: uniformly random probe directions; emitters are found only by hitting them;
//  - ld: probe directions from a randomly shifted R2 sequence (stratified, each uniform);
//  - nee: + next-event estimation of emissive triangles (and the environment) at every vertex;
//    BSDF hits on emitters then count 0;
//  - mis: + BSDF (at the probe, sphere) and light samples combined by the power heuristic.
// Punctual lights are always sampled exactly: nothing can hit them.
enum class Estimator { kPlain, kLowDiscrepancy, kNee, kMis };
inline constexpr EnumName<Estimator> kEstimators[] = {{Estimator::kPlain, "plain"},
                                                      {Estimator::kLowDiscrepancy, "ld"},
                                                      {Estimator::kNee, "nee"},
                                                      {Estimator::kMis, "mis"}};

struct BakeSettings {
  // Convergence: with target_error > 0 each probe traces batches of paths from min_samples
  // until its relative irradiance standard error (ProbeStats::irradiance_error) is at most
  // target_error, or max_samples is reached. With target_error = 0 every probe traces exactly
  // `samples`.
  uint32_t samples = 1024;
  float target_error = 0.01f;
  uint32_t min_samples = 256;
  uint32_t max_samples = 16384;
  // Probes whose value is read where they sit (placed at a point the user chose): those with
  // (*authored)[first_probe_id + i] != 0 converge to authored_target_error instead, with at
  // most authored_max_samples paths. Null, or an id past its end: the targets above.
  const std::vector<uint8_t>* authored = nullptr;
  float authored_target_error = 0;
  uint32_t authored_max_samples = 0;
  // The path cap of those probes: never below the others'.
  uint32_t authoredCap() const { return std::max(authored_max_samples, max_samples); }
  uint64_t seed = 0;
  // Probe i of a bake draws random stream first_probe_id + i: a shard's slice of a probe set
  // draws exactly what the whole set's bake draws for the same probes.
  uint64_t first_probe_id = 0;
  uint32_t max_bounces = 1024;  // hard cap; Russian roulette ends most paths far earlier
  uint32_t roulette_depth = 3;
  Estimator estimator = Estimator::kMis;
  bool lowDiscrepancy() const { return estimator != Estimator::kPlain; }
  bool nextEvent() const { return estimator == Estimator::kNee || estimator == Estimator::kMis; }
  bool mis() const { return estimator == Estimator::kMis; }
  // Firefly clamp: the radiance carried back along each probe direction is clamped to this,
  // per channel (cd/m^2). 0: off (unbiased). Recorded in the file's metadata.
  float clamp = 0.0f;
  // Probe feedback (as DDGI does): paths end at their first surface hit, which adds its
  // emission, its direct light (NEE) and albedo/pi x the irradiance interpolated there from
  // `feedback` (the previous pass's reflected_sh; null in the first pass: one bounce).
  bool probe_feedback = false;
  const ProbeFile* feedback = nullptr;
  // Exact irradiance: when set, each probe also estimates E(n) = integral L(w) max(0, n.w) dw
  // directly (not through the SH) for these unit normals, from the same samples, with its
  // standard error. It draws no random numbers: the SH are the same bytes with or without it.
  const std::vector<glm::vec3>* irradiance_normals = nullptr;
  // Also project bands 4 and 6 (probebake/sh_high.h) from the same samples, with standard
  // errors; punctual lights exactly. Draws no random numbers either.
  bool high_bands = false;
  // A radiance cache built for this bake (bake/radiance_cache.h), or null: full paths. Paths
  // end at vertex `cache_depth` (0: the probe's first hit; 1: after one cosine bounce from
  // it, whose direct light is still sampled at the first hit) with albedo/pi x the cached
  // irradiance there, direct and rest. A vertex with no cell goes on as a full path.
  const class RadianceCache* cache = nullptr;
  uint32_t cache_depth = 1;
};

struct ProbeBake {
  ShRgb radiance_sh{};
  ShRgb radiance_sh_stderr{};  // standard error of each coefficient (not stored in probes.bin)
  // Only the light that surfaces reflect towards the probe (plus sky): what a surface point
  // does not already get from next-event estimation. Probe feedback reads this; it is zero
  // in other bakes, which do not accumulate it.
  ShRgb reflected_sh{};
  ProbeStats stats;
  // E(n) per BakeSettings::irradiance_normals (RGB, lux), and the standard error of each.
  std::vector<glm::vec3> irradiance, irradiance_stderr;
  // Bands 4 and 6 (BakeSettings::high_bands; zero otherwise) and their standard errors.
  ShHighRgb high{}, high_stderr{};
  // The punctual lights the probe sees, exactly: their part of the SH above is their full
  // projection; a file may store these beside it (chunk PNC0, probebake/punctual.h).
  std::vector<PunctualLobe> lobes;
  std::vector<uint32_t> lobe_lights;  // each lobe's index in Scene::lights
};

// The exact punctual part of a probe's SH (what the bake added after its Monte Carlo mean:
// each lobe's full projection).
ShRgb punctualSh(const ProbeBake& b);

// Estimator: the radiance SH L_i = integral L(w) Y_i(w) dw over the sphere at the probe.
//  - Punctual lights seen from the probe are delta functions: each adds E_perp Y_i(w_light)
//    exactly, after one shadow ray (no noise).
//  - Everything else: per sample k, a direction w_k (pdf 1/4pi; a randomly shifted Fibonacci
//    lattice, so the set is stratified but each one uniform) with the radiance of
//    a path traced along it, plus (next_event) one emitter sample w'_k with its solid-angle
//    pdf, the two combined by the power heuristic. Paths do next-event estimation at every
//    Lambertian vertex the same way and end by Russian roulette.
// Each sample's 27 contributions are accumulated in double in sample order, so the result is
// independent of threads. stats.irradiance_error is the standard error of E(n) (luminance)
// over the 6 axis normals, relative to the largest of the 6 irradiances.
//
// Runs over probes in parallel (limit threads with a ThreadLimit, lib/parallel.h).
Status bakeProbes(const Scene& scene, const RayTracer& tracer,
                  const std::vector<glm::vec3>& positions, const BakeSettings& settings,
                  Reporter& reporter, std::vector<ProbeBake>* out, uint64_t* rays_traced);

// Probe feedback (DDGI-style) in `passes` + 1 passes of one-segment paths: pass 0 is one
// bounce; pass k adds the irradiance interpolated (through `cells`) from pass k - 1's
// reflected light at each hit. `settings.probe_feedback` and `feedback` are set here.
Status bakeProbesWithFeedback(const Scene& scene, const RayTracer& tracer,
                              const std::vector<glm::vec3>& positions, const Cells& cells,
                              const BakeSettings& settings, uint32_t passes, Reporter& reporter,
                              std::vector<ProbeBake>* out, uint64_t* rays_traced);

}  // namespace probebake
