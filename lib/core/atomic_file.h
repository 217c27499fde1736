// SPDX-License-Identifier: AGPL-3.0-or-later
// Atomic file replacement: write a temporary file beside the target, fsync it, rename it over
// the target, fsync the folder. A failed or interrupted run leaves the earlier file intact.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/status.h"

namespace probebake {

// A temporary path in the same folder as `target` (so rename is atomic), unique per process.
std::string temporaryPathFor(const std::string& target);

// Creates `temporary` afresh as an empty regular file of ours: whatever stood at that name (a
// leftover, or a symlink planted to redirect the write) is removed first, and the creation is
// exclusive and follows no link. Call before any writer opens the temporary.
Status claimTemporary(const std::string& temporary, const std::string& target);

// Flushes an already written file to disk.
Status syncFile(const std::string& path);

// Renames `temporary` over `target` and syncs the folder.
Status commitFile(const std::string& temporary, const std::string& target);

// Writes `bytes` to `temporary` and syncs it (the first half of an atomic replace). Errors
// name `target`, the file the user asked for.
Status writeTemporary(const std::string& temporary, const std::string& target,
                      const std::vector<uint8_t>& bytes);
// The same, from bytes made as they are written: `produce` hands each piece to the sink in
// order and returns false when it cannot make them (kInternal; the temporary is removed).
using ByteSink = std::function<bool(const uint8_t* data, size_t size)>;
Status writeTemporaryFrom(const std::string& temporary, const std::string& target,
                          const std::function<bool(const ByteSink&)>& produce);

// The three steps in one, for a single output: claim a temporary, `write` it, commit it over
// `target` (the temporary is removed on failure).
Status writeAtomically(const std::string& target,
                       const std::function<Status(const std::string& temporary)>& write);
Status writeFileAtomically(const std::string& target, const std::string& text);

// The output path that means stdout ("-o -", "--report -").
inline constexpr const char* kStdout = "-";

// An output is replaced by rename: what is there now must be a regular file (or a link to
// one, or nothing; else kUsage), and its folder must exist (kIo; `made_dir`, a folder the
// writer creates, is exempt).
Status checkOutputFile(const std::string& path, const std::string& made_dir = "");
// Every output of a run (empty and "-" skipped) checked as above, and none may replace one of
// `inputs` or another output (kUsage), the error naming it.
Status checkOutputFiles(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs,
                        const std::string& made_dir = "");

// Writes `size` bytes to stdout and flushes it (kIo "stdout: write failed" on error).
Status writeToStdout(const void* data, size_t size);

// Reads a whole regular file (for probe files and positions); a FIFO, device or folder is
// refused without blocking. With `check_head`, the first `head_size` bytes (fewer in a
// shorter file) are read and checked first, with the file's size, so a file of the wrong kind
// or of another size than its header declares is refused before the rest is read; a non-empty
// string it returns is the error (kBadInput, prefixed by the path).
using HeadCheck = std::function<std::string(const uint8_t* head, size_t size, uint64_t file_size)>;
Status readFile(const std::string& path, std::vector<uint8_t>* bytes, size_t head_size = 0,
                const HeadCheck& check_head = nullptr);

}  // namespace probebake
