#pragma once
// A print job as a driver runs it: read the model, run the core stages, then export the slices
// in an output format into a job folder (DESIGN section 5), atomically through DIR.partial/.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/job/evaluation.h"
#include "core/job/job.h"
#include "core/profile/printer_profile.h"
#include "driver/checkpoint.h"
#include "formats/chart_json.h"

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

/// Everything a job needs to be rebuilt, as the manifest records it.
nlohmann::json settings_json(const JobSettings& settings);

/// The profile as a manifest names it (id, name, file).
nlohmann::json profile_manifest_json(const PrinterProfile& profile);
/// The manifest's material list: name, role, label colour and voxel count of each material.
nlohmann::json materials_manifest_json(const PrinterProfile& profile,
                                       const std::vector<uint64_t>& voxels);

/// Sets the manifest's description of the slice stack: voxels, voxel_size_mm, slice_count and
/// object_slices of `printer`.
void set_printer_grid_json(nlohmann::json& manifest, const PrinterGrid& printer);
/// Writes `manifest` as `folder`/job.json; throws OutputError naming the file.
void write_manifest_file(const std::filesystem::path& folder, const nlohmann::json& manifest);

/// One job: created from a model file or an in-memory scene, run, then exported.
class PrintJob {
 public:
  /// Reads the model (throws InputError naming the file when it cannot).
  PrintJob(const std::filesystem::path& model, PrinterProfile profile, JobSettings settings,
           Diagnostics& diagnostics);
  /// Takes a scene that a host built in memory; `stem` names the outputs.
  PrintJob(Scene scene, std::string stem, PrinterProfile profile, JobSettings settings,
           Diagnostics& diagnostics);

  /// Names the job folder before run(): a compensate job then checkpoints every iteration into
  /// `<out>.partial/`, and with `resume` continues the checkpoint found there (InputError when
  /// there is none or it is of another model, profile or settings).
  void set_output(const std::filesystem::path& out, bool force, bool resume);
  /// Runs the stages up to the final solution (checks, placement, voxelize, gamut map,
  /// correspondences, initialization and, in compensate mode, the refinement loop).
  void run(Interrupter& interrupter);
  /// Halftones and writes the job folder `out` in output format `format_id`: built in
  /// `<out>.partial/`, renamed at the end, removed on failure or cancellation. An existing `out`
  /// is an OutputError unless `force`. Needs run() first.
  PrintJobResult export_to(const std::string& format_id, const std::filesystem::path& out,
                           bool force, Interrupter& interrupter);
  /// The manifest of the last export (empty before).
  const nlohmann::json& manifest() const { return manifest_; }
  /// What the manifest says of this job's part: model, mode, settings, repair, dimensions.
  /// Needs run() first.
  nlohmann::json part_json() const;
  /// Writes the job's report files (report.json, report_samples.tsv, report.html and its
  /// pictures, when the job was predicted) and its chart description into `folder`.
  void write_reports(const std::filesystem::path& folder, Interrupter& interrupter) const;
  /// The name of the job's outputs (the model file's stem).
  const std::string& stem() const { return stem_; }
  const std::filesystem::path& model() const { return model_; }
  Diagnostics& diagnostics() const { return diagnostics_; }
  /// What the job's stages found (surface samples, stage timings), for the report.
  nlohmann::json report() const;
  /// Recorded in the manifest.
  void set_command_line(std::string command_line) { command_line_ = std::move(command_line); }
  const PrinterProfile& profile() const { return profile_; }
  const JobSettings& settings() const { return settings_; }
  /// The stages' outputs (null before run()).
  JobState* state() { return prepared_.get(); }
  const JobState* state() const { return prepared_.get(); }
  /// Whether run() went to its end (not cancelled, not failed).
  bool has_run() const { return finished_; }

 private:
  nlohmann::json refine_json() const;
  JobFingerprint fingerprint() const;
  void evaluate(Interrupter& interrupter);
  nlohmann::json quality_json() const;

  std::filesystem::path model_;
  std::string stem_;
  PrinterProfile profile_;
  JobSettings settings_;
  Diagnostics& diagnostics_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<JobState> prepared_;
  std::string command_line_;
  nlohmann::json manifest_;
  double run_seconds_ = 0.0;
  double refine_seconds_ = 0.0;
  std::filesystem::path out_;
  bool force_ = false, resume_ = false, checkpointing_ = false;
  bool finished_ = false;                  ///< run() reached its end
  std::optional<ChartDescription> chart_;  ///< the model's FILE.chart.json, when there is one
  std::filesystem::path chart_path_;
  std::optional<SolutionEvaluation> evaluation_;         ///< of the printed solution
  std::optional<SolutionEvaluation> direct_evaluation_;  ///< of the direct mode's solution
};

}  // namespace unscatter
