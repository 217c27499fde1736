// SPDX-License-Identifier: AGPL-3.0-or-later
// The user's request to stop a run (SIGINT, SIGTERM). Every verb installs the handlers; long
// stages poll the flag, and no output is committed once it is set, so a stopped run exits 130
// with nothing written and every earlier output intact (README "Exit codes").
#pragma once

#include <string>

#include "core/status.h"

namespace probebake {

// SIGINT and SIGTERM set the flag interrupted() reads from here on (never cleared).
void installInterruptHandlers();
bool interrupted();
// kInterrupted naming what was not done ("probes.bin not written") once the flag is set.
Status checkInterrupted(const std::string& what);

}  // namespace probebake
