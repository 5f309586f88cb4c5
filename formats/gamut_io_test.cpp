// The stored printer gamut (calibration.gamut): what is written reads back bit for bit, and a
// damaged file is an error naming the file and line.
#include "formats/gamut_io.h"

#include <gtest/gtest.h>

#include <string>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

GamutBoundary small_gamut() {
  GamutBoundary g;
  g.hue_sectors = 3;
  g.lightness_steps = 4;
  g.min_lightness = 12.345678901234567;
  g.max_lightness = 94.75;
  g.max_chroma = {-1.0f, 0.0f, 33.3333321f, 1e-7f, -1.0f, -1.0f,
                  5.5f,  0.1f, 0.0f,        -1.0f, 2.0f,  127.0f};
  return g;
}

TEST(GamutTsv, RoundTripsExactly) {
  testing::TempDir tmp;
  const GamutBoundary g = small_gamut();
  write_gamut_tsv(g, tmp.path / "gamut.tsv", "profile test\nunscatter calibrate ...");
  const std::string text = testing::read_file(tmp.path / "gamut.tsv");
  EXPECT_EQ(text.rfind("# profile test\n# unscatter calibrate ...\n", 0), 0u) << text;
  const GamutBoundary back = read_gamut_tsv(tmp.path / "gamut.tsv");
  EXPECT_EQ(back.hue_sectors, 3);
  EXPECT_EQ(back.lightness_steps, 4);
  EXPECT_EQ(back.min_lightness, g.min_lightness);
  EXPECT_EQ(back.max_lightness, g.max_lightness);
  EXPECT_EQ(back.max_chroma, g.max_chroma);
}

TEST(GamutTsv, DamagedFilesNameFileAndLine) {
  testing::TempDir tmp;
  const std::string good_head =
      "# c\nhue_sectors\tlightness_steps\tmin_lightness\tmax_lightness\n3\t4\t10\t90\n"
      "sector\tlightness\tmax_chroma\n";
  const struct {
    std::string text, expected;
  } cases[] = {
      {"nonsense\n", ":1: expected the header"},
      {"# c\nhue_sectors\tlightness_steps\tmin_lightness\tmax_lightness\n3\tx\n",
       ":3: expected hue sectors"},
      {good_head + "0\t1\n", ":5: expected sector, lightness step and chroma"},
      {good_head + "3\t1\t2\n", ":5: sector 3 or lightness step 1 outside"},
      {good_head + "0\t1\t-2\n", ":5: chroma outside"},
      {"# c\nhue_sectors\tlightness_steps\tmin_lightness\tmax_lightness\n3\t4\t10\t90\n",
       "not a complete gamut file"},
  };
  for (const auto& c : cases) {
    const auto path = tmp.path / "bad.tsv";
    testing::write_file(path, c.text);
    try {
      read_gamut_tsv(path);
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string()), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what << "\nexpected " << c.expected;
    }
  }
  EXPECT_THROW(read_gamut_tsv(tmp.path / "missing.tsv"), InputError);
}

}  // namespace
}  // namespace unscatter
