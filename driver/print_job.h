#pragma once
// A print job as a host runs it: read the model, run the core stages, write the job folder
// (DESIGN section 5) atomically through DIR.partial/.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/interrupter.h"
#include "core/job/job.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// What the host asked for.
struct PrintJobRequest {
  std::filesystem::path model;
  std::filesystem::path out;  ///< the job folder
  bool force = false;         ///< replace an existing job folder
  JobSettings settings;
  int threads = 0;            ///< 0: all cores (recorded in the manifest only)
  std::string command_line;   ///< recorded in the manifest
};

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

/// Runs the job. Nothing is written before the model has been read and checked; the folder is
/// built in `<out>.partial/` and renamed to `out` at the end; on failure or cancellation the
/// partial folder is removed. Throws OutputError when `out` exists and `force` is not set.
PrintJobResult run_print_job(const PrintJobRequest& request, const PrinterProfile& profile,
                             Interrupter& interrupter, Diagnostics& diagnostics);

}  // namespace unscatter
