#include "driver/print_job.h"

#include <chrono>
#include <fstream>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/output_format.h"
#include "formats/png_image.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

fs::path partial_path(const fs::path& out) {
  fs::path p = out;
  p += ".partial";
  return p;
}

// Removes the partial folder unless the job reached its end.
class PartialFolderGuard {
 public:
  explicit PartialFolderGuard(fs::path path) : path_(std::move(path)) {}
  ~PartialFolderGuard() {
    if (!committed_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  void commit() { committed_ = true; }

 private:
  fs::path path_;
  bool committed_ = false;
};

nlohmann::json vec_json(const glm::dvec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PrintJob::PrintJob(const fs::path& model, PrinterProfile profile, JobSettings settings,
                   Diagnostics& diagnostics)
    : model_(model),
      stem_(model.stem().string()),
      profile_(std::move(profile)),
      settings_(settings),
      diagnostics_(diagnostics),
      scene_(std::make_unique<Scene>(load_mesh(model, diagnostics))) {}

PrintJob::PrintJob(Scene scene, std::string stem, PrinterProfile profile, JobSettings settings,
                   Diagnostics& diagnostics)
    : model_(scene.source_path),
      stem_(std::move(stem)),
      profile_(std::move(profile)),
      settings_(settings),
      diagnostics_(diagnostics),
      scene_(std::make_unique<Scene>(std::move(scene))) {}

void PrintJob::run(Interrupter& interrupter) {
  if (!scene_) throw Error(model_.string() + ": the job has already run");
  const auto started = std::chrono::steady_clock::now();
  prepared_ = std::make_unique<PreparedJob>(
      prepare_job(std::move(*scene_), profile_, settings_, interrupter, diagnostics_));
  scene_.reset();
  run_seconds_ = seconds_since(started);
}

nlohmann::json PrintJob::report() const {
  nlohmann::json report = {{"mode", mode_name(settings_.mode)}, {"run_seconds", run_seconds_}};
  if (prepared_) {
    report["surface_samples"] = prepared_->grid.samples.size();
    report["solution_voxel_mm"] = prepared_->grid.voxel_mm;
    report["object_mm"] = vec_json(prepared_->object_size_mm);
  }
  report["warnings"] = diagnostics_.warnings();
  return report;
}

PrintJobResult PrintJob::export_to(const std::string& format_id, const fs::path& requested_out,
                                   bool force, Interrupter& interrupter) {
  if (!prepared_) throw Error(model_.string() + ": run the job before exporting it");
  const OutputFormat& format = find_output_format(format_id);
  const auto started = std::chrono::steady_clock::now();
  const fs::path out = requested_out.lexically_normal();
  if (out.empty() || out.filename().empty())
    throw OutputError("--out: '" + requested_out.string() + "' is not a folder name");
  if (fs::exists(out) && !force)
    throw OutputError(out.string() + ": already exists (use --force to replace it)");

  const fs::path partial = partial_path(out);
  std::error_code ec;
  if (fs::exists(partial)) {
    diagnostics_.warn("warning: removing the unfinished job folder " + partial.string());
    fs::remove_all(partial, ec);
  }
  if (!fs::create_directories(partial, ec))
    throw OutputError(partial.string() + ": cannot create folder (" + ec.message() + ")");
  PartialFolderGuard guard(partial);

  const PreparedJob& job = *prepared_;
  OutputTarget target{partial, stem_, &profile_, job.printer};
  std::unique_ptr<SliceWriter> writer = format.create(target);
  // Counts per slice, summed in slice order afterwards: the totals never depend on scheduling.
  std::vector<std::vector<uint64_t>> counts(size_t(job.printer.nz),
                                            std::vector<uint64_t>(profile_.materials.size(), 0));
  halftone_job(
      job, profile_,
      [&](const MaterialSlice& slice) {
        auto& c = counts[size_t(slice.index)];
        for (uint8_t label : slice.labels)
          if (label != kEmptyVoxel) ++c[label];
        writer->write(slice);
      },
      interrupter);

  PrintJobResult result;
  result.out = out;
  result.slices = job.printer.nz;
  result.object_slices = job.printer.object_slices;
  result.voxels = {job.printer.nx, job.printer.ny, job.printer.nz};
  result.material_voxels.assign(profile_.materials.size(), 0);
  for (const auto& c : counts)
    for (size_t m = 0; m < c.size(); ++m) result.material_voxels[m] += c[m];
  result.surface_samples = job.grid.samples.size();

  interrupter.start("write output");
  writer->finish(result.material_voxels);
  if (interrupter.wasInterrupted(50)) throw CancelledError("cancelled while writing the output");

  nlohmann::json manifest;
  manifest["format"] = "unscatter-job/1";
  manifest["model"] = model_.string();
  manifest["profile"] = {
      {"id", profile_.id}, {"name", profile_.name}, {"file", profile_.source.string()}};
  manifest["mode"] = mode_name(settings_.mode);
  manifest["seed"] = settings_.seed;
  const glm::dvec3 with_coat = job.object_size_mm + glm::dvec3(2.0 * profile_.clear_coat_mm);
  manifest["dimensions_mm"] = {{"object", vec_json(job.object_size_mm)},
                               {"with_clear_coat", vec_json(with_coat)}};
  manifest["voxels"] = {job.printer.nx, job.printer.ny, job.printer.nz};
  manifest["voxel_size_mm"] = {job.printer.pitch_x_mm, job.printer.pitch_y_mm,
                               job.printer.layer_mm};
  manifest["slice_count"] = job.printer.nz;
  manifest["object_slices"] = job.printer.object_slices;
  manifest["output"] = writer->describe();
  nlohmann::json materials = nlohmann::json::array();
  for (size_t m = 0; m < profile_.materials.size(); ++m) {
    const Material& mat = profile_.materials[m];
    materials.push_back({{"name", mat.name},
                         {"role", role_name(mat.role)},
                         {"label_rgb", {mat.label[0], mat.label[1], mat.label[2]}},
                         {"voxels", result.material_voxels[m]}});
  }
  manifest["materials"] = materials;
  manifest["surface_samples"] = result.surface_samples;
  manifest["solution_voxel_mm"] = job.grid.voxel_mm;
  manifest["command"] = command_line_;
  manifest["warnings"] = diagnostics_.warnings();
  result.seconds = run_seconds_ + seconds_since(started);
  manifest["seconds"] = {{"run", run_seconds_}, {"export", seconds_since(started)}};
  {
    std::ofstream file(partial / "job.json");
    file << manifest.dump(2) << "\n";
    if (!file) throw OutputError((partial / "job.json").string() + ": cannot write");
  }
  interrupter.end();

  // Swap the finished folder in: an old job folder (with --force) is moved aside first, so that
  // at every moment `out` is either the old complete job or the new one.
  fs::path old;
  if (fs::exists(out)) {
    old = out;
    old += ".old";
    fs::remove_all(old, ec);
    fs::rename(out, old, ec);
    if (ec) throw OutputError(out.string() + ": cannot replace (" + ec.message() + ")");
  }
  fs::rename(partial, out, ec);
  if (ec)
    throw OutputError(out.string() + ": cannot rename from " + partial.string() + " (" +
                      ec.message() + ")");
  guard.commit();
  if (!old.empty()) fs::remove_all(old, ec);
  manifest_ = std::move(manifest);
  return result;
}

}  // namespace unscatter
