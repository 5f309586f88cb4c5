#include "core/tray/tray_slices.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <optional>

#include "core/common/error.h"

namespace unscatter {

void paste_part_slice(const MaterialSlice& part, const TrayOffset& offset, MaterialSlice& tray) {
  const int top = tray.height - (offset.y + part.height);
  if (offset.x < 0 || offset.y < 0 || top < 0 || offset.x + part.width > tray.width ||
      part.labels.size() != size_t(part.width) * size_t(part.height) ||
      tray.labels.size() != size_t(tray.width) * size_t(tray.height))
    throw Error("paste_part_slice: the part leaves the tray slice");
  for (int r = 0; r < part.height; ++r)
    std::memcpy(tray.labels.data() + size_t(top + r) * size_t(tray.width) + size_t(offset.x),
                part.labels.data() + size_t(r) * size_t(part.width), size_t(part.width));
}

TrayVoxelCounts halftone_tray_slices(const std::vector<TrayPartSource>& parts,
                                     const PrinterProfile& profile, const PrinterGrid& tray,
                                     const SliceSink& sink, Interrupter& interrupter) {
  for (const TrayPartSource& part : parts)
    if (!part.grid || !part.solution) throw Error("halftone_tray_slices: a part has no grids");
  interrupter.start("halftone tray");
  const size_t materials = profile.materials.size();
  // Per slice and part, summed afterwards: integer sums, the same in any order.
  std::vector<std::vector<uint64_t>> counts(size_t(tray.nz) * parts.size(),
                                            std::vector<uint64_t>());
  struct Worker {
    std::vector<std::optional<SliceHalftoner>> halftoners;
    SliceBuffers buffers;  // one set for all the thread's parts: memory follows the threads
    MaterialSlice slice;
  };
  tbb::enumerable_thread_specific<Worker> workers;
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  // Runs of consecutive slices per task, so that each part's planes serve the next slice.
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tray.nz, 8), [&](const tbb::blocked_range<int>& range) {
        Worker& worker = workers.local();
        if (worker.halftoners.size() != parts.size()) worker.halftoners.resize(parts.size());
        for (int k = range.begin(); k != range.end(); ++k) {
          if (cancelled.load()) return;
          MaterialSlice& slice = worker.slice;
          slice.index = k;
          slice.width = tray.nx;
          slice.height = tray.ny;
          slice.labels.assign(size_t(tray.nx) * size_t(tray.ny), kEmptyVoxel);
          for (size_t p = 0; p < parts.size(); ++p) {
            const TrayPartSource& part = parts[p];
            if (k >= part.printer.object_slices || part.copies.empty()) continue;
            std::optional<SliceHalftoner>& halftoner = worker.halftoners[p];
            if (!halftoner)
              halftoner.emplace(*part.grid, *part.solution, profile, part.printer, part.options);
            const MaterialSlice own = halftoner->slice(k, &worker.buffers);
            std::vector<uint64_t>& c = counts[size_t(k) * parts.size() + p];
            c.assign(materials, 0);
            for (uint8_t label : own.labels)
              if (label != kEmptyVoxel) ++c[label];
            for (const TrayOffset& at : part.copies) paste_part_slice(own, at, slice);
          }
          sink(slice);
          const int finished = ++done;
          std::lock_guard<std::mutex> lock(progress_mutex);
          if (interrupter.wasInterrupted(int(100LL * finished / tray.nz))) cancelled = true;
        }
      });
  if (cancelled) throw CancelledError("cancelled while halftoning the tray");
  interrupter.end();

  TrayVoxelCounts result;
  result.material_voxels.assign(materials, 0);
  result.part_material_voxels.assign(parts.size(), std::vector<uint64_t>(materials, 0));
  for (int k = 0; k < tray.nz; ++k)
    for (size_t p = 0; p < parts.size(); ++p) {
      const std::vector<uint64_t>& c = counts[size_t(k) * parts.size() + p];
      for (size_t m = 0; m < c.size(); ++m) {
        result.part_material_voxels[p][m] += c[m];
        result.material_voxels[m] += c[m] * parts[p].copies.size();
      }
    }
  return result;
}

}  // namespace unscatter
