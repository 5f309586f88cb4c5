// The stored halftone coverage (calibration.halftone_coverage): what is written reads back bit
// for bit, and a damaged file is an error naming the file and line.
#include "formats/halftone_coverage_io.h"

#include <gtest/gtest.h>

#include <string>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

HalftoneCoverage small_coverage() {
  HalftoneCoverage c;
  c.knots = {1.0 / 64, 0.25, 0.5};
  c.sharing = glm::dvec3(0.25, 1.0 / 3, 1.0);
  for (int i = 0; i < 4; ++i)
    c.effective[size_t(i)] = {glm::dvec3(0.01, 0.0123456789012345, 1.0 / 64),
                              glm::dvec3(0.2, 0.21, 0.1 + i * 0.01), glm::dvec3(0.49, 0.5, 0.45)};
  return c;
}

TEST(HalftoneCoverageTsv, RoundTripsExactly) {
  testing::TempDir tmp;
  const HalftoneCoverage c = small_coverage();
  write_halftone_coverage_tsv(c, tmp.path / "coverage.tsv", "profile test\nunscatter calibrate");
  const std::string text = testing::read_file(tmp.path / "coverage.tsv");
  EXPECT_EQ(text.rfind("# profile test\n# unscatter calibrate\n", 0), 0u) << text;
  const HalftoneCoverage back = read_halftone_coverage_tsv(tmp.path / "coverage.tsv");
  EXPECT_EQ(back.knots, c.knots);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(back.effective[size_t(i)], c.effective[size_t(i)]);
  EXPECT_EQ(back.sharing, c.sharing);
}

std::string row(double f, double e) {
  std::string text = std::to_string(f);
  for (int k = 0; k < 12; ++k) {
    text += '\t';
    text += std::to_string(e);
  }
  return text + "\n";
}

TEST(HalftoneCoverageTsv, DamagedFilesNameFileAndLine) {
  testing::TempDir tmp;
  write_halftone_coverage_tsv(small_coverage(), tmp.path / "good.tsv", "x");
  const std::string good = testing::read_file(tmp.path / "good.tsv");
  const size_t sharing_at = good.find("sharing_r");
  const size_t header_at = good.find("fraction\t");
  const std::string header = good.substr(sharing_at, good.find('\n', header_at) - sharing_at + 1);
  const struct {
    std::string text, expected;
  } cases[] = {
      {"fraction\tcyan\n", ":1: expected the header \"sharing_r"},
      {"sharing_r\tsharing_g\tsharing_b\n0.5\t1.5\t0\n", ":2: sharing outside [0, 1]"},
      {"sharing_r\tsharing_g\tsharing_b\n0.5\t0.5\t0\nfraction\n", ":3: expected the header"},
      {header + "0.1\t0.1\n", ":4: expected 12 effective fractions"},
      {header + row(1.5, 0.5), ":4: fraction 1.5"},
      {header + row(0.25, 0.2) + row(0.1, 0.2), ":5: fractions must increase"},
      {header + row(0.25, -0.1), ":4: effective fraction outside [0, 1]"},
      {header + row(0.1, 0.2) + row(0.2, 0.1), ":5: effective fractions must not decrease"},
      {header + "0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\t0.1\n",
       ":4: more than 13 columns"},
      {"# only a comment\n", "not a complete halftone coverage file"},
  };
  for (const auto& c : cases) {
    testing::write_file(tmp.path / "bad.tsv", c.text);
    try {
      read_halftone_coverage_tsv(tmp.path / "bad.tsv");
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.tsv"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what << "\nexpected " << c.expected;
    }
  }
}

}  // namespace
}  // namespace unscatter
