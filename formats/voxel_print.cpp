#include "formats/voxel_print.h"

#include <algorithm>
#include <cstdio>

namespace unscatter {

VoxelPrintWriter::VoxelPrintWriter(std::filesystem::path folder, std::string stem,
                                   const PrinterProfile& profile, int slice_count,
                                   PngCompression compression)
    : folder_(std::move(folder)),
      stem_(std::move(stem)),
      profile_(profile),
      compression_(compression) {
  digits_ = std::max(4, int(std::to_string(slice_count).size()));
}

std::filesystem::path VoxelPrintWriter::slice_path(int k) const {
  char number[32];
  std::snprintf(number, sizeof number, "%0*d", digits_, k + 1);
  return folder_ / (stem_ + "_" + number + ".png");
}

RgbImage slice_to_image(const MaterialSlice& slice, const PrinterProfile& profile) {
  RgbImage image;
  image.width = slice.width;
  image.height = slice.height;
  image.pixels_per_metre_x = dpi_to_pixels_per_metre(profile.dpi_x);
  image.pixels_per_metre_y = dpi_to_pixels_per_metre(profile.dpi_y);
  image.pixels.assign(slice.labels.size() * 3, 0);
  for (size_t p = 0; p < slice.labels.size(); ++p) {
    const uint8_t label = slice.labels[p];
    if (label == kEmptyVoxel) continue;
    const auto& colour = profile.materials[label].label;
    image.pixels[3 * p + 0] = colour[0];
    image.pixels[3 * p + 1] = colour[1];
    image.pixels[3 * p + 2] = colour[2];
  }
  return image;
}

LabelPalette label_palette(const PrinterProfile& profile) {
  LabelPalette palette{};
  for (size_t m = 0; m < profile.materials.size() && m < kEmptyVoxel; ++m)
    palette[m] = profile.materials[m].label;
  return palette;
}

void write_slice_png(const std::filesystem::path& path, const MaterialSlice& slice,
                     const PrinterProfile& profile, PngCompression compression) {
  if (compression == PngCompression::Reference) {
    write_png(path, slice_to_image(slice, profile));
    return;
  }
  write_label_png(path, slice.labels.data(), slice.width, slice.height, label_palette(profile),
                  dpi_to_pixels_per_metre(profile.dpi_x), dpi_to_pixels_per_metre(profile.dpi_y),
                  compression);
}

void VoxelPrintWriter::write(const MaterialSlice& slice) const {
  write_slice_png(slice_path(slice.index), slice, profile_, compression_);
}

}  // namespace unscatter
