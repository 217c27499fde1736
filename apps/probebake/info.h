// `probebake info probes.bin [--json]`: what a probe file holds.
#pragma once

#include <string>

namespace probebake {

int runInfo(const std::string& path, bool json);

}  // namespace probebake
