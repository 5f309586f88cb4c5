#include "formats/pair_gamut_io.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {
namespace fs = std::filesystem;

PairGamut sample_gamut() {
  PairGamut gamut;
  gamut.thickness_mm = {0.25, 1.0 / 3.0};
  gamut.hulls.push_back({PairHull{{0, 0}, {0.1, 0.2}}, PairHull{{0.3, 0.1}},
                         PairHull{{0, 0}, {1, 0}, {0.5, 0.123456789012345678}}});
  gamut.hulls.push_back({PairHull{{0.2, 0.3}}, PairHull{{0.4, 0.1}}, PairHull{{0.7, 0.2}}});
  return gamut;
}

TEST(PairGamutTsv, RoundTripsExactly) {
  const fs::path file = fs::path(::testing::TempDir()) / "pair_gamut.tsv";
  const PairGamut gamut = sample_gamut();
  write_pair_gamut_tsv(gamut, file, "made by a test\nseed 0");
  const PairGamut back = read_pair_gamut_tsv(file);
  EXPECT_EQ(back.thickness_mm, gamut.thickness_mm);
  ASSERT_EQ(back.hulls.size(), 2u);
  for (size_t t = 0; t < 2; ++t)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back.hulls[t][size_t(c)], gamut.hulls[t][size_t(c)]);
  EXPECT_NE(testing::read_file(file).find("# made by a test\n# seed 0\n"), std::string::npos);
}

TEST(PairGamutTsv, DamagedFilesNameFileAndLine) {
  const fs::path file = fs::path(::testing::TempDir()) / "pair_gamut_bad.tsv";
  const std::string header = "thickness_mm\tchannel\tvertex\tmean\tdifference\n";
  const std::string full = "0.5\t0\t0\t0.1\t0.1\n0.5\t1\t0\t0.1\t0.1\n0.5\t2\t0\t0.1\t0.1\n";
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"", "no header"},
           {"thickness\tchannel\n", ":1: expected the header"},
           {header + "0.5\t3\t0\t0.1\t0.1\n", ":2: channel 3"},
           {header + "0.5\t0\t1\t0.1\t0.1\n", ":2: vertex 1 where 0 comes next"},
           {header + "0.5\t0\t0\t1.1\t0.1\n", ":2: vertex outside"},
           {header + "0.5\t0\t0\tx\t0.1\n", ":2: expected thickness"},
           {header + "0.5\t0\t0\t0.1\t0.1\n", "has no hull for channel 1"},
           {header + full + "0.25\t0\t0\t0.1\t0.1\n", ":5: thicknesses must increase"}}) {
    testing::write_file(file, text);
    try {
      read_pair_gamut_tsv(file);
      FAIL() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace unscatter
