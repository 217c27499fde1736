// SPDX-License-Identifier: AGPL-3.0-or-later
#include "output/outputs.h"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <utility>

#include "core/atomic_file.h"
#include "core/interrupt.h"
#include "output/debug_images.h"
#include "output/report.h"

namespace probebake {
namespace {

using Staged = std::vector<std::pair<std::string, std::string>>;  // temporary, target

// Each placement record as a disc in the slices' placement channel (debug_images.h kinds),
// within half its local spacing of the plane (markers and given positions: the default).
std::vector<SliceMark> placementMarks(const Placement& placed) {
  std::vector<SliceMark> marks;
  for (const auto& r : placed.probes) {
    const float kind = r.source == ProbeSource::kMarker        ? 7.0f
                       : r.source == ProbeSource::kRefined     ? 6.0f
                       : r.status == ProbeStatus::kValid       ? 1.0f
                       : r.status == ProbeStatus::kRelocated   ? 2.0f
                       : r.status == ProbeStatus::kInside      ? 3.0f
                       : r.status == ProbeStatus::kBelowGround ? 8.0f
                       : r.status == ProbeStatus::kMerged      ? 4.0f
                                                               : 5.0f;
    const glm::vec3& at = r.kept() ? r.position : r.candidate;
    marks.push_back({{at.x, at.y, at.z}, r.spacing > 0 ? 0.5f * r.spacing : 0.0f, kind});
  }
  return marks;
}

class Stager {
 public:
  // Writes one output as a temporary beside `target`.
  Status stage(const std::string& target,
               const std::function<Status(const std::string& temporary)>& write) {
    const std::string tmp = temporaryPathFor(target);
    PB_RETURN_IF_ERROR(claimTemporary(tmp, target));
    staged_.emplace_back(tmp, target);  // removed by discard() if anything fails from here
    return write(tmp);
  }
  Status stageBytes(const std::string& target, const std::string& text) {
    return stage(target, [&](const std::string& tmp) {
      return writeTemporaryFrom(tmp, target, [&](const ByteSink& sink) {  // no copy of the text
        return sink(reinterpret_cast<const uint8_t*>(text.data()), text.size());
      });
    });
  }
  // A folder this run creates is removed again, when empty, by discard().
  Status makeFolder(const std::string& dir) {
    std::error_code ec;
    if (std::filesystem::create_directories(dir, ec)) made_ = dir;
    if (ec) return {ErrorCode::kIo, dir + ": cannot create folder: " + ec.message()};
    return Status::ok();
  }
  void discard() {
    for (const auto& s : staged_) std::remove(s.first.c_str());
    staged_.clear();
    std::error_code ec;
    if (!made_.empty()) std::filesystem::remove(made_, ec);  // only if empty
  }
  const Staged& staged() const { return staged_; }

 private:
  Staged staged_;
  std::string made_;
};

// Stages every output but the one named "-" (kStdout): the report's text is kept in
// `to_stdout`, and the probe file is written there last, by writeOutputs. The probe file
// streams to its temporary as it is encoded, never whole in memory.
Status stageAll(const PipelineSettings& settings, BakeOutputs& out, const Reporter& reporter,
                const PipelineResult& result, Stager* stager, std::vector<uint8_t>* to_stdout) {
  if (settings.output_path != kStdout)
    PB_RETURN_IF_ERROR(stager->stage(settings.output_path, [&](const std::string& tmp) {
      return writeTemporaryFrom(tmp, settings.output_path, [&](const ByteSink& put) {
        return writeProbeFile(out.file, put, nullptr);  // its structure is checked before
      });
    }));
  if (!settings.debug_dir.empty()) {
    PB_RETURN_IF_ERROR(stager->makeFolder(settings.debug_dir));
    const std::vector<std::pair<std::string, std::string>> header = {
        {"probebake:tool", "probebake " PROBEBAKE_VERSION}, {"probebake:settings", out.file.metadata}};
    const auto images = debugImages(out.file, std::move(out.view), settings.debug_probes,
                                    settings.reference_path.empty() ? nullptr : &out.reference,
                                    placementMarks(result.placed), header);
    for (const auto& [name, image] : images) {
      const std::string target = (std::filesystem::path(settings.debug_dir) / name).string();
      PB_RETURN_IF_ERROR(stager->stage(target, [&](const std::string& tmp) {
        return writeExrTemporary(image, tmp, target);
      }));
      if (settings.png) {
        const std::string png = target.substr(0, target.size() - 4) + ".png";
        PB_RETURN_IF_ERROR(stager->stage(png, [&](const std::string& tmp) {
          return writePngPreviewTemporary(image, tmp, png);
        }));
      }
    }
    // Where every candidate went and why, for the artist (and the slices' marks).
    PB_RETURN_IF_ERROR(stager->stageBytes(
        (std::filesystem::path(settings.debug_dir) / "placement.json").string(),
        placementJson(result.placed)));
  }
  if (!settings.report_path.empty()) {
    const std::string text = reportJson(settings, result, out.file, reporter.warnings());
    if (settings.report_path == kStdout)
      to_stdout->assign(text.begin(), text.end());
    else
      PB_RETURN_IF_ERROR(stager->stageBytes(settings.report_path, text));
  }
  return Status::ok();
}

}  // namespace

std::vector<std::string> outputPaths(const PipelineSettings& s) {
  std::vector<std::string> out = {s.output_path};
  if (!s.debug_dir.empty()) {
    for (const auto& name : debugImageNames(s.debug_probes, !s.reference_path.empty())) {
      const std::string exr = (std::filesystem::path(s.debug_dir) / name).string();
      out.push_back(exr);
      if (s.png) out.push_back(exr.substr(0, exr.size() - 4) + ".png");
    }
    out.push_back((std::filesystem::path(s.debug_dir) / "placement.json").string());
  }
  if (!s.report_path.empty()) out.push_back(s.report_path);
  return out;
}

Status writeOutputs(const PipelineSettings& settings, BakeOutputs out,
                    const Reporter& reporter, PipelineResult* result) {
  // Never write what the reader refuses: non-finite SH or depth moments come from inputs
  // beyond float range (a light of 1e38 cd, a scene 1e13 units across). Checked on the file's
  // arrays before anything is staged, so the bytes need not be held to be decoded.
  if (const std::string e = probeFileStructureError(out.file); !e.empty())
    return {ErrorCode::kInternal, "encoding probes.bin failed: " + e};
  if (const std::string e = probeFileValueError(out.file); !e.empty())
    return {ErrorCode::kBadInput, settings.scene_path + ": the bake's result cannot be stored (" + e +
                                      "); the scene's lights or size are beyond what float32 "
                                      "probes can hold"};
  Stager stager;
  std::vector<uint8_t> to_stdout;
  const Status staging = stageAll(settings, out, reporter, *result, &stager, &to_stdout);
  if (!staging.isOk()) {
    stager.discard();
    return staging;
  }
  // What goes to stdout goes first: a full disk or a closed pipe there is an error before
  // any file is replaced. Then, unless the run was stopped, every file at once.
  Status s = checkInterrupted(settings.output_path + " not written");
  if (s.isOk() && settings.output_path == kStdout) {
    // Its structure was checked before staging, so only stdout can refuse.
    const bool ok = writeProbeFile(out.file, [](const uint8_t* data, size_t size) {
      return !interrupted() && std::fwrite(data, 1, size, stdout) == size;
    }, nullptr);
    if (!ok || std::fflush(stdout) != 0)
      s = interrupted() ? checkInterrupted("stdout not written in full")
                        : Status{ErrorCode::kIo, "stdout: write failed"};
  } else if (s.isOk() && !to_stdout.empty()) {
    s = writeToStdout(to_stdout.data(), to_stdout.size());
  }
  if (s.isOk()) s = checkInterrupted(settings.output_path + " not written");
  if (!s.isOk()) {
    stager.discard();
    return s;
  }
  for (const auto& [tmp, target] : stager.staged()) {
    s = commitFile(tmp, target);
    if (!s.isOk()) {
      stager.discard();
      return s;
    }
    result->written.push_back(target);
  }
  if (settings.output_path == kStdout || !to_stdout.empty()) result->written.push_back("stdout");
  return Status::ok();
}

}  // namespace probebake
