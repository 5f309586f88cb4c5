#pragma once
// A print job's stages wired in order (DESIGN section 1): scene -> checks and placement ->
// voxelize -> correspondences -> solution -> halftoned slices. No files here: the driver reads
// the model and writes the slices through formats/.
#include <cstdint>
#include <string>

#include "core/common/interrupter.h"
#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"
#include "core/scene/mesh_topology.h"
#include "core/scene/placement.h"
#include "core/scene/scene.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// How the job arranges materials.
enum class PrintMode {
  Direct  ///< texture colour in a 0.1 mm shell over a white core, no compensation
};

/// Name of a mode as the command line writes it.
const char* mode_name(PrintMode mode);

/// Everything that decides the job's result besides the model and the profile.
struct JobSettings {
  PrintMode mode = PrintMode::Direct;
  PlacementOptions placement;
  bool allow_open = false;       ///< print meshes that are not closed
  uint64_t seed = 0;             ///< for the Monte Carlo stages
  double direct_shell_mm = 0.1;  ///< colour shell depth of the direct mode
};

/// The job after every stage up to the solution; halftone_job() turns it into slices.
struct PreparedJob {
  Scene scene;  ///< placed in the printer frame [mm]
  WeldedMesh welded;
  glm::dvec3 object_size_mm{0.0};  ///< without the coat
  SolutionGrid grid;
  PrinterGrid printer;
  HalftoneOptions halftone;
};

/// Checks and places the scene and runs the stages up to the solution. Throws InputError for a
/// mesh that is open (unless allowed) or larger than the tray, CancelledError on interruption.
PreparedJob prepare_job(Scene scene, const PrinterProfile& profile, const JobSettings& settings,
                        Interrupter& interrupter, Diagnostics& diagnostics);

/// Halftones the prepared job slice by slice into `sink` (see halftone_slices).
void halftone_job(const PreparedJob& job, const PrinterProfile& profile, const SliceSink& sink,
                  Interrupter& interrupter);

}  // namespace unscatter
