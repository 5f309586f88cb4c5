#pragma once
// The Voxel Print PNG slice stack (DESIGN section 5): one 8-bit RGB PNG per layer, bottom first,
// black = no material, one label colour per material, pixel pitch in pHYs.
#include <filesystem>
#include <string>

#include "core/halftone/printer_slices.h"
#include "core/profile/printer_profile.h"
#include "formats/png_image.h"

namespace unscatter {

/// Writes slices into `folder` as <stem>_0001.png ... (4 digits, more when needed).
class VoxelPrintWriter {
 public:
  VoxelPrintWriter(std::filesystem::path folder, std::string stem, const PrinterProfile& profile,
                   int slice_count, PngCompression compression = PngCompression::Runs);
  /// File name of slice k (0 = bottom).
  std::filesystem::path slice_path(int k) const;
  /// Encodes and writes one slice; thread-safe for distinct slices.
  void write(const MaterialSlice& slice) const;

 private:
  std::filesystem::path folder_;
  std::string stem_;
  const PrinterProfile& profile_;
  int digits_;
  PngCompression compression_;
};

/// Converts a slice's material labels to label colours (black for empty).
RgbImage slice_to_image(const MaterialSlice& slice, const PrinterProfile& profile);

/// The label colour of every material label, black for kEmptyVoxel and unused labels.
LabelPalette label_palette(const PrinterProfile& profile);

/// Writes one slice as a Voxel Print PNG (label colours, the profile's pixel pitch): from the
/// labels (write_label_png); through slice_to_image and write_png, as before, with `Reference`.
void write_slice_png(const std::filesystem::path& path, const MaterialSlice& slice,
                     const PrinterProfile& profile, PngCompression compression);

}  // namespace unscatter
