#pragma once
// Progress on the terminal: a bar with the stage name on a tty, plain lines otherwise, each
// with an estimate of the stage's time left.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

#include "core/common/interrupter.h"

namespace unscatter {

/// Draws progress on stderr (cancellation is the host's cancel flag, not this class's).
class CliProgress : public Interrupter {
 public:
  explicit CliProgress(bool quiet = false);
  void start(const char* stage) override;
  void end() override;
  bool wasInterrupted(int percent = -1) override;
  /// The stage running now (for error messages).
  std::string stage() const;
  /// Ends the current bar line before other output.
  void clear_line();

 private:
  void draw(int percent);
  /// " (about N s left)" from the stage's rate so far; empty while too early to tell.
  std::string time_left(int percent) const;
  mutable std::mutex mutex_;
  bool tty_;
  bool quiet_;
  std::string stage_;
  int last_percent_ = -1;
  bool line_open_ = false;
  std::chrono::steady_clock::time_point stage_started_;
};

}  // namespace unscatter
