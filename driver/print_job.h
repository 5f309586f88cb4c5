#pragma once
// A print job as a driver runs it: read the model, run the core stages, then export the slices
// in an output format into a job folder (DESIGN section 5), atomically through DIR.partial/.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/job/job.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// What the job produced.
struct PrintJobResult {
  std::filesystem::path out;
  int slices = 0;
  int object_slices = 0;
  std::array<int, 3> voxels{0, 0, 0};
  std::vector<uint64_t> material_voxels;  ///< per profile material
  size_t surface_samples = 0;
  double seconds = 0.0;
};

/// One job: created from a model file or an in-memory scene, run, then exported.
class PrintJob {
 public:
  /// Reads the model (throws InputError naming the file when it cannot).
  PrintJob(const std::filesystem::path& model, PrinterProfile profile, JobSettings settings,
           Diagnostics& diagnostics);
  /// Takes a scene that a host built in memory; `stem` names the outputs.
  PrintJob(Scene scene, std::string stem, PrinterProfile profile, JobSettings settings,
           Diagnostics& diagnostics);

  /// Runs the stages up to the solution (checks, placement, voxelize, correspondences, ...).
  void run(Interrupter& interrupter);
  /// Halftones and writes the job folder `out` in output format `format_id`: built in
  /// `<out>.partial/`, renamed at the end, removed on failure or cancellation. An existing `out`
  /// is an OutputError unless `force`. Needs run() first.
  PrintJobResult export_to(const std::string& format_id, const std::filesystem::path& out,
                           bool force, Interrupter& interrupter);
  /// The manifest of the last export (empty before).
  const nlohmann::json& manifest() const { return manifest_; }
  /// What the job's stages found (surface samples, stage timings), for the report.
  nlohmann::json report() const;
  /// Recorded in the manifest.
  void set_command_line(std::string command_line) { command_line_ = std::move(command_line); }
  const PrinterProfile& profile() const { return profile_; }
  bool has_run() const { return prepared_ != nullptr; }

 private:
  std::filesystem::path model_;
  std::string stem_;
  PrinterProfile profile_;
  JobSettings settings_;
  Diagnostics& diagnostics_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<PreparedJob> prepared_;
  std::string command_line_;
  nlohmann::json manifest_;
  double run_seconds_ = 0.0;
};

}  // namespace unscatter
