#include "driver/cli_progress.h"

#include <unistd.h>

namespace unscatter {
CliProgress::CliProgress(bool quiet) : tty_(isatty(STDERR_FILENO) != 0), quiet_(quiet) {}

void CliProgress::start(const char* stage) {
  std::lock_guard<std::mutex> lock(mutex_);
  stage_ = stage;
  last_percent_ = -1;
  stage_started_ = std::chrono::steady_clock::now();
  if (quiet_) return;
  if (tty_) {
    draw(0);
  } else {
    std::fprintf(stderr, "[%s] started\n", stage);
  }
}

void CliProgress::end() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (quiet_) return;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_started_).count();
  if (tty_) {
    draw(100);
    std::fprintf(stderr, " %.1f s\n", seconds);
    line_open_ = false;
  } else {
    std::fprintf(stderr, "[%s] done in %.1f s\n", stage_.c_str(), seconds);
  }
}

bool CliProgress::wasInterrupted(int percent) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!quiet_ && percent >= 0 && percent != last_percent_) {
    if (tty_) {
      draw(percent);
    } else if (percent / 10 != last_percent_ / 10 && percent < 100) {
      std::fprintf(stderr, "[%s] %d%%%s\n", stage_.c_str(), percent, time_left(percent).c_str());
    }
    last_percent_ = percent;
  }
  return false;
}

std::string CliProgress::stage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stage_;
}

void CliProgress::clear_line() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (line_open_) {
    std::fprintf(stderr, "\n");
    line_open_ = false;
  }
}

std::string CliProgress::time_left(int percent) const {
  // Stages report evenly spread work (slices, iterations, samples): the rate so far is the
  // estimate, once there is enough of it to go by.
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_started_).count();
  if (percent < 5 || percent >= 100 || elapsed < 2.0) return "";
  const double left = elapsed * double(100 - percent) / double(percent);
  char text[48];
  if (left < 90.0)
    std::snprintf(text, sizeof text, " (about %.0f s left)", left);
  else
    std::snprintf(text, sizeof text, " (about %.0f min left)", left / 60.0);
  return text;
}

void CliProgress::draw(int percent) {
  constexpr int kWidth = 30;
  const int filled = kWidth * percent / 100;
  std::string bar(size_t(filled), '#');
  bar.append(size_t(kWidth - filled), '.');
  // The estimate can grow shorter than the line before it: pad it.
  std::fprintf(stderr, "\r%-16s [%s] %3d%%%-24s", stage_.c_str(), bar.c_str(), percent,
               percent < 100 ? time_left(percent).c_str() : "");
  std::fflush(stderr);
  line_open_ = true;
}

}  // namespace unscatter
