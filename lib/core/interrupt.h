// SPDX-License-Identifier: AGPL-3.0-or-later
// The user's request to stop a run (SIGINT, SIGTERM). Every verb installs the handlers; long
// stages poll the flag, and no output is committed once it is set, so a stopped run exits 130
// with nothing written and every earlier output intact (README "Exit codes").
#pragma once

#include <atomic>
#include <string>

#include "core/status.h"

namespace probebake {

// Set by the handlers; never cleared.
std::atomic<bool>& interruptFlag();
// SIGINT and SIGTERM set interruptFlag() from here on.
void installInterruptHandlers();
inline bool interrupted() { return interruptFlag().load(std::memory_order_relaxed); }
// kInterrupted naming what was not done ("probes.bin not written") once the flag is set.
Status checkInterrupted(const std::string& what);

}  // namespace probebake
