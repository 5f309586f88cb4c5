#include "formats/png_image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <utility>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

TEST(PngImage, RoundTripKeepsPixelsAndPhysicalPitch) {
  testing::TempDir dir;
  RgbImage image;
  image.width = 37;
  image.height = 23;
  image.pixels_per_metre_x = dpi_to_pixels_per_metre(600);
  image.pixels_per_metre_y = dpi_to_pixels_per_metre(300);
  EXPECT_EQ(image.pixels_per_metre_x, 23622u);
  EXPECT_EQ(image.pixels_per_metre_y, 11811u);
  image.pixels.resize(size_t(image.width * image.height * 3));
  for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = uint8_t((i * 37) % 251);
  write_png(dir.path / "a.png", image);
  const RgbImage back = read_png(dir.path / "a.png");
  EXPECT_EQ(back.width, image.width);
  EXPECT_EQ(back.height, image.height);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_EQ(back.pixels_per_metre_x, 23622u);
  EXPECT_EQ(back.pixels_per_metre_y, 11811u);
}

// Labels through a palette, with every deflate setting: the pixels read back (by libpng) are
// the palette's colours of the labels, for rows that repeat and rows that change, runs longer
// than deflate's longest match (86 pixels), single pixels and a one-pixel-wide image.
TEST(PngImage, LabelPngRoundTripsThroughThePalette) {
  testing::TempDir dir;
  LabelPalette palette{};
  for (int m = 0; m < 6; ++m) palette[size_t(m)] = {uint8_t(40 * m), uint8_t(255 - 30 * m), 7};
  palette[0xFF] = {0, 0, 0};
  std::mt19937 rng(5);
  for (const auto& [w, h] : {std::pair{41, 19}, std::pair{700, 9}, std::pair{1, 5}}) {
    std::vector<uint8_t> labels(size_t(w * h), 0xFF);
    for (int y = 2; y < h; ++y) {
      if (y == 4) {  // a repeat of the row above
        std::copy_n(&labels[size_t(3 * w)], w, &labels[size_t(4 * w)]);
        continue;
      }
      for (int x = 0; x < w;) {
        const int run = 1 + int(rng() % (y % 2 ? 3u : 300u));
        const uint8_t label = rng() % 7 == 0 ? 0xFF : uint8_t(rng() % 6);
        for (int i = x; i < std::min(w, x + run); ++i) labels[size_t(y * w + i)] = label;
        x += run;
      }
    }
    for (const PngCompression compression :
         {PngCompression::Runs, PngCompression::Rle, PngCompression::Reference}) {
      SCOPED_TRACE(std::to_string(w) + " x " + std::to_string(h) + ", compression " +
                   std::to_string(int(compression)));
      const auto path = dir.path / "labels.png";
      write_label_png(path, labels.data(), w, h, palette, 23622, 11811, compression);
      const RgbImage back = read_png(path);
      ASSERT_EQ(back.width, w);
      ASSERT_EQ(back.height, h);
      EXPECT_EQ(back.pixels_per_metre_x, 23622u);
      EXPECT_EQ(back.pixels_per_metre_y, 11811u);
      for (size_t p = 0; p < labels.size(); ++p)
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(back.pixels[3 * p + size_t(c)], palette[labels[p]][size_t(c)]) << "pixel " << p;
    }
  }
}

TEST(PngImage, TruncatedFileIsAnInputErrorNamingIt) {
  testing::TempDir dir;
  RgbImage image;
  image.width = image.height = 64;
  image.pixels.assign(64 * 64 * 3, 200);
  for (size_t i = 0; i < image.pixels.size(); i += 7) image.pixels[i] = uint8_t(i);
  write_png(dir.path / "b.png", image);
  std::ifstream in(dir.path / "b.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir.path / "cut.png", std::ios::binary)
      .write(bytes.data(), std::streamsize(bytes.size() / 2));
  try {
    read_png(dir.path / "cut.png");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.png"), std::string::npos);
  }
}

}  // namespace
}  // namespace unscatter
