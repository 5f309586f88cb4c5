#include "formats/png_image.h"

#include <gtest/gtest.h>

#include <fstream>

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
