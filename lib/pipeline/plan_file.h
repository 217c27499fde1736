// SPDX-License-Identifier: AGPL-3.0-or-later
// The working files of a sharded bake (docs/scale.md "Sharded bakes"). A plan holds what placement
// and cells decided, once; a shard holds one slice of the plan's probes, baked, with their
// depth maps. They are probebake's own files between its verbs, not for engines: a shard is
// merged only into the plan it came from, baked by the same build with the same options, and
// each file ends in a CRC-32C of its bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bake/bake.h"
#include "bake/radiance_cache.h"
#include "cells/tetrahedralize.h"
#include "core/atomic_file.h"
#include "core/status.h"
#include "placement/placement.h"
#include "probebake/probe_file.h"

namespace probebake {

// One file a bake reads, by absolute path, and the hash of its bytes when the plan was made.
struct InputFile {
  std::string path;
  uint64_t hash = 0;
  bool operator==(const InputFile& o) const { return path == o.path && hash == o.hash; }
};

struct BakePlan {
  std::string tool;           // the build that wrote it ("probebake <version>")
  uint64_t settings_id = 0;   // the build and the bake's options (planSettingsId)
  // Every file the bake reads: the scene, positions, environment, reference and config files
  // as given, then the files the scene's import read (its buffers and images).
  std::vector<InputFile> input_files;
  uint64_t plan_id = 0;       // all of the above, the placement and the cells
  std::string cwd;            // where the plan ran: relative paths in `args` start there
  std::vector<std::string> args;  // the bake's options, as given
  Placement placed;           // warnings are not kept: the plan printed them
  Cells cells;
  CellReport cell_report;
  uint64_t memory_estimate = 0;
  size_t probes() const;      // kept candidates: the probes the shards bake
};

// One slice [begin, end) of a plan's probes, baked.
struct BakedSlice {
  uint64_t plan_id = 0, settings_id = 0;
  uint32_t index = 0, count = 1;  // shard index of count
  uint64_t begin = 0, end = 0;
  RadianceCacheMode cache_mode = RadianceCacheMode::kOff;
  RadianceCacheStats cache;
  double cache_seconds = 0, seconds = 0;  // this run's (not in the file: its bytes are the same on any run)
  uint32_t file_crc = 0;          // as read: the checksum the file ends with (not in its body)
  uint64_t rays = 0;
  std::vector<ProbeBake> baked;   // end - begin
  uint32_t visibility_resolution = 0;
  std::vector<float> moments;     // the depth maps of the slice's probes (Visibility layout)
};

// The probes of shard `index` of `count` over `probes`: [probes * index / count, ...).
inline uint64_t shardBegin(uint64_t probes, uint32_t index, uint32_t count) {
  return probes * index / count;
}

uint64_t hashBytes(const void* data, size_t size, uint64_t h = 0xCBF29CE484222325ull);
uint64_t planSettingsId(const std::vector<std::string>& args);
// The form an input's path is recorded in: absolute, normalized.
std::string inputFilePath(const std::string& path);
// The records of these files (empty paths skipped); kIo when one cannot be read.
Status hashInputFiles(const std::vector<std::string>& paths, std::vector<InputFile>* files);
// Whether every file the plan recorded still holds the bytes it had: kBadInput naming the first
// that changed or is gone.
Status checkPlanInputs(const std::string& plan_path, const BakePlan& plan);
// Sets plan->plan_id from the rest of the plan.
void sealPlan(BakePlan* plan);

std::vector<uint8_t> encodePlan(const BakePlan& plan);
std::vector<uint8_t> encodeShard(const BakedSlice& shard);
// The same bytes handed to `sink` in pieces as they are made (never the whole file in memory);
// false when the sink refused one.
bool writePlan(const BakePlan& plan, const ByteSink& sink);
bool writeShard(const BakedSlice& shard, const ByteSink& sink);
// Either written to `path` atomically, as they are encoded (kIo naming the path otherwise).
Status writePlanFile(const std::string& path, const BakePlan& plan);
Status writeShardFile(const std::string& path, const BakedSlice& shard);
// Errors (kBadInput) name `path`: not a plan / shard, truncated, corrupt, another build.
Status decodePlan(const std::string& path, const std::vector<uint8_t>& bytes, BakePlan* plan);
// `maps_at`, when given, is set to the offset of the shard's depth maps in its file (the
// floats of BakedSlice::moments, as stored), for readShardMaps.
Status decodeShard(const std::string& path, const std::vector<uint8_t>& bytes, BakedSlice* shard,
                   uint64_t* maps_at = nullptr);
Status readPlan(const std::string& path, BakePlan* plan);
Status readShard(const std::string& path, BakedSlice* shard, uint64_t* maps_at = nullptr);
// The `floats` floats of a shard's depth maps again, from their offset (decodeShard's
// `maps_at`): a merge that streams its shards reads them twice (kIo when it cannot).
Status readShardMaps(const std::string& path, uint64_t maps_at, size_t floats, std::vector<float>* maps);

}  // namespace probebake
