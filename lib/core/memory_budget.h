// SPDX-License-Identifier: AGPL-3.0-or-later
// How much memory this process may still use, and a check of an estimate against it, so a
// bake larger than the machine stops before the work with one line (exit 71) instead of
// running out half-way or being killed by the kernel.
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"

namespace probebake {

// The smallest of: MemAvailable (/proc/meminfo), the cgroup's memory.max less its
// memory.current, and RLIMIT_AS less this process's VmSize. UINT64_MAX when none is known.
uint64_t availableMemoryBytes();

// kNoMemory "out of memory: WHAT needs an estimated X GB, Y GB is available; ADVICE" when
// `needed` exceeds `available`.
Status checkMemory(const std::string& what, uint64_t needed, uint64_t available,
                   const std::string& advice);

// This process's peak resident memory since the last resetPeakResident() (VmHWM), and the
// largest peak of any child it waited for (TetGen's); 0 where the system does not say.
uint64_t peakResidentBytes();
uint64_t peakChildResidentBytes();
// Starts a new peak at the current resident size (/proc/self/clear_refs), so each stage's peak
// is its own; false where the kernel does not allow it (the peak then runs on).
bool resetPeakResident();

// "1.23 GB" (10^9 bytes), "456 MB" below one GB.
std::string formatBytes(uint64_t bytes);

}  // namespace probebake
