#include "formats/pair_gamut_io.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "formats/comment_lines.h"

namespace unscatter {
namespace {

constexpr const char* kHeader = "thickness_mm\tchannel\tvertex\tmean\tdifference";

}  // namespace

void write_pair_gamut_tsv(const PairGamut& gamut, const std::filesystem::path& path,
                          const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot write the pair gamut file");
  write_comment_lines(out, comment);
  out << "# per wall thickness and channel (0 R, 1 G, 2 B), the convex hull of ((c + c') / 2, "
         "|c - c'|) of the face pairs a two-sided wall can show, counter-clockwise\n"
      << kHeader << "\n";
  char text[160];
  for (size_t t = 0; t < gamut.thickness_mm.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const PairHull& hull = gamut.hulls[t][size_t(c)];
      for (size_t v = 0; v < hull.size(); ++v) {
        std::snprintf(text, sizeof text, "%.17g\t%d\t%zu\t%.17g\t%.17g\n", gamut.thickness_mm[t], c,
                      v, hull[v].x, hull[v].y);
        out << text;
      }
    }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

PairGamut read_pair_gamut_tsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the pair gamut file");
  PairGamut gamut;
  std::string line;
  int number = 0;
  bool header = false;
  auto fail = [&](const std::string& what) {
    throw InputError(path.string() + ":" + std::to_string(number) + ": " + what);
  };
  auto check_complete = [&] {
    if (!gamut.hulls.empty())
      for (int c = 0; c < 3; ++c)
        if (gamut.hulls.back()[size_t(c)].empty())
          fail("thickness " + std::to_string(gamut.thickness_mm.back()) +
               " mm has no hull for channel " + std::to_string(c));
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != kHeader) fail(std::string("expected the header \"") + kHeader + "\"");
      header = true;
      continue;
    }
    std::istringstream fields(line);
    double thickness = 0.0, mean = 0.0, difference = 0.0;
    int channel = -1;
    long vertex = -1;
    if (!(fields >> thickness >> channel >> vertex >> mean >> difference))
      fail("expected thickness, channel, vertex, mean and difference");
    if (!(thickness > 0.0) || !std::isfinite(thickness)) fail("thickness must be > 0 mm");
    if (channel < 0 || channel > 2)
      fail("channel " + std::to_string(channel) + " is not 0, 1 or 2");
    if (!(mean >= 0.0 && mean <= 1.0 && difference >= 0.0 && difference <= 1.0))
      fail("vertex outside [0, 1] x [0, 1]");
    if (gamut.thickness_mm.empty() || thickness != gamut.thickness_mm.back()) {
      if (!gamut.thickness_mm.empty() && !(thickness > gamut.thickness_mm.back()))
        fail("thicknesses must increase");
      check_complete();
      gamut.thickness_mm.push_back(thickness);
      gamut.hulls.emplace_back();
    }
    PairHull& hull = gamut.hulls.back()[size_t(channel)];
    if (vertex != long(hull.size()))
      fail("vertex " + std::to_string(vertex) + " where " + std::to_string(hull.size()) +
           " comes next");
    hull.emplace_back(mean, difference);
  }
  if (!header) throw InputError(path.string() + ": not a pair gamut file (no header)");
  check_complete();
  return gamut;
}

}  // namespace unscatter
