// Benchmark (disabled in the suite): how fast each PNG deflate setting encodes printer slices.
//   UNSCATTER_BENCH_SLICES=DIR/slices build/tests/slice_png_bench_test
//       --gtest_also_run_disabled_tests
// encodes every slice of a job folder (read back to labels through the j750 label colours) with
// each setting, then a constant (empty) slice the size of the J750 tray, 490 x 390 mm, the limit
// of a full tray's export; prints seconds, megabytes of RGB per second and the files' bytes.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "formats/png_image.h"
#include "formats/voxel_print.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

struct Labels {
  int width = 0, height = 0;
  std::vector<uint8_t> values;
};

Labels to_labels(const RgbImage& image, const LabelPalette& palette) {
  std::map<uint32_t, uint8_t> by_colour;
  for (int label = 255; label >= 0; --label) {
    const auto& c = palette[size_t(label)];
    by_colour[uint32_t(c[0]) << 16 | uint32_t(c[1]) << 8 | c[2]] = uint8_t(label);
  }
  Labels labels{image.width, image.height, {}};
  labels.values.resize(size_t(image.width) * size_t(image.height));
  for (size_t p = 0; p < labels.values.size(); ++p) {
    const uint8_t* px = &image.pixels[3 * p];
    labels.values[p] = by_colour.at(uint32_t(px[0]) << 16 | uint32_t(px[1]) << 8 | px[2]);
  }
  return labels;
}

void encode_all(const char* what, const std::vector<Labels>& slices, const LabelPalette& palette,
                const fs::path& scratch) {
  double rgb_mb = 0;
  for (const Labels& l : slices) rgb_mb += 3.0 * double(l.values.size()) / 1e6;
  const std::pair<const char*, PngCompression> settings[] = {
      {"zlib level 6 (reference)", PngCompression::Reference},
      {"zlib level 1, Z_RLE", PngCompression::Rle},
      {"runs", PngCompression::Runs}};
  for (const auto& [setting, compression] : settings) {
    uintmax_t bytes = 0;
    const auto started = std::chrono::steady_clock::now();
    for (size_t i = 0; i < slices.size(); ++i) {
      char name[32];  // not string concatenation: GCC 12 warns falsely (-Wrestrict) on it
      std::snprintf(name, sizeof name, "s%zu.png", i);
      const fs::path path = scratch / name;
      write_label_png(path, slices[i].values.data(), slices[i].width, slices[i].height, palette,
                      23622, 11811, compression);
      bytes += fs::file_size(path);
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    std::printf("%s, %s: %.3f s for %.1f MB of RGB (%.0f MB/s, one thread), %ju bytes\n", what,
                setting, seconds, rgb_mb, rgb_mb / seconds, bytes);
  }
}

TEST(SlicePngBench, DISABLED_EncodeSlices) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  const LabelPalette palette = label_palette(profile);
  testing::TempDir dir;
  if (const char* folder = std::getenv("UNSCATTER_BENCH_SLICES")) {
    std::vector<Labels> slices;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(folder)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) slices.push_back(to_labels(read_png(f), palette));
    encode_all(folder, slices, palette, dir.path);
  }
  // The tray: 490 mm at 600 DPI by 390 mm at 300 DPI, nothing printed; 8 such slices.
  // UNSCATTER_BENCH_TRAY=WxH: another slice size (a tray job's, for its encoding limit).
  Labels empty{int(490 / 25.4 * 600), int(390 / 25.4 * 300), {}};
  if (const char* size = std::getenv("UNSCATTER_BENCH_TRAY"))
    std::sscanf(size, "%dx%d", &empty.width, &empty.height);
  empty.values.assign(size_t(empty.width) * size_t(empty.height), kEmptyVoxel);
  encode_all("empty tray slice", std::vector<Labels>(8, empty), palette, dir.path);
}

}  // namespace
}  // namespace unscatter
