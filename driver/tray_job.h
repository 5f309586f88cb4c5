#pragma once
// Several print jobs printed together on one tray, written as one slice stack and one job
// folder (DESIGN section 5): each part keeps its own job (texture, mode, report), copies of one
// job share its solution and its halftoning, and the slices hold every part at its place.
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/tray/tray_layout.h"
#include "driver/print_job.h"

namespace unscatter {

/// A tray of parts. The jobs it is given must have run and must outlive it.
class TrayJob {
 public:
  explicit TrayJob(Diagnostics& diagnostics) : diagnostics_(diagnostics) {}

  /// Adds one copy of `job` with its box (clear coat included) starting at `position_mm` on the
  /// tray, or unplaced (arrange() places it). The same job added again is another copy. Throws
  /// Error when the job has not run, InputError when its printer differs from the first part's.
  void add_part(const PrintJob& job, std::optional<std::array<double, 2>> position_mm);
  /// Places every part automatically (arrange_on_tray), `gap_mm` apart.
  void arrange(double gap_mm = 5.0);
  /// Halftones and writes the tray's job folder `out` in format `format_id`, atomically (built
  /// in `<out>.partial/`, removed on failure or cancellation); each job's report goes to
  /// parts/NN-<stem>/. Throws InputError when a part is unplaced, leaves the tray or overlaps
  /// another; OutputError when `out` exists and not `force`.
  PrintJobResult export_to(const std::string& format_id, const std::filesystem::path& out,
                           bool force, Interrupter& interrupter);
  /// The manifest of the last export (empty before).
  const nlohmann::json& manifest() const { return manifest_; }
  void set_command_line(std::string command_line) { command_line_ = std::move(command_line); }
  size_t part_count() const { return parts_.size(); }

 private:
  struct Part {
    const PrintJob* job = nullptr;
    std::optional<TrayOffset> offset;
  };
  std::vector<TrayFootprint> footprints() const;

  Diagnostics& diagnostics_;
  std::vector<Part> parts_;
  std::string command_line_;
  nlohmann::json manifest_;
};

}  // namespace unscatter
