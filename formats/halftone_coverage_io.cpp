#include "formats/halftone_coverage_io.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "formats/comment_lines.h"

namespace unscatter {
namespace {

constexpr const char* kHeader =
    "fraction\tcyan_r\tcyan_g\tcyan_b\tmagenta_r\tmagenta_g\tmagenta_b\tyellow_r\tyellow_g\t"
    "yellow_b\tblack_r\tblack_g\tblack_b";
constexpr const char* kSharingHeader = "sharing_r\tsharing_g\tsharing_b";
constexpr int kInks = kMixingMaterials - 1;

}  // namespace

void write_halftone_coverage_tsv(const HalftoneCoverage& coverage,
                                 const std::filesystem::path& path, const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot write the halftone coverage file");
  write_comment_lines(out, comment);
  out << "# effective fraction e(f) of each ink's halftoned voxels per R, G, B channel at the "
         "fraction f of a thick single-ink patch; e(0) = 0, e(1) = 1, linear between knots\n";
  char text[96];
  out << "# sharing: how much the other inks' fraction counts toward an ink's coverage\n"
      << kSharingHeader << "\n";
  std::snprintf(text, sizeof text, "%.17g\t%.17g\t%.17g\n", coverage.sharing.x, coverage.sharing.y,
                coverage.sharing.z);
  out << text << kHeader << "\n";
  for (size_t k = 0; k < coverage.knots.size(); ++k) {
    std::snprintf(text, sizeof text, "%.17g", coverage.knots[k]);
    out << text;
    for (int i = 0; i < kInks; ++i)
      for (int c = 0; c < 3; ++c) {
        std::snprintf(text, sizeof text, "\t%.17g", coverage.effective[size_t(i)][k][c]);
        out << text;
      }
    out << "\n";
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

HalftoneCoverage read_halftone_coverage_tsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the halftone coverage file");
  HalftoneCoverage coverage;
  std::string line;
  int number = 0;
  int part = 0;  // 0: sharing header, 1: sharing, 2: knot header, 3: knots
  auto fail = [&](const std::string& what) {
    throw InputError(path.string() + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    if (part == 0) {
      if (line != kSharingHeader)
        fail(std::string("expected the header \"") + kSharingHeader + "\"");
      ++part;
      continue;
    }
    if (part == 1) {
      glm::dvec3& share = coverage.sharing;
      if (!(fields >> share.x >> share.y >> share.z)) fail("expected three sharing values");
      for (int c = 0; c < 3; ++c)
        if (!(share[c] >= 0.0 && share[c] <= 1.0)) fail("sharing outside [0, 1]");
      ++part;
      continue;
    }
    if (part == 2) {
      if (line != kHeader) fail(std::string("expected the header \"") + kHeader + "\"");
      ++part;
      continue;
    }
    double f = 0.0;
    if (!(fields >> f)) fail("expected a fraction");
    if (!(f > 0.0 && f < 1.0)) fail("fraction " + std::to_string(f) + " outside (0, 1)");
    if (!coverage.knots.empty() && !(f > coverage.knots.back())) fail("fractions must increase");
    for (int i = 0; i < kInks; ++i) {
      glm::dvec3 e;
      for (int c = 0; c < 3; ++c)
        if (!(fields >> e[c])) fail("expected 12 effective fractions after the fraction");
      for (int c = 0; c < 3; ++c) {
        if (!(e[c] >= 0.0 && e[c] <= 1.0)) fail("effective fraction outside [0, 1]");
        if (!coverage.effective[size_t(i)].empty() &&
            e[c] < coverage.effective[size_t(i)].back()[c])
          fail("effective fractions must not decrease along the fractions");
      }
      coverage.effective[size_t(i)].push_back(e);
    }
    std::string extra;
    if (fields >> extra) fail("more than 13 columns");
    coverage.knots.push_back(f);
  }
  if (part < 3 || coverage.knots.empty())
    throw InputError(path.string() + ": not a complete halftone coverage file");
  return coverage;
}

}  // namespace unscatter
