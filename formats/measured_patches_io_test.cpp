// Measurement exports (calibrate --measured): the CGATS-named CSV columns in any order and
// separator, Lab D50 or 8-bit sRGB; a damaged file is an error naming the file, line and field.
#include "formats/measured_patches_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/color/color.h"
#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

std::filesystem::path write(const testing::TempDir& tmp, const std::string& text) {
  const std::filesystem::path path = tmp.path / "measured.csv";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(MeasuredPatches, ReadsLabD50InAnyColumnOrderAndSeparator) {
  testing::TempDir tmp;
  const auto path = write(tmp,
                          "# i1Profiler export\n"
                          "SAMPLE_NAME;LAB_B;SAMPLE_ID;LAB_L;LAB_A;XYZ_X\n"
                          "\"white\";0;1;100;0;96.4\n"
                          "\"cyan 100%\";-46.1;2;48.8;-31.22;12\n");
  const std::vector<MeasuredPatch> p = read_measured_patches(path);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].id, 1);
  EXPECT_EQ(p[0].name, "white");
  EXPECT_EQ(p[1].name, "cyan 100%");
  EXPECT_EQ(p[1].lab_d50, glm::dvec3(48.8, -31.22, -46.1));
  EXPECT_EQ(p[1].line, 4);
  // D50 white is the sRGB white after adaptation.
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[0].linear_rgb[c], 1.0, 1e-4);
}

TEST(MeasuredPatches, ReadsEightBitSrgbWithTabs) {
  testing::TempDir tmp;
  const auto path = write(tmp, "patch\tRGB_R\tRGB_G\tRGB_B\n3\t255\t0\t128\n");
  const std::vector<MeasuredPatch> p = read_measured_patches(path);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p[0].name.empty());
  EXPECT_NEAR(p[0].linear_rgb.x, 1.0, 1e-12);
  EXPECT_NEAR(p[0].linear_rgb.z, srgb_to_linear(128.0 / 255.0), 1e-12);
}

TEST(MeasuredPatches, WrittenFileReadsBack) {
  testing::TempDir tmp;
  MeasuredPatch a;
  a.id = 7;
  a.name = "a \"quoted\" name, with comma";
  a.lab_d50 = {52.25, 10.5, -3.125};
  write_measured_patches({a}, tmp.path / "m.csv", "synthetic");
  const std::vector<MeasuredPatch> back = read_measured_patches(tmp.path / "m.csv");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].name, a.name);
  EXPECT_EQ(back[0].lab_d50, a.lab_d50);
}

TEST(MeasuredPatches, DamagedFilesNameFileLineAndField) {
  testing::TempDir tmp;
  auto message = [&](const std::string& text) {
    try {
      read_measured_patches(write(tmp, text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string file = (tmp.path / "measured.csv").string();
  EXPECT_EQ(message(""), file + ": no header line (the file is empty)");
  EXPECT_NE(message("LAB_L,LAB_A,LAB_B\n1,2,3\n").find(":1: the header names no patch column"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,L,A,B\n1,2,3,4\n").find("neither LAB_L"), std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,x,0\n").find(":2: LAB_A 'x' is not a"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,0\n").find(":2: no LAB_B field"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,0,0\n1,40,0,0\n")
                .find(":3: patch 1 is "
                      "measured twice"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,150,0,0\n").find("outside 0..100"),
            std::string::npos);
  // Found by the fuzz target: a* of 8.9e129 made the patch's linear RGB infinite.
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,8.9e129,0\n")
                .find(":2: LAB_A 8.9e+129 is outside -200..200"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,0,-201\n").find("LAB_B -201 is outside"),
            std::string::npos);
  EXPECT_EQ(message("SAMPLE_ID,LAB_L,LAB_A,LAB_B\n1,50,200,-200\n"), "no error");
  EXPECT_NE(message("SAMPLE_ID,RGB_R,RGB_G,RGB_B\n1,256,0,0\n").find("outside 0..255"),
            std::string::npos);
  EXPECT_NE(message("SAMPLE_ID,RGB_R,RGB_G,RGB_B\n0,1,0,0\n").find("not a patch number"),
            std::string::npos);
  EXPECT_EQ(message("SAMPLE_ID,RGB_R,RGB_G,RGB_B\n"), file + ": no patches after the header");
}

}  // namespace
}  // namespace unscatter
