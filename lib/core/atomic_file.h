// Atomic file replacement: write a temporary file beside the target, fsync it, rename it over
// the target, fsync the folder. A failed or interrupted run leaves the earlier file intact.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace probebake {

// A temporary path in the same folder as `target` (so rename is atomic), unique per process.
std::string temporaryPathFor(const std::string& target);

// Flushes an already written file to disk.
Status syncFile(const std::string& path);

// Renames `temporary` over `target` and syncs the folder.
Status commitFile(const std::string& temporary, const std::string& target);

// Writes `bytes` to `temporary` and syncs it (the first half of an atomic replace). Errors
// name `target`, the file the user asked for.
Status writeTemporary(const std::string& temporary, const std::string& target,
                      const std::vector<uint8_t>& bytes);

// Reads a whole file (for probe files and positions).
Status readFile(const std::string& path, std::vector<uint8_t>* bytes);

}  // namespace probebake
