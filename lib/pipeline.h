// The whole bake, stage by stage (DESIGN.md §2): import -> ray tracer -> placement -> bake ->
// cells -> probes.bin (+ debug images). The app fills PipelineSettings and calls runPipeline.
#pragma once

#include <string>
#include <vector>

#include "bake.h"
#include "gltf_import.h"
#include "image_io.h"
#include "placement.h"
#include "priority.h"
#include "progress.h"
#include "status.h"
#include "tetrahedralize.h"
#include "validity.h"

namespace probebake {

struct PipelineSettings {
  std::string scene_path;
  std::string output_path;
  std::string debug_dir;       // empty: no debug images
  std::string report_path;     // empty: no JSON report
  bool png = false;            // PNG previews beside the debug EXRs
  bool view_scene_camera = true;  // view.exr from the glTF camera when there is one
  std::vector<uint32_t> debug_probes;  // irradiance maps probe_<id>.exr for these probes
  std::string reference_path;  // a reference probes.bin at the same positions: error_atlas.exr
  std::string positions_path;  // JSON positions file (placement "positions"; auto picks it)
  std::string env_path;        // equirectangular environment map (replaces the sky colour)
  float env_intensity = 1.0f;
  float env_rotation = 0.0f;   // degrees about +Y
  ImportOptions import;
  PlacementSettings placement;
  PrioritySettings priority;   // prune / refine after the coarse bake (lib/priority.h)
  size_t evaluate_points = 0;  // held-out checkpoints for the report's interpolation error
  BakeSettings bake;
  int threads = 0;  // 0: all cores. Never changes the output bytes.
  bool sh_half = false;  // store SH as float16
  bool dering = false;   // per-probe window to non-negative irradiance (lib/dering.h)
  uint32_t visibility_resolution = 16;  // depth-moment map per probe (lib/visibility.h); 0: none
  // Probe feedback passes (indirect-noise reduction): 0 = off (full path tracing). K > 0 bakes
  // K + 1 passes of one-segment paths, each reading the previous pass's probes.
  uint32_t feedback_passes = 0;
};

struct PipelineResult {
  size_t probes = 0;
  uint64_t rays = 0;
  double bake_seconds = 0, total_seconds = 0;
  CellReport cells;
  ImportCounts counts;                // of the scene
  size_t materials = 0, lights = 0;
  std::string placement;
  size_t candidates = 0, relocated = 0;
  std::vector<glm::vec3> dropped;
  Placement placed;                   // every candidate and what became of it
  size_t pruned = 0, added = 0;       // by probe priority
  ErrorSummary evaluation_before, evaluation_after;  // held-out error, before/after priority
  std::vector<std::string> written;  // final paths, in write order
};

// Builds the probe file in memory for the given settings (no file written). With `view`
// non-null, also renders the scene view debug image (lib/scene_view.h).
Status bakeToProbeFile(const PipelineSettings& settings, Reporter& reporter, ProbeFile* file,
                       PipelineResult* result, Image* view = nullptr);

// Runs everything and writes the outputs atomically: either every output is replaced, or
// none is touched.
Status runPipeline(const PipelineSettings& settings, Reporter& reporter, PipelineResult* result);

}  // namespace probebake
