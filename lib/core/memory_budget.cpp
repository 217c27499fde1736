// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/memory_budget.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace probebake {
namespace {

// The value after `key` in a "Key:   123 kB" file (/proc/meminfo, /proc/self/status), bytes.
uint64_t kilobyteField(const char* path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) != 0) continue;
    std::istringstream fields(line.substr(key.size()));
    uint64_t kb = 0;
    if (fields >> kb) return kb * 1024;
  }
  return UINT64_MAX;
}

uint64_t numberIn(const char* path) {
  std::ifstream in(path);
  uint64_t v = 0;
  if (in >> v) return v;
  return UINT64_MAX;  // absent, or "max"
}

}  // namespace

uint64_t availableMemoryBytes() {
  uint64_t available = kilobyteField("/proc/meminfo", "MemAvailable:");
  const uint64_t cgroup_max = numberIn("/sys/fs/cgroup/memory.max");
  const uint64_t cgroup_now = numberIn("/sys/fs/cgroup/memory.current");
  if (cgroup_max != UINT64_MAX && cgroup_now != UINT64_MAX)
    available = std::min(available, cgroup_max > cgroup_now ? cgroup_max - cgroup_now : 0);
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    const uint64_t used = kilobyteField("/proc/self/status", "VmSize:");
    const uint64_t limit = uint64_t(as.rlim_cur);
    if (used != UINT64_MAX) available = std::min(available, limit > used ? limit - used : 0);
  }
  return available;
}

std::string formatBytes(uint64_t bytes) {
  char text[32];
  if (bytes >= 1000000000ull)
    std::snprintf(text, sizeof text, "%.2f GB", double(bytes) / 1e9);
  else
    std::snprintf(text, sizeof text, "%.0f MB", double(bytes) / 1e6);
  return text;
}

Status checkMemory(const std::string& what, uint64_t needed, uint64_t available,
                   const std::string& advice) {
  if (needed <= available) return Status::ok();
  return {ErrorCode::kNoMemory, "out of memory: " + what + " needs an estimated " +
                                    formatBytes(needed) + ", " + formatBytes(available) +
                                    " is available; " + advice};
}

uint64_t peakResidentBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return uint64_t(std::strtoull(line.c_str() + 6, nullptr, 10)) * 1024;
  return 0;
}

uint64_t peakChildResidentBytes() {
  rusage ru{};
  if (getrusage(RUSAGE_CHILDREN, &ru) != 0) return 0;
  return uint64_t(ru.ru_maxrss) * 1024;
}

bool resetPeakResident() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return bool(out);
}

}  // namespace probebake
