#pragma once
// 8-bit RGB PNG files with their physical pixel size (pHYs), through libpng.
#include <array>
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
/// How a PNG's pixels are deflated.
enum class PngCompression {
  Reference,  ///< zlib level 6, default strategy: what slices used before the fast export
  Rle,        ///< zlib level 1, run-length strategy (Z_RLE)
  /// Deflated by the labels' runs without zlib's search (label images only): fixed codes, each
  /// run one pixel of literals and matches one pixel back; cost per run (BENCHMARKS.md).
  Runs,
};

/// One RGB colour per 8-bit label.
using LabelPalette = std::array<std::array<uint8_t, 3>, 256>;

/// Writes `labels` (`width` x `height`, row 0 at the top) as an 8-bit RGB PNG, each pixel the
/// colour `palette` gives its label, converting a row at a time (none with Runs). Throws
/// OutputError naming the file when it cannot be written.
void write_label_png(const std::filesystem::path& path, const uint8_t* labels, int width,
                     int height, const LabelPalette& palette, uint32_t pixels_per_metre_x,
                     uint32_t pixels_per_metre_y, PngCompression compression);
/// Reads an 8-bit RGB PNG (palette and grey are expanded to RGB, alpha dropped). Throws
/// InputError naming the file when it cannot be read.
RgbImage read_png(const std::filesystem::path& path);

/// Pixels per metre for a resolution in dots per inch, rounded as the pHYs chunk stores it.
inline uint32_t dpi_to_pixels_per_metre(double dpi) {
  return uint32_t(dpi / 0.0254 + 0.5);
}

}  // namespace unscatter
