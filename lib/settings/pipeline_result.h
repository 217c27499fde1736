// SPDX-License-Identifier: AGPL-3.0-or-later
// What one bake did, for the closing line, the JSON report and tests.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bake/radiance_cache.h"
#include "cells/tetrahedralize.h"
#include "evaluate/end_to_end.h"
#include "evaluate/fit_to_samples.h"
#include "evaluate/refine_to_target.h"
#include "import/gltf_import.h"
#include "placement/evaluation.h"
#include "placement/placement.h"

namespace probebake {

// Each stage's wall time and its own peak resident memory (the peak is reset between stages;
// the cells' is TetGen's child when larger), in run order.
struct StageRecord {
  std::string name;
  double seconds = 0;
  uint64_t peak_bytes = 0;
};
struct StageLog {
  std::vector<StageRecord> records;
  std::chrono::steady_clock::time_point since = std::chrono::steady_clock::now();
};

struct PipelineResult {
  size_t probes = 0;
  uint64_t rays = 0;
  double bake_seconds = 0, total_seconds = 0;
  uint64_t memory_estimate = 0;       // bytes at the peak, estimated before the work
  CellReport cells;
  RadianceCacheMode cache_mode = RadianceCacheMode::kOff;  // what the bake used
  bool denoised = false;  // probes shrunk towards their neighbours (bake/probe_denoise.h)
  bool fitted = false;    // probe values fitted to the field between them (evaluate/fit_to_samples.h)
  uint64_t inputs_id = 0; // the build, options and input bytes (pipeline/shard_plan.h inputsId)
  FitResult fit;
  RadianceCacheStats cache;
  double cache_seconds = 0;
  ImportCounts counts;                // of the scene
  size_t materials = 0, lights = 0;
  std::string placement;
  size_t candidates = 0, relocated = 0;
  std::vector<glm::vec3> dropped;
  Placement placed;                   // every candidate and what became of it
  size_t pruned = 0, added = 0;       // by probe priority
  ErrorSummary evaluation_before, evaluation_after;  // held-out error, before/after priority
  // With evaluate_points: the final file's end-to-end error against exact irradiance.
  EndToEndResult end_to_end;
  EndToEndSettings end_to_end_settings;
  std::array<size_t, 5> sh_orders{};  // probes marked order 0, 1, 2, 4 and 6
  std::vector<TargetRound> target_rounds;  // the end-to-end target's measurement rounds
  std::vector<std::string> written;  // final paths, in write order
  StageLog stages;
};

}  // namespace probebake
