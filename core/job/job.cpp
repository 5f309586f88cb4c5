#include "core/job/job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/correspond/nearest_sample.h"
#include "core/refine/initialize.h"
#include "core/voxelize/voxelize.h"

namespace unscatter {

const char* mode_name(PrintMode mode) {
  switch (mode) {
    case PrintMode::Direct:
      return "direct";
  }
  return "unknown";
}

namespace {

std::string format_mm(const glm::dvec3& v) {
  char text[96];
  std::snprintf(text, sizeof text, "%.1f x %.1f x %.1f mm", v.x, v.y, v.z);
  return text;
}

}  // namespace

PreparedJob prepare_job(Scene scene, const PrinterProfile& profile, const JobSettings& settings,
                        Interrupter& interrupter, Diagnostics& diagnostics) {
  PreparedJob job;
  if (scene.triangles.empty()) throw InputError(scene.source_path + ": no triangles");

  interrupter.start("check mesh");
  job.object_size_mm = place_in_printer_frame(scene, settings.placement, profile.clear_coat_mm);
  job.welded = weld_mesh(scene);
  if (job.welded.open_edges > 0) {
    const std::string problem = scene.source_path +
                                ": mesh is not closed: " + std::to_string(job.welded.open_edges) +
                                " open edges after welding coincident vertices";
    if (!settings.allow_open) throw InputError(problem + " (use --allow-open to print anyway)");
    diagnostics.warn("warning: " + problem + "; printing anyway (--allow-open)");
  }
  if (job.welded.nonmanifold_edges > 0)
    diagnostics.warn("warning: " + scene.source_path + ": " +
                     std::to_string(job.welded.nonmanifold_edges) +
                     " non-manifold edges (used by more than two triangles)");
  if (orient_outward(scene, job.welded))
    diagnostics.warn("warning: " + scene.source_path +
                     ": triangles or normals faced inwards; flipped them");
  interrupter.end();

  const glm::dvec3 with_coat = job.object_size_mm + glm::dvec3(2.0 * profile.clear_coat_mm);
  const glm::dvec3 tray(profile.tray_mm[0], profile.tray_mm[1], profile.tray_mm[2]);
  if (with_coat.x > tray.x || with_coat.y > tray.y || with_coat.z > tray.z)
    throw InputError(scene.source_path + ": object is " + format_mm(with_coat) +
                     " with its clear coat, larger than the tray of " + profile.id + " (" +
                     format_mm(tray) + "); use --size-mm or --scale");
  if (with_coat.x <= 0.0 || with_coat.y <= 0.0 || with_coat.z <= 0.0 ||
      std::min(job.object_size_mm.x, std::min(job.object_size_mm.y, job.object_size_mm.z)) <= 0.0)
    throw InputError(scene.source_path + ": object is flat (" + format_mm(job.object_size_mm) +
                     "): a print needs volume");

  const double h = profile.solution_voxel_mm();
  VoxelizeOptions voxelize_options;
  voxelize_options.voxel_mm = h;
  // Outside: the clear coat plus two voxels for interpolation; inside: the colour shell.
  voxelize_options.exterior_band_mm = profile.clear_coat_mm + 2.0 * h;
  voxelize_options.interior_band_mm = settings.direct_shell_mm + 3.0 * h;
  job.grid = voxelize(scene, job.welded, voxelize_options, interrupter);

  interrupter.start("correspond");
  // Colour must reach every solution voxel a shell printer voxel interpolates from.
  const double shell_support = settings.direct_shell_mm + 1.5 * h;
  compute_nearest_samples(job.grid, shell_support, 1.5 * h, interrupter);
  interrupter.end();

  interrupter.start("initialize");
  initialize_solution(job.grid, shell_support);
  job.halftone.colored_shell_mm = settings.direct_shell_mm;
  interrupter.end();

  job.printer = make_printer_grid(job.object_size_mm, profile);
  job.scene = std::move(scene);
  return job;
}

void halftone_job(const PreparedJob& job, const PrinterProfile& profile, const SliceSink& sink,
                  Interrupter& interrupter) {
  halftone_slices(job.grid, profile, job.printer, job.halftone, sink, interrupter);
}

}  // namespace unscatter
