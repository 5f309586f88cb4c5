#pragma once
// A print job's stages wired in order (DESIGN section 1): scene -> checks and placement ->
// voxelize -> gamut map -> correspond -> initialize -> [refine loop] -> halftoned slices. The
// job owns every stage's output under the stage's name and marks each step done; the stages
// themselves take their inputs and return their outputs. No files here: the driver reads the
// model and writes the slices through formats/.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/correspond/iso_layers.h"
#include "core/correspond/multi_surface.h"
#include "core/correspond/thin_parts.h"
#include "core/gamut/content_aware.h"
#include "core/gamut/printer_gamut.h"
#include "core/halftone/printer_slices.h"
#include "core/predict/boundary.h"
#include "core/profile/printer_profile.h"
#include "core/refine/initialize.h"
#include "core/refine/refine_loop.h"
#include "core/scene/mesh_repair.h"
#include "core/scene/mesh_topology.h"
#include "core/scene/placement.h"
#include "core/scene/scene.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// How the job arranges materials.
enum class PrintMode {
  Direct,      ///< texture colour in a 0.1 mm shell over a white core, no compensation
  Compensate,  ///< the refinement loop of §5.5 over iso-layers down to 3 mm
  Planar       ///< the same loop with Elek et al. 2017's straight columns (paper §4), a baseline
};

/// Name of a mode as the command line writes it.
const char* mode_name(PrintMode mode);
/// The mode of a name; throws InputError naming the modes for an unknown one.
PrintMode parse_mode(const std::string& name);

/// Everything that decides the job's result besides the model and the profile.
struct JobSettings {
  PrintMode mode = PrintMode::Compensate;
  PlacementOptions placement;
  bool allow_open = false;  ///< close holes wider than kMaxClosedHoleFraction of the model
  double sheet_mm =
      kDefaultSheetMm;           ///< thickness open (zero-thickness) sheets print at; 0: left out
  ModelLimits model_limits;      ///< how large a model the readers accept
  uint64_t seed = 0;             ///< for the Monte Carlo stages
  double direct_shell_mm = 0.1;  ///< colour shell depth of the direct mode and the initialization
  double compensation_depth_mm = 3.0;  ///< deepest iso-layer of the compensation (§5.2)
  RefineLoopSettings refine;           ///< the loop (compensate mode)
  /// Thin parts (compensate mode): further correspondences to the other sides (§5.2) and their
  /// secondary lightening passes; off (the default: on the two-sided charts they raised the
  /// cross-talk, BENCHMARKS.md): the thick-part pipeline.
  bool multi_connections = false;
  /// Thin parts (compensate mode, with a profile pair gamut): content-aware gamut mapping (§6.2).
  bool content_aware = true;
  double thin_mm = 3.0;  ///< a part is thin below this thickness (§6.2)
  MultiSurfaceOptions multi_surface;
  ContentAwareOptions content_aware_options;
  bool report = false;  ///< predict and report also in direct mode (compensate always does)
  std::uint64_t report_spp = 128;  ///< paths per sample and channel of the report's predictions
  /// Export as before the fast export (per-voxel sampling, level-6 PNGs): the same slice
  /// pixels, slower; the export benchmark's baseline.
  bool reference_export = false;
};

/// Holes wider than this fraction of the model's longest side are refused unless allow_open:
/// the winding number closes any hole, but a wide one with a guessed shape.
inline constexpr double kMaxClosedHoleFraction = 0.5;

/// Steps of a job in order; JobState::done has one bit per finished step.
enum JobStep : uint32_t {
  kStepPlaced = 1u << 0,
  kStepVoxelized = 1u << 1,
  kStepGamutMapped = 1u << 2,
  kStepCorresponded = 1u << 3,
  kStepInitialized = 1u << 4,
  kStepRefined = 1u << 5,
  kStepThinParts = 1u << 6,       ///< thickness and opposite sample per surface sample
  kStepMultiConnected = 1u << 7,  ///< further correspondences of thin parts
  kStepContentAwareMapped = 1u << 8,
};

/// Every stage's output, under the stage's name.
struct JobState {
  // placement
  Scene scene;  ///< placed in the printer frame [mm]
  WeldedMesh welded;
  MeshRepair repair;               ///< what inside-outside repair found (holes, overlaps, sheets)
  glm::dvec3 object_size_mm{0.0};  ///< without the coat
  double coat_mm = 0.0;            ///< the object's box starts at (coat, coat, coat)
  PrinterGrid printer;
  // voxelize
  SolutionGrid grid;  ///< geometry and surface samples (with the original targets)
  // gamut map
  PrinterGamut gamut;
  /// Per surface sample, what the loop aims at: inside the printer gamut and, where content-aware
  /// mapping ran, inside the pair gamut of thin parts.
  std::vector<glm::vec3> mapped_targets;
  std::vector<glm::vec3> conventional_targets;  ///< per sample: the printer gamut's clip only
  // correspond
  Correspondences correspondences;
  ThinParts thin;  ///< per surface sample; empty for a direct job without a report
  size_t multi_connected_voxels = 0;  ///< voxels with further correspondences
  ContentAwareMapping content_aware;  ///< what the content-aware mapping moved (empty: not run)
  // the boundary the predictor walks against: built once, never changes between iterations
  std::unique_ptr<Boundary> boundary;
  // initialize, then refine
  SolutionValues solution;
  RefineLoopState refine;
  HalftoneOptions halftone;  ///< how the final solution is halftoned

  uint32_t done = 0;
  bool has(JobStep step) const { return (done & step) != 0; }
};

/// Checks and places the scene and runs the stages up to the initial solution. Throws
/// InputError for a mesh that is open (unless allowed) or larger than the tray, CancelledError
/// on interruption.
JobState prepare_job(Scene scene, const PrinterProfile& profile, const JobSettings& settings,
                     Interrupter& interrupter, Diagnostics& diagnostics);

/// The coat boundary of the job (built on first use and kept).
const Boundary& job_boundary(JobState& job, const PrinterProfile& profile,
                             Interrupter& interrupter = null_interrupter());

/// Runs (or resumes, from job.refine) the refinement loop of a compensate or planar job; afterwards
/// job.solution is the loop's best solution. `after_iteration` sees the loop state after each
/// iteration (checkpoints). No-op for direct mode.
void refine_job(JobState& job, const PrinterProfile& profile, const JobSettings& settings,
                const std::function<void(const RefineLoopState&)>& after_iteration,
                Interrupter& interrupter);

/// The job's current solution as the volume the halftone reads.
openvdb::Vec3SGrid::Ptr job_solution_volume(const JobState& job);

/// Halftones the job's solution slice by slice into `sink` (see halftone_slices).
void halftone_job(const JobState& job, const PrinterProfile& profile, const SliceSink& sink,
                  Interrupter& interrupter);

/// The gamut of the profile's mixtures: the one its calibration stored, else computed from its
/// mixtures and curve (Monte Carlo, else Eq. 4).
PrinterGamut profile_gamut(const PrinterProfile& profile);

}  // namespace unscatter
