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
      std::fprintf(stderr, "[%s] %d%%\n", stage_.c_str(), percent);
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

void CliProgress::draw(int percent) {
  constexpr int kWidth = 30;
  const int filled = kWidth * percent / 100;
  std::string bar(size_t(filled), '#');
  bar.append(size_t(kWidth - filled), '.');
  std::fprintf(stderr, "\r%-16s [%s] %3d%%", stage_.c_str(), bar.c_str(), percent);
  std::fflush(stderr);
  line_open_ = true;
}

}  // namespace unscatter
