#pragma once
// Progress and cancellation for long operations, in the style of OpenVDB's interrupters:
// an operation calls start(stage) once, wasInterrupted(percent) often, and end() when done.
#include <functional>
#include <string>
#include <vector>

namespace unscatter {

/// Receives progress from long operations and may ask them to stop.
class Interrupter {
 public:
  virtual ~Interrupter() = default;
  /// A named stage begins.
  virtual void start(const char* stage) { (void)stage; }
  /// The current stage is done.
  virtual void end() {}
  /// Reports progress in percent (-1 when unknown); returns true when the operation must stop.
  virtual bool wasInterrupted(int percent = -1) {
    (void)percent;
    return false;
  }
};

/// An interrupter that never interrupts and reports nothing.
inline Interrupter& null_interrupter() {
  static Interrupter instance;
  return instance;
}

/// Collects warnings (a missing texture, a skipped primitive) and forwards them to a sink.
class Diagnostics {
 public:
  using Sink = std::function<void(const std::string&)>;
  explicit Diagnostics(Sink sink = {}) : sink_(std::move(sink)) {}
  /// Records a one-line warning.
  void warn(const std::string& message) {
    warnings_.push_back(message);
    if (sink_) sink_(message);
  }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  Sink sink_;
  std::vector<std::string> warnings_;
};

}  // namespace unscatter
