#include "core/job/job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/correspond/nearest_sample.h"
#include "core/halftone/cmykw_mixture.h"
#include "core/refine/planar.h"
#include "core/voxelize/voxelize.h"

namespace unscatter {

const char* mode_name(PrintMode mode) {
  switch (mode) {
    case PrintMode::Direct:
      return "direct";
    case PrintMode::Compensate:
      return "compensate";
    case PrintMode::Planar:
      return "planar";
  }
  return "unknown";
}

PrintMode parse_mode(const std::string& name) {
  if (name == "direct") return PrintMode::Direct;
  if (name == "compensate") return PrintMode::Compensate;
  if (name == "planar") return PrintMode::Planar;
  throw InputError("--mode: '" + name + "' is not a mode (modes: compensate, direct, planar)");
}

PrinterGamut profile_gamut(const PrinterProfile& profile) {
  if (!profile.gamut.empty()) return PrinterGamut(profile.gamut);
  const ReflectanceCurve curve = profile.reflectance_curve.empty()
                                     ? ReflectanceCurve::eq4()
                                     : ReflectanceCurve::from_table(profile.reflectance_curve);
  return PrinterGamut::from_profile(profile, curve);
}

namespace {

std::string format_mm(const glm::dvec3& v) {
  char text[96];
  std::snprintf(text, sizeof text, "%.1f x %.1f x %.1f mm", v.x, v.y, v.z);
  return text;
}

}  // namespace

JobState prepare_job(Scene scene, const PrinterProfile& profile, const JobSettings& settings,
                     Interrupter& interrupter, Diagnostics& diagnostics) {
  JobState job;
  job.scene = std::move(scene);
  Scene& placed = job.scene;
  if (placed.triangles.empty()) throw InputError(placed.source_path + ": no triangles");

  interrupter.start("check mesh");
  job.object_size_mm = place_in_printer_frame(placed, settings.placement, profile.clear_coat_mm);
  job.welded = weld_mesh(placed);
  if (job.welded.nonmanifold_edges > 0)
    diagnostics.warn(placed.source_path + ": " + std::to_string(job.welded.nonmanifold_edges) +
                     " non-manifold edges (used by more than two triangles)");
  if (orient_outward(placed, job.welded))
    diagnostics.warn(placed.source_path + ": triangles or normals faced inwards; flipped them");
  job.repair = analyse_inside_outside(job.welded, settings.sheet_mm);
  size_t masked_solid = 0;
  for (size_t t = 0; t < placed.triangles.size(); ++t)
    masked_solid +=
        masked(placed, t) && (job.repair.role.empty() || job.repair.role[t] != TriangleRole::Sheet);
  if (masked_solid > 0)
    diagnostics.warn(placed.source_path + ": " + std::to_string(masked_solid) +
                     " triangles with alphaMode MASK enclose a volume; printed whole (the mask "
                     "cuts open sheets only)");
  if (job.repair.needed) {
    const double longest =
        std::max({job.object_size_mm.x, job.object_size_mm.y, job.object_size_mm.z});
    if (2.0 * job.repair.widest_hole_mm > kMaxClosedHoleFraction * longest) {
      char problem[200];
      std::snprintf(problem, sizeof problem,
                    ": mesh has a hole %.1f mm across, more than %.0f %% of the model's %.1f mm",
                    2.0 * job.repair.widest_hole_mm, 100.0 * kMaxClosedHoleFraction, longest);
      if (!settings.allow_open)
        throw InputError(placed.source_path + problem +
                         "; closing it would guess the shape (use --allow-open to close it "
                         "anyway)");
      diagnostics.warn(placed.source_path + problem + "; closing it anyway (--allow-open)");
    }
    std::string found;
    if (job.welded.open_edges > 0)
      found = "not closed (" + std::to_string(job.welded.open_edges) + " open edges)";
    if (job.welded.components > 1)
      found += (found.empty() ? "" : ", ") + std::to_string(job.welded.components) + " pieces";
    const std::string repaired = job.repair.summary();
    if (!repaired.empty())
      diagnostics.warn(placed.source_path + ": mesh " + (found.empty() ? "repaired" : found) +
                       ": " + repaired);
    if (job.repair.sheet_triangles > 0 && job.repair.sheet_mm > 0.0) {
      // A sheet grows by half its thickness on each side; keep the grown box off the origin.
      const float half = float(0.5 * job.repair.sheet_mm);
      for (auto& p : placed.positions) p += glm::vec3(half);
      for (auto& p : job.welded.points) p += glm::vec3(half);
      job.object_size_mm += glm::dvec3(job.repair.sheet_mm);
    }
  }
  interrupter.end();

  const glm::dvec3 with_coat = job.object_size_mm + glm::dvec3(2.0 * profile.clear_coat_mm);
  const glm::dvec3 tray(profile.tray_mm[0], profile.tray_mm[1], profile.tray_mm[2]);
  if (with_coat.x > tray.x || with_coat.y > tray.y || with_coat.z > tray.z)
    throw InputError(placed.source_path + ": object is " + format_mm(with_coat) +
                     " with its clear coat, larger than the tray of " + profile.id + " (" +
                     format_mm(tray) + "); use --size-mm or --scale");
  if (with_coat.x <= 0.0 || with_coat.y <= 0.0 || with_coat.z <= 0.0 ||
      std::min(job.object_size_mm.x, std::min(job.object_size_mm.y, job.object_size_mm.z)) <= 0.0)
    throw InputError(placed.source_path + ": object is flat (" + format_mm(job.object_size_mm) +
                     "): a print needs volume");

  job.coat_mm = profile.clear_coat_mm;
  job.printer = make_printer_grid(job.object_size_mm, profile);
  job.done |= kStepPlaced;

  const double h = profile.solution_voxel_mm();
  const bool compensate = settings.mode != PrintMode::Direct;  // compensate or planar
  // Colour must reach every solution voxel a shell printer voxel interpolates from.
  const double shell_support = settings.direct_shell_mm + 1.5 * h;
  const double depth = compensate ? settings.compensation_depth_mm : shell_support;
  VoxelizeOptions voxelize_options;
  voxelize_options.voxel_mm = h;
  // Outside: the clear coat plus two voxels for interpolation; inside: the deepest layer plus
  // what interpolation needs.
  voxelize_options.exterior_band_mm = profile.clear_coat_mm + 2.0 * h;
  voxelize_options.interior_band_mm = depth + 3.0 * h;
  voxelize_options.repair = &job.repair;
  job.grid = voxelize(job.scene, job.welded, voxelize_options, interrupter);
  job.done |= kStepVoxelized;

  interrupter.start("gamut map");
  job.gamut = profile_gamut(profile);
  job.mapped_targets.resize(job.grid.samples.size());
  for (size_t s = 0; s < job.grid.samples.size(); ++s)
    job.mapped_targets[s] =
        glm::vec3(job.gamut.map_linear_rgb(glm::dvec3(job.grid.samples[s].target)));
  job.done |= kStepGamutMapped;
  interrupter.end();

  const openvdb::Int32Grid::Ptr nearest =
      compute_nearest_samples(job.grid, depth + h, 1.5 * h, interrupter);
  job.correspondences =
      compute_iso_layers(job.grid, job.scene, job.welded, *nearest, depth, 1.5 * h, interrupter);
  job.done |= kStepCorresponded;

  // Thin parts (§5.2, §6.2): every job that reports measures them (the report's cross-talk
  // figures); only the compensation acts on them. A direct job without a report skips the rays.
  job.conventional_targets = job.mapped_targets;
  if (compensate || settings.report) {
    const MeshRays rays(job.scene);
    const SampleLocator locator(job.grid);
    job.thin = find_thin_parts(job.grid, rays, locator, settings.thin_mm, interrupter);
    job.done |= kStepThinParts;
    const bool thin = job.thin.thin_count() > 0 && settings.mode == PrintMode::Compensate;
    if (thin && settings.multi_connections) {
      MultiSurfaceOptions options = settings.multi_surface;
      options.seed = settings.seed;
      job.multi_connected_voxels = compute_further_correspondences(
          job.grid, rays, locator, job.thin, options, job.correspondences, interrupter);
      job.done |= kStepMultiConnected;
    }
    if (thin && settings.content_aware) {
      if (profile.pair_gamut.empty())
        diagnostics.warn(profile.id +
                         ": the profile has no pair gamut (calibration.pair_gamut; make one with "
                         "`unscatter pair-gamut`): thin parts are mapped conventionally only");
      else {
        job.content_aware =
            map_thin_pairs(job.grid, job.thin, profile.pair_gamut, job.gamut, job.mapped_targets,
                           settings.content_aware_options, interrupter);
        job.mapped_targets = job.content_aware.targets;
        job.done |= kStepContentAwareMapped;
      }
    }
  }

  interrupter.start("initialize");
  // Direct mode prints what the texture says, as printer software does; compensation starts
  // from the targets mapped into the gamut (§5.5).
  job.solution = initialize_solution(
      job.correspondences, compensate ? job.mapped_targets : job.grid.targets(), shell_support);
  job.refine.values = job.solution;
  if (!compensate) job.halftone.colored_shell_mm = settings.direct_shell_mm;
  job.halftone.reference_sampling = settings.reference_export;
  job.done |= kStepInitialized;
  interrupter.end();
  return job;
}

const Boundary& job_boundary(JobState& job, const PrinterProfile& profile,
                             Interrupter& interrupter) {
  if (!job.boundary)
    job.boundary = std::make_unique<Boundary>(job.grid, profile.clear_coat_mm, interrupter);
  return *job.boundary;
}

void refine_job(JobState& job, const PrinterProfile& profile, const JobSettings& settings,
                const std::function<void(const RefineLoopState&)>& after_iteration,
                Interrupter& interrupter) {
  if (settings.mode == PrintMode::Direct) return;
  if (!job.has(kStepInitialized)) throw Error("refine: the job is not prepared");
  const Boundary& boundary = job_boundary(job, profile, interrupter);
  RefineLoopSettings loop = settings.refine;
  loop.seed = settings.seed;
  RefineUpdate update;
  if (settings.mode == PrintMode::Planar) {
    auto columns = std::make_shared<PlanarColumns>(
        build_planar_columns(job.grid, job.correspondences, settings.compensation_depth_mm));
    update = [columns, parameters = loop.parameters](const std::vector<glm::dvec3>& residual,
                                                     SolutionValues& values) {
      refine_planar(*columns, residual, parameters, values);
    };
  } else {
    // Samples are about as dense as voxels: give those that own no voxel of a layer the one
    // straight below them (LayerStandIns; none on flat faces).
    auto stand_ins = std::make_shared<LayerStandIns>(find_layer_stand_ins(
        job.correspondences,
        build_planar_columns(job.grid, job.correspondences, settings.compensation_depth_mm)));
    update = [&job, stand_ins, parameters = loop.parameters](
                 const std::vector<glm::dvec3>& residual, SolutionValues& values) {
      refine_solution(job.correspondences, residual, parameters, values, stand_ins.get());
    };
  }
  run_refine_loop(job.grid, job.correspondences, job.mapped_targets, boundary, job.printer, profile,
                  loop, update, job.refine, after_iteration, interrupter);
  job.solution = job.refine.best;
  job.done |= kStepRefined;
}

openvdb::Vec3SGrid::Ptr job_solution_volume(const JobState& job) {
  return solution_volume(job.grid, job.correspondences, job.solution);
}

void halftone_job(const JobState& job, const PrinterProfile& profile, const SliceSink& sink,
                  Interrupter& interrupter) {
  const openvdb::Vec3SGrid::Ptr volume = job_solution_volume(job);
  halftone_slices(job.grid, *volume, profile, job.printer, job.halftone, sink, interrupter);
}

}  // namespace unscatter
