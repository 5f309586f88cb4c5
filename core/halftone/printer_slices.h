#pragma once
// The printer grid (600 x 300 DPI x 27 um block voxels) and the slice-by-slice halftoning of a
// solution onto it: trilinear up-sampling, RGB -> CMYKW, error diffusion, clear coat. Slices are
// produced one at a time, so the printer-resolution volume is never held whole.
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <limits>
#include <memory>
#include <vector>

#include "core/common/interrupter.h"
#include "core/halftone/error_diffusion.h"
#include "core/profile/printer_profile.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Label of a printer voxel without material.
constexpr uint8_t kEmptyVoxel = 0xFF;

/// Size and pitch of the printer grid of one job. Voxel (i, j, k) has its centre at
/// ((i + 0.5) pitch_x, (j + 0.5) pitch_y, (k + 0.5) layer) in the printer frame [mm].
struct PrinterGrid {
  int nx = 0, ny = 0, nz = 0;
  int object_slices = 0;  ///< slices holding the object and its coat; the rest is padding
  double pitch_x_mm = 0.0, pitch_y_mm = 0.0, layer_mm = 0.0;
};

/// The printer grid covering an object of `object_size_mm` (its coat added on every side),
/// with at least `min_slices` slices (empty ones padded above).
PrinterGrid make_printer_grid(const glm::dvec3& object_size_mm, const PrinterProfile& profile,
                              int min_slices = 30);

/// One printer slice: material index into PrinterProfile::materials per voxel, or kEmptyVoxel.
/// Row 0 is maximum y (the slice seen from above), column 0 minimum x.
struct MaterialSlice {
  int index = 0;  ///< k, 0 = bottom
  int width = 0, height = 0;
  std::vector<uint8_t> labels;
};

/// How the solution is turned into materials.
struct HalftoneOptions {
  /// Printer voxels deeper than this below the surface are white whatever the solution says
  /// (the direct mode's 0.1 mm shell, cut at printer resolution); infinity: use the solution.
  double colored_shell_mm = std::numeric_limits<double>::infinity();
  /// Sample both grids at every printer voxel and diffuse over whole slices, as before the
  /// plane caches (the same labels, slower): the baseline of the export benchmark.
  bool reference_sampling = false;
  /// Amplitude of the error diffusion's threshold modulation (ThresholdModulation), keyed by the
  /// slice index: tints start at once and slices of one mixture differ. 0: plain diffusion.
  float threshold_modulation = 1.0f;
};

/// The threshold modulation of slice k (0 = bottom) of an object's printer grid.
ThresholdModulation slice_modulation(const HalftoneOptions& options, int k);

/// Material voxels of a stack, counted per slice as slices arrive (concurrently, for distinct
/// slices) and summed in slice order: the totals never depend on scheduling.
class SliceMaterialCounts {
 public:
  SliceMaterialCounts(int slices, size_t materials)
      : counts_(size_t(slices), std::vector<uint64_t>(materials, 0)), materials_(materials) {}
  /// Counts one slice's labels; thread-safe for distinct slices.
  void add(const MaterialSlice& slice) {
    std::vector<uint64_t>& c = counts_[size_t(slice.index)];
    for (uint8_t label : slice.labels)
      if (label != kEmptyVoxel) ++c[label];
  }
  /// Voxels per material over every slice.
  std::vector<uint64_t> totals() const {
    std::vector<uint64_t> sum(materials_, 0);
    for (const auto& c : counts_)
      for (size_t m = 0; m < materials_; ++m) sum[m] += c[m];
    return sum;
  }

 private:
  std::vector<std::vector<uint64_t>> counts_;
  size_t materials_;
};

/// Receives each finished slice. Called from worker threads, for distinct slices concurrently
/// and in no particular order; must be thread-safe.
using SliceSink = std::function<void(const MaterialSlice&)>;

/// Halftones every slice of `printer` from the solution grid's signed distance and the solution
/// colour `solution` (linear RGB on the same transform) and hands it to `sink`. Each slice depends
/// only on the inputs, so the result does not depend on the thread count. Throws CancelledError
/// when the interrupter asks to stop.
void halftone_slices(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                     const PrinterProfile& profile, const PrinterGrid& printer,
                     const HalftoneOptions& options, const SliceSink& sink,
                     Interrupter& interrupter = null_interrupter());

/// Per-voxel buffers of one slice's halftoning (desired mixtures, regions, choices, row spans).
/// Every SliceHalftoner of a thread may share one (the parts of a tray): the thread then holds
/// them once, not once per part. Between slices `region` is all zero.
struct SliceBuffers {
  std::vector<Cmykw> desired;
  std::vector<uint8_t> region, chosen;
  std::vector<PixelSpan> spans;
};

/// Halftones one object's slices one at a time in the calling thread, for consumers that compose
/// slices of several objects (a tray). Consecutive slices share the lattice planes they read,
/// as in halftone_slices; each slice has the same labels as halftone_slice. The grids must
/// outlive it.
class SliceHalftoner {
 public:
  SliceHalftoner(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                 const PrinterProfile& profile, const PrinterGrid& printer,
                 const HalftoneOptions& options);
  ~SliceHalftoner();
  SliceHalftoner(SliceHalftoner&&) noexcept;
  SliceHalftoner& operator=(SliceHalftoner&&) noexcept;
  /// Slice k of the object's printer grid (0 = bottom; empty at and above object_slices), with
  /// `shared` buffers or the halftoner's own.
  MaterialSlice slice(int k, SliceBuffers* shared = nullptr);
  const PrinterGrid& printer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Halftones a single slice (exposed for tests and for streaming consumers).
MaterialSlice halftone_slice(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                             const PrinterProfile& profile, const PrinterGrid& printer,
                             const HalftoneOptions& options, int k);

}  // namespace unscatter
