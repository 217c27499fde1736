// SPDX-License-Identifier: AGPL-3.0-or-later
// The one sink through which lib/ talks to the user: stage lines, warnings, a progress bar.
// Thread-safe: the bake reports progress from worker threads.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace probebake {

// A warning as it was found: which file, where in it (a JSON pointer; empty when not in a
// document), what, and its stable code (docs/runtime_and_outputs.md "Warnings": W1xx import, W2xx placement, W3xx
// cells). text() is the one line a user sees: "file: /pointer: message [Wnnn]".
struct Warning {
  std::string file, pointer, message, code;
  std::string text() const;
};

// A run's one error line: "error: MESSAGE" on stderr, or under --progress json the event
// {"event": "error", "message": MESSAGE}, so a pipeline reading events sees why it stopped.
void printError(const std::string& message);
// Errors as events from here on (set from the command line before anything can fail).
void setErrorsAsEvents(bool on);

class Reporter {
 public:
  // kJson: one JSON object per line on stderr for every stage, warning and (at most twice a
  // second) progress update, for pipelines: {"event": "stage"|"warning"|"progress", ...}.
  enum class Mode { kQuiet, kLines, kBar, kJson };
  explicit Reporter(Mode mode, bool verbose = false) : mode_(mode), verbose_(verbose) {}
  // kBar when stderr is a terminal, kLines otherwise, kQuiet when quiet.
  static Mode modeForStderr(bool quiet);

  void stage(const std::string& text);
  // Warnings are deduplicated by text and counted; in quiet mode they are still collected.
  void warning(Warning w);
  void warning(const std::string& code, const std::string& message) {
    warning(Warning{{}, {}, message, code});
  }
  void progress(uint64_t done, uint64_t total, uint64_t rays);
  void finishProgress();
  const std::vector<Warning>& warnings() const { return warnings_; }

 private:
  Mode mode_;
  bool verbose_ = false;  // stage lines carry the seconds since the run began
  std::chrono::steady_clock::time_point run_start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::vector<Warning> warnings_;
  std::map<std::string, int> warning_counts_;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_{}, last_draw_{};
  bool bar_drawn_ = false;
};

}  // namespace probebake
