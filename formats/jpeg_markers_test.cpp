#include "formats/jpeg_markers.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/color/color.h"
#include "formats/mesh_io.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

// A marker segment: 0xFF, the marker, the big-endian length (counting itself), the payload.
std::string segment(unsigned char marker, const std::string& payload) {
  const size_t length = payload.size() + 2;
  return std::string{char(0xFF), char(marker), char(length >> 8), char(length & 0xFF)} + payload;
}

const std::string kSoi("\xFF\xD8", 2);
const std::string kEoi("\xFF\xD9", 2);

TEST(JpegMarkers, DropsMetadataAndKeepsWhatTheDecoderNeeds) {
  const std::string jfif = segment(0xE0, std::string("JFIF\0\1\1\0\0\1\0\1\0\0", 14));
  const std::string adobe = segment(0xEE, "Adobe\x00\x64\x00\x00\x00\x00\x01");
  const std::string tables = segment(0xDB, std::string(65, '\x01'));
  const std::string frame = segment(0xC0, "\x08\x00\x01\x00\x01\x01\x01\x11\x00");
  // A scan with a stuffed 0xFF00 and a restart marker, and an APP13 after it: all kept.
  const std::string scan = segment(0xDA, "\x01\x01\x00\x00\x3F\x00") +
                           std::string("\x12\xFF\x00\x34\xFF\xD0\x56", 7) + segment(0xED, "late") +
                           kEoi;
  const std::string in = kSoi + jfif + segment(0xE1, "Exif\0\0 tags") + tables +
                         segment(0xED, "Photoshop 3.0 IPTC") + "junk" + segment(0xFE, "comment") +
                         segment(0xE2, "ICC_PROFILE") + adobe + frame + scan;
  EXPECT_EQ(jpeg_without_metadata(in), kSoi + jfif + tables + adobe + frame + scan);
}

// A metadata segment claiming more bytes than there are ends the copy: the decoder then sees a
// file cut short instead of a segment it would read past.
TEST(JpegMarkers, MetadataRunningPastTheEndEndsTheCopy) {
  const std::string tables = segment(0xDB, std::string(65, '\x01'));
  std::string app13 = segment(0xED, "Photoshop 3.0");
  app13[2] = char(0x23);  // 8995 bytes
  EXPECT_EQ(jpeg_without_metadata(kSoi + tables + app13 + tables), kSoi + tables);
  // A broken table is left to the decoder.
  std::string broken = tables;
  broken[2] = char(0x7F);
  EXPECT_EQ(jpeg_without_metadata(kSoi + broken), kSoi + broken);
}

TEST(JpegMarkers, OtherBytesComeBackUnchanged) {
  EXPECT_EQ(jpeg_without_metadata(""), "");
  EXPECT_EQ(jpeg_without_metadata("\x89PNG\r\n"), "\x89PNG\r\n");
  EXPECT_EQ(jpeg_without_metadata(kSoi), kSoi);
}

// The seed JPEG (written by oiiotool) carries Exif and IPTC: both go, the result is a fixed
// point, and its pixels are those `oiiotool --dumpdata` 2.4.7 reads from the whole file: greys
// 76, 150, 28 and 255 (the 2x2 image lost its colour to chroma subsampling).
TEST(JpegMarkers, RealFileLosesItsExifAndIptcAndKeepsItsPixels) {
  const std::string jpeg =
      testing::read_file(testing::source_dir() / "tests/fuzz/corpus/texture/rgb.jpg");
  const std::string clean = jpeg_without_metadata(jpeg);
  EXPECT_EQ(clean.size(), jpeg.size() - (2 + 258) - (2 + 116));
  EXPECT_EQ(jpeg_without_metadata(clean), clean);
  const Texture decoded = decode_texture_image(clean, "rgb.jpg");
  ASSERT_EQ(decoded.width, 2);
  ASSERT_EQ(decoded.height, 2);
  const double grey[4] = {76, 150, 28, 255};
  for (size_t i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(255 * linear_to_srgb(decoded.texels[i][c]), grey[i], 0.5) << i;
}

}  // namespace
}  // namespace unscatter
