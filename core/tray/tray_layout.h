#pragma once
// Where the parts of a tray job lie. Each part keeps its own printer grid (its box, coat
// included, from its own origin, DESIGN section 2) and is set on the tray at a whole printer-voxel
// offset, so its voxels on the tray are the voxels it has printed alone, shifted.
#include <array>
#include <string>
#include <vector>

#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// A part's box on the tray in printer voxels (x at 600 DPI, y at 300 DPI), coat included.
struct TrayFootprint {
  std::string name;  ///< names the part in errors ("Duck.glb (part 2)")
  int nx = 0, ny = 0;
};

/// Voxels from the tray's origin (minimum x, minimum y) to the part box's minimum corner.
struct TrayOffset {
  int x = 0, y = 0;
};

/// The printable area of the tray in whole printer voxels.
struct TrayArea {
  int nx = 0, ny = 0;
};

/// The tray of `profile` (tray_mm) in whole printer voxels.
TrayArea tray_area(const PrinterProfile& profile);

/// The offset nearest to a position on the tray [mm] (the box's minimum corner).
TrayOffset tray_offset_from_mm(double x_mm, double y_mm, const PrinterProfile& profile);

/// The position [mm] of an offset.
std::array<double, 2> tray_offset_mm(const TrayOffset& offset, const PrinterProfile& profile);

/// Places the parts automatically: shelves along x, the deepest parts first (ties in the given
/// order), `gap_mm` between boxes and to the tray's edges. Deterministic: the same
/// footprints give the same places. Throws InputError naming the first part that does not fit.
std::vector<TrayOffset> arrange_on_tray(const std::vector<TrayFootprint>& parts,
                                        const PrinterProfile& profile, double gap_mm = 5.0);

/// Throws InputError naming the part that leaves the tray, or both parts whose boxes overlap.
void check_tray_layout(const std::vector<TrayFootprint>& parts,
                       const std::vector<TrayOffset>& offsets, const PrinterProfile& profile);

/// The printer grid of the tray's slices: from the tray's origin to the farthest part in x and
/// y, as many slices as the tallest part.
PrinterGrid tray_printer_grid(const std::vector<PrinterGrid>& parts,
                              const std::vector<TrayOffset>& offsets);

}  // namespace unscatter
