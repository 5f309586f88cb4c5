#pragma once
// The slices of a tray: each part halftoned in its own printer grid, slice by slice, and set
// into the tray's slice at its offset (core/tray/tray_layout.h). Copies of one part share its
// halftoning, so a tray of twelve equal parts costs one part's halftoning and twelve copies.
#include <cstdint>
#include <functional>
#include <vector>

#include "core/common/interrupter.h"
#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"
#include "core/tray/tray_layout.h"

namespace unscatter {

/// One part of the tray: what halftone_slices takes for it, and where its copies lie.
struct TrayPartSource {
  const SolutionGrid* grid = nullptr;
  const openvdb::Vec3SGrid* solution = nullptr;
  PrinterGrid printer;
  HalftoneOptions options;
  std::vector<TrayOffset> copies;
};

/// Material voxels the tray holds, in total and per copy of each part (per profile material).
struct TrayVoxelCounts {
  std::vector<uint64_t> material_voxels;
  std::vector<std::vector<uint64_t>> part_material_voxels;
};

/// Halftones every slice of `tray` (tray_printer_grid of the parts) and hands it to `sink`,
/// from worker threads, for distinct slices concurrently and in no particular order. Each
/// slice depends only on the inputs. The parts' boxes must not overlap (check_tray_layout).
/// Throws CancelledError when the interrupter asks to stop.
TrayVoxelCounts halftone_tray_slices(const std::vector<TrayPartSource>& parts,
                                     const PrinterProfile& profile, const PrinterGrid& tray,
                                     const SliceSink& sink,
                                     Interrupter& interrupter = null_interrupter());

/// Sets a part's slice into a tray slice: the part's row r (0 = its maximum y) lands on tray row
/// tray.height - (offset.y + part.height) + r, its column c on tray column offset.x + c.
void paste_part_slice(const MaterialSlice& part, const TrayOffset& offset, MaterialSlice& tray);

}  // namespace unscatter
