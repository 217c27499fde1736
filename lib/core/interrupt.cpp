// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/interrupt.h"

#include <atomic>
#include <csignal>

namespace probebake {
namespace {

std::atomic<bool> g_flag{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void onInterrupt(int) { g_flag.store(true, std::memory_order_relaxed); }

}  // namespace

bool interrupted() { return g_flag.load(std::memory_order_relaxed); }

void installInterruptHandlers() {
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

Status checkInterrupted(const std::string& what) {
  if (!interrupted()) return Status::ok();
  return {ErrorCode::kInterrupted, "interrupted: " + what};
}

}  // namespace probebake
