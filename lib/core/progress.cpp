// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/progress.h"
#include "core/json_text.h"

#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

namespace probebake {
namespace {

// --progress json: one event object per stderr line.
void printEvent(const nlohmann::json& event) {
  std::fprintf(stderr, "%s\n", jsonText(event).c_str());
}

bool g_errors_as_events = false;

}  // namespace

void setErrorsAsEvents(bool on) { g_errors_as_events = on; }

void printError(const std::string& message) {
  if (g_errors_as_events)
    printEvent({{"event", "error"}, {"message", message}});
  else
    std::fprintf(stderr, "error: %s\n", message.c_str());
}

Reporter::Mode Reporter::modeForStderr(bool quiet) {
  if (quiet) return Mode::kQuiet;
  return isatty(STDERR_FILENO) ? Mode::kBar : Mode::kLines;
}

void Reporter::stage(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  stage_ = text;
  stage_start_ = std::chrono::steady_clock::now();
  if (mode_ == Mode::kQuiet) return;
  const double t = std::chrono::duration<double>(stage_start_ - run_start_).count();
  if (mode_ == Mode::kJson) {
    printEvent({{"event", "stage"}, {"text", text}, {"seconds", t}});
    return;
  }
  if (bar_drawn_) std::fputs("\n", stderr);
  bar_drawn_ = false;
  if (verbose_)
    std::fprintf(stderr, "probebake: [%7.2fs] %s\n", t, text.c_str());
  else
    std::fprintf(stderr, "probebake: %s\n", text.c_str());
}

std::string Warning::text() const {
  std::string t;
  if (!file.empty()) t += file + ": ";
  if (!pointer.empty()) t += pointer + ": ";
  return t + message + (code.empty() ? "" : " [" + code + "]");
}

void Reporter::warning(Warning w) {
  const std::string text = w.text();
  std::lock_guard<std::mutex> lock(mutex_);
  if (warning_counts_[text]++ > 0) return;
  warnings_.push_back(std::move(w));
  if (mode_ == Mode::kQuiet) return;
  if (mode_ == Mode::kJson) {
    const Warning& k = warnings_.back();
    printEvent({{"event", "warning"}, {"code", k.code}, {"file", k.file},
                {"pointer", k.pointer}, {"message", k.message}});
    return;
  }
  if (bar_drawn_) std::fputs("\n", stderr);
  bar_drawn_ = false;
  std::fprintf(stderr, "warning: %s\n", text.c_str());
}

void Reporter::progress(uint64_t done, uint64_t total, uint64_t rays) {
  if (mode_ != Mode::kBar && mode_ != Mode::kJson) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const auto interval = std::chrono::milliseconds(mode_ == Mode::kJson ? 500 : 100);
  if (done < total && now - last_draw_ < interval) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - stage_start_).count();
  const double rate = elapsed > 0 ? double(rays) / elapsed : 0.0;
  const double left = done > 0 ? elapsed * double(total - done) / double(done) : 0.0;
  if (mode_ == Mode::kJson) {
    printEvent({{"event", "progress"}, {"stage", stage_}, {"done", done}, {"total", total},
                {"rays", rays}, {"rays_per_second", rate}, {"seconds_left", left}});
    return;
  }
  constexpr int kWidth = 30;
  const int filled = total ? int(kWidth * done / total) : kWidth;
  std::string bar(size_t(filled), '#');
  bar.resize(kWidth, '-');
  std::fprintf(stderr, "\r  [%s] %llu/%llu probes  %.2f Mrays/s  %.0fs left   ", bar.c_str(),
               (unsigned long long)done, (unsigned long long)total, rate * 1e-6, left);
  bar_drawn_ = true;
}

void Reporter::finishProgress() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (bar_drawn_) std::fputs("\n", stderr);
  bar_drawn_ = false;
}

}  // namespace probebake
