#include "driver/print_job.h"


#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/voxel_print.h"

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

nlohmann::json vec_json(const glm::dvec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

}  // namespace

PrintJobResult run_print_job(const PrintJobRequest& request, const PrinterProfile& profile,
                             Interrupter& interrupter, Diagnostics& diagnostics) {
  const auto started = std::chrono::steady_clock::now();
  const fs::path out = request.out.lexically_normal();
  if (out.empty() || out.filename().empty())
    throw OutputError("--out: '" + request.out.string() + "' is not a folder name");
  if (fs::exists(out) && !request.force)
    throw OutputError(out.string() + ": already exists (use --force to replace it)");

  interrupter.start("read model");
  Scene scene = load_mesh(request.model, diagnostics);
  interrupter.end();
  PreparedJob job = prepare_job(std::move(scene), profile, request.settings, interrupter, diagnostics);

  const fs::path partial = partial_path(out);
  std::error_code ec;
  if (fs::exists(partial)) {
    diagnostics.warn("warning: removing the unfinished job folder " + partial.string());
    fs::remove_all(partial, ec);
  }
  if (!fs::create_directories(partial / "slices", ec))
    throw OutputError(partial.string() + ": cannot create folder (" + ec.message() + ")");
  PartialFolderGuard guard(partial);

  const std::string stem = request.model.stem().string();
  VoxelPrintWriter writer(partial / "slices", stem, profile, job.printer.nz);
  // Counts per slice, summed in slice order afterwards: the totals never depend on scheduling.
  std::vector<std::vector<uint64_t>> counts(size_t(job.printer.nz),
                                            std::vector<uint64_t>(profile.materials.size(), 0));
  halftone_job(
      job, profile,
      [&](const MaterialSlice& slice) {
        auto& c = counts[size_t(slice.index)];
        for (uint8_t label : slice.labels)
          if (label != kEmptyVoxel) ++c[label];
        writer.write(slice);
      },
      interrupter);

  PrintJobResult result;
  result.out = out;
  result.slices = job.printer.nz;
  result.object_slices = job.printer.object_slices;
  result.voxels = {job.printer.nx, job.printer.ny, job.printer.nz};
  result.material_voxels.assign(profile.materials.size(), 0);
  for (const auto& c : counts)
    for (size_t m = 0; m < c.size(); ++m) result.material_voxels[m] += c[m];
  result.surface_samples = job.grid.samples.size();

  interrupter.start("write manifest");
  nlohmann::json manifest;
  manifest["format"] = "unscatter-job/1";
  manifest["model"] = request.model.string();
  manifest["profile"] = {{"id", profile.id}, {"name", profile.name}, {"file", profile.source.string()}};
  manifest["mode"] = mode_name(request.settings.mode);
  manifest["seed"] = request.settings.seed;
  const glm::dvec3 with_coat = job.object_size_mm + glm::dvec3(2.0 * profile.clear_coat_mm);
  manifest["dimensions_mm"] = {{"object", vec_json(job.object_size_mm)},
                               {"with_clear_coat", vec_json(with_coat)}};
  manifest["voxels"] = {job.printer.nx, job.printer.ny, job.printer.nz};
  manifest["voxel_size_mm"] = {job.printer.pitch_x_mm, job.printer.pitch_y_mm, job.printer.layer_mm};
  manifest["slice_count"] = job.printer.nz;
  manifest["object_slices"] = job.printer.object_slices;
  manifest["slices"] = {{"folder", "slices"},
                        {"first", writer.slice_path(0).filename().string()},
                        {"pixels_per_metre",
                         {dpi_to_pixels_per_metre(profile.dpi_x), dpi_to_pixels_per_metre(profile.dpi_y)}}};
  nlohmann::json materials = nlohmann::json::array();
  for (size_t m = 0; m < profile.materials.size(); ++m) {
    const Material& mat = profile.materials[m];
    materials.push_back({{"name", mat.name},
                         {"role", role_name(mat.role)},
                         {"label_rgb", {mat.label[0], mat.label[1], mat.label[2]}},
                         {"voxels", result.material_voxels[m]}});
  }
  manifest["materials"] = materials;
  manifest["surface_samples"] = result.surface_samples;
  manifest["solution_voxel_mm"] = job.grid.voxel_mm;
  manifest["threads"] = request.threads;
  manifest["command"] = request.command_line;
  manifest["warnings"] = diagnostics.warnings();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  manifest["seconds"] = result.seconds;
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
  if (ec) throw OutputError(out.string() + ": cannot rename from " + partial.string() + " (" + ec.message() + ")");
  guard.commit();
  if (!old.empty()) fs::remove_all(old, ec);
  return result;
}

}  // namespace unscatter
