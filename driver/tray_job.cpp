#include "driver/tray_job.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/common/error.h"
#include "core/tray/tray_slices.h"
#include "formats/atomic_output.h"
#include "formats/output_format.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

// "Duck.glb (part 3)": the model and which of the tray's parts, as errors name it.
std::string part_name(const PrintJob& job, size_t index) {
  return job.model().filename().string() + " (part " + std::to_string(index + 1) + ")";
}

}  // namespace

void TrayJob::add_part(const PrintJob& job, std::optional<std::array<double, 2>> position_mm) {
  if (!job.has_run())
    throw Error(job.model().string() + ": run the job to its end before adding it to a tray");
  if (!parts_.empty()) {
    const PrinterProfile& first = parts_.front().job->profile();
    if (job.profile().id != first.id)
      throw InputError(part_name(job, parts_.size()) + ": printer profile " + job.profile().id +
                       " differs from the tray's (" + first.id + ")");
  }
  Part part;
  part.job = &job;
  if (position_mm) {
    const std::array<double, 2> at = *position_mm;
    const auto& tray = job.profile().tray_mm;
    // Checked before rounding to voxels, so no position wraps around into the tray.
    if (!(at[0] >= 0.0 && at[0] <= tray[0] && at[1] >= 0.0 && at[1] <= tray[1]))
      throw InputError(part_name(job, parts_.size()) + ": position (" + std::to_string(at[0]) +
                       ", " + std::to_string(at[1]) + ") mm is off the tray of " +
                       job.profile().id + " (" + std::to_string(int(tray[0])) + " x " +
                       std::to_string(int(tray[1])) + " mm)");
    part.offset = tray_offset_from_mm(at[0], at[1], job.profile());
  }
  parts_.push_back(part);
}

std::vector<TrayFootprint> TrayJob::footprints() const {
  std::vector<TrayFootprint> result;
  for (size_t i = 0; i < parts_.size(); ++i) {
    const PrinterGrid& printer = parts_[i].job->state()->printer;
    result.push_back({part_name(*parts_[i].job, i), printer.nx, printer.ny});
  }
  return result;
}

void TrayJob::arrange(double gap_mm) {
  if (parts_.empty()) throw InputError("the tray has no parts to arrange");
  const std::vector<TrayOffset> offsets =
      arrange_on_tray(footprints(), parts_.front().job->profile(), gap_mm);
  for (size_t i = 0; i < parts_.size(); ++i) parts_[i].offset = offsets[i];
}

PrintJobResult TrayJob::export_to(const std::string& format_id, const fs::path& requested_out,
                                  bool force, Interrupter& interrupter) {
  if (parts_.empty()) throw InputError("the tray has no parts");
  manifest_ = nlohmann::json();
  const auto started = std::chrono::steady_clock::now();
  const PrinterProfile& profile = parts_.front().job->profile();
  const OutputFormat& format = find_output_format(format_id);
  const std::vector<TrayFootprint> feet = footprints();
  std::vector<TrayOffset> offsets;
  for (size_t i = 0; i < parts_.size(); ++i) {
    if (!parts_[i].offset)
      throw InputError(feet[i].name + ": has no place on the tray (give a position or arrange)");
    offsets.push_back(*parts_[i].offset);
  }
  check_tray_layout(feet, offsets, profile);

  // One source per job, with the offsets of its copies, in the order jobs first appear.
  std::vector<const PrintJob*> jobs;
  std::map<const PrintJob*, size_t> job_index;
  std::vector<TrayPartSource> sources;
  std::vector<openvdb::Vec3SGrid::Ptr> volumes;
  std::vector<PrinterGrid> grids;
  for (size_t i = 0; i < parts_.size(); ++i) {
    const PrintJob* job = parts_[i].job;
    auto [it, added] = job_index.emplace(job, jobs.size());
    if (added) {
      jobs.push_back(job);
      const JobState& state = *job->state();
      volumes.push_back(job_solution_volume(state));
      sources.push_back({&state.grid, volumes.back().get(), state.printer, state.halftone, {}});
    }
    sources[it->second].copies.push_back(offsets[i]);
    grids.push_back(job->state()->printer);
  }
  const PrinterGrid tray = tray_printer_grid(grids, offsets);

  const fs::path out = requested_out.lexically_normal();
  const fs::path partial = start_partial_folder(out, force, false, [&](const fs::path& p) {
    diagnostics_.warn("removing the unfinished job folder " + p.string());
  });
  std::error_code ec;
  PartialFolderGuard guard(partial);

  const bool reference = jobs.front()->settings().reference_export;
  OutputTarget target{partial, out.filename().string(), &profile, tray,
                      reference ? PngCompression::Reference : PngCompression::Runs};
  std::unique_ptr<SliceWriter> writer = format.create(target);
  const TrayVoxelCounts counts = halftone_tray_slices(
      sources, profile, tray, [&](const MaterialSlice& slice) { writer->write(slice); },
      interrupter);
  interrupter.start("write output");
  writer->finish(counts.material_voxels);
  if (interrupter.wasInterrupted(50)) throw CancelledError("cancelled while writing the output");

  // Each job's part in the manifest, and its reports in a folder of its own.
  nlohmann::json parts = nlohmann::json::array();
  std::vector<std::string> warnings = diagnostics_.warnings();
  for (size_t j = 0; j < jobs.size(); ++j) {
    const PrintJob& job = *jobs[j];
    char folder_name[32];
    std::snprintf(folder_name, sizeof folder_name, "%02zu-", j + 1);
    const fs::path folder = fs::path("parts") / (folder_name + job.stem());
    fs::create_directories(partial / folder, ec);
    if (!fs::is_directory(partial / folder))
      throw OutputError((partial / folder).string() + ": cannot create folder");
    job.write_reports(partial / folder, interrupter);
    nlohmann::json part = job.part_json();
    nlohmann::json copies = nlohmann::json::array();
    for (size_t i = 0; i < parts_.size(); ++i)
      if (parts_[i].job == &job) {
        const std::array<double, 2> at = tray_offset_mm(offsets[i], profile);
        copies.push_back({{"part", i + 1},
                          {"position_mm", {at[0], at[1]}},
                          {"voxel_offset", {offsets[i].x, offsets[i].y}}});
      }
    part["copies"] = copies;
    const PrinterGrid& own = sources[j].printer;
    part["voxels"] = {own.nx, own.ny, own.nz};
    part["object_slices"] = own.object_slices;
    part["materials"] = materials_manifest_json(profile, counts.part_material_voxels[j]);
    part["folder"] = folder.generic_string();
    part["report"] = fs::exists(partial / folder / "report.json")
                         ? nlohmann::json((folder / "report.json").generic_string())
                         : nlohmann::json(nullptr);
    part["warnings"] = job.diagnostics().warnings();
    for (const std::string& w : job.diagnostics().warnings())
      warnings.push_back(job.model().filename().string() + ": " + w);
    parts.push_back(part);
  }

  nlohmann::json manifest;
  manifest["format"] = "unscatter-job/1";
  manifest["tray"] = true;
  manifest["profile"] = profile_manifest_json(profile);
  manifest["parts"] = parts;
  manifest["part_count"] = parts_.size();
  set_printer_grid_json(manifest, tray);
  manifest["output"] = writer->describe();
  manifest["materials"] = materials_manifest_json(profile, counts.material_voxels);
  manifest["command"] = command_line_;
  manifest["warnings"] = warnings;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  manifest["seconds"] = {{"export", seconds}};
  write_manifest_file(partial, manifest);
  interrupter.end();
  commit_partial_folder(partial, out);
  guard.commit();
  manifest_ = std::move(manifest);

  PrintJobResult result;
  result.out = out;
  result.slices = tray.nz;
  result.object_slices = tray.object_slices;
  result.voxels = {tray.nx, tray.ny, tray.nz};
  result.material_voxels = counts.material_voxels;
  for (const PrintJob* job : jobs) result.surface_samples += job->state()->grid.samples.size();
  result.seconds = seconds;
  return result;
}

}  // namespace unscatter
