#pragma once
// 8-bit RGB PNG files with their physical pixel size (pHYs), through libpng.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace unscatter {

/// An 8-bit RGB image, row-major, 3 bytes a pixel, row 0 at the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;
  uint32_t pixels_per_metre_x = 0;  ///< pHYs; 0 when the file has none
  uint32_t pixels_per_metre_y = 0;
};

/// Writes an 8-bit RGB PNG with a pHYs chunk in pixels per metre. Throws OutputError naming the
/// file when it cannot be written.
void write_png(const std::filesystem::path& path, const RgbImage& image);
/// Reads an 8-bit RGB PNG (palette and grey are expanded to RGB, alpha dropped). Throws
/// InputError naming the file when it cannot be read.
RgbImage read_png(const std::filesystem::path& path);

/// Pixels per metre for a resolution in dots per inch, rounded as the pHYs chunk stores it.
inline uint32_t dpi_to_pixels_per_metre(double dpi) {
  return uint32_t(dpi / 0.0254 + 0.5);
}

}  // namespace unscatter
