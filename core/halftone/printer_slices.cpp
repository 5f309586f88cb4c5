#include "core/halftone/printer_slices.h"

#include <openvdb/tools/Interpolation.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "core/common/error.h"
#include "core/halftone/error_diffusion.h"

namespace unscatter {
namespace {

// Error-diffusion regions: no error flows between the colour shell and the white core.
constexpr uint8_t kShellRegion = 1;
constexpr uint8_t kCoreRegion = 2;

}  // namespace

PrinterGrid make_printer_grid(const glm::dvec3& object_size_mm, const PrinterProfile& profile,
                              int min_slices) {
  PrinterGrid grid;
  grid.pitch_x_mm = profile.pitch_x_mm();
  grid.pitch_y_mm = profile.pitch_y_mm();
  grid.layer_mm = profile.layer_mm;
  const glm::dvec3 total = object_size_mm + glm::dvec3(2.0 * profile.clear_coat_mm);
  // A tiny tolerance keeps an exact multiple of the pitch from gaining a voxel to rounding.
  auto count = [](double length, double pitch) {
    return std::max(1, int(std::ceil(length / pitch - 1e-6)));
  };
  grid.nx = count(total.x, grid.pitch_x_mm);
  grid.ny = count(total.y, grid.pitch_y_mm);
  grid.object_slices = count(total.z, grid.layer_mm);
  grid.nz = std::max(grid.object_slices, min_slices);
  return grid;
}

MaterialSlice halftone_slice(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution_grid,
                             const PrinterProfile& profile, const PrinterGrid& printer,
                             const HalftoneOptions& options, int k) {
  MaterialSlice slice;
  slice.index = k;
  slice.width = printer.nx;
  slice.height = printer.ny;
  const size_t pixels = size_t(printer.nx) * size_t(printer.ny);
  slice.labels.assign(pixels, kEmptyVoxel);
  if (k >= printer.object_slices) return slice;

  const int clear = profile.material_index(MaterialRole::Clear);
  int mixing[kMixingMaterials];
  for (int m = 0; m < kMixingMaterials; ++m) mixing[m] = profile.material_index(MaterialRole(m));

  const double inv_h = 1.0 / grid.voxel_mm;
  const double z_index = (k + 0.5) * printer.layer_mm * inv_h;
  const double coat = profile.clear_coat_mm;
  openvdb::FloatGrid::ConstAccessor sdf(grid.sdf->tree());
  openvdb::Vec3SGrid::ConstAccessor solution(solution_grid.tree());
  const Cmykw white{0, 0, 0, 0, 1};

  std::vector<Cmykw> desired(pixels);
  std::vector<uint8_t> region(pixels, 0);
  bool any_material = false;
  for (int row = 0; row < printer.ny; ++row) {
    const int j = printer.ny - 1 - row;
    const double y_index = (j + 0.5) * printer.pitch_y_mm * inv_h;
    for (int i = 0; i < printer.nx; ++i) {
      const double x_index = (i + 0.5) * printer.pitch_x_mm * inv_h;
      const openvdb::Vec3R at(x_index, y_index, z_index);
      const double distance = openvdb::tools::BoxSampler::sample(sdf, at);
      const size_t p = size_t(row) * size_t(printer.nx) + size_t(i);
      if (distance > coat) continue;
      if (distance > 0.0) {
        slice.labels[p] = uint8_t(clear);
        continue;
      }
      any_material = true;
      if (-distance > options.colored_shell_mm) {
        region[p] = kCoreRegion;
        desired[p] = white;
      } else {
        region[p] = kShellRegion;
        const openvdb::Vec3s c = openvdb::tools::BoxSampler::sample(solution, at);
        desired[p] = profile.cmykw.lookup(glm::dvec3(c.x(), c.y(), c.z()));
      }
    }
  }
  if (!any_material) return slice;
  std::vector<uint8_t> chosen;
  diffuse_errors(printer.nx, printer.ny, desired, region, chosen);
  for (size_t p = 0; p < pixels; ++p)
    if (region[p]) slice.labels[p] = uint8_t(mixing[chosen[p]]);
  return slice;
}

void halftone_slices(const SolutionGrid& grid, const openvdb::Vec3SGrid& solution,
                     const PrinterProfile& profile, const PrinterGrid& printer,
                     const HalftoneOptions& options, const SliceSink& sink,
                     Interrupter& interrupter) {
  interrupter.start("halftone");
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  tbb::parallel_for(0, printer.nz, [&](int k) {
    if (cancelled.load()) return;
    sink(halftone_slice(grid, solution, profile, printer, options, k));
    const int finished = ++done;
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (interrupter.wasInterrupted(int(100LL * finished / printer.nz))) cancelled = true;
  });
  if (cancelled) throw CancelledError("cancelled while halftoning");
  interrupter.end();
}

}  // namespace unscatter
