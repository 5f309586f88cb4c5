#include "formats/gamut_io.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "formats/comment_lines.h"

namespace unscatter {
namespace {

constexpr const char* kDimensions = "hue_sectors\tlightness_steps\tmin_lightness\tmax_lightness";
constexpr const char* kHeader = "sector\tlightness\tmax_chroma";

}  // namespace

void write_gamut_tsv(const GamutBoundary& gamut, const std::filesystem::path& path,
                     const std::string& comment) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot write the gamut file");
  write_comment_lines(out, comment);
  out << "# segment maxima in CIE LCh (D65): the largest chroma a mixture reaches per hue sector "
         "(360/hue_sectors degrees) and lightness step (L = step); steps absent: none\n";
  char text[128];
  // %.17g and %.9g read back to the same double and float.
  std::snprintf(text, sizeof text, "%d\t%d\t%.17g\t%.17g\n", gamut.hue_sectors,
                gamut.lightness_steps, gamut.min_lightness, gamut.max_lightness);
  out << kDimensions << "\n" << text << kHeader << "\n";
  for (int s = 0; s < gamut.hue_sectors; ++s)
    for (int l = 0; l < gamut.lightness_steps; ++l) {
      const float c = gamut.max_chroma[size_t(s) * size_t(gamut.lightness_steps) + size_t(l)];
      if (c < 0.0f) continue;
      std::snprintf(text, sizeof text, "%d\t%d\t%.9g\n", s, l, double(c));
      out << text;
    }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

GamutBoundary read_gamut_tsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the gamut file");
  GamutBoundary gamut;
  std::string line;
  int number = 0, part = 0;  // 0: dimensions header, 1: dimensions, 2: row header, 3: rows
  auto fail = [&](const std::string& what) {
    throw InputError(path.string() + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    if (part == 0) {
      if (line != kDimensions) fail(std::string("expected the header \"") + kDimensions + "\"");
    } else if (part == 1) {
      if (!(fields >> gamut.hue_sectors >> gamut.lightness_steps >> gamut.min_lightness >>
            gamut.max_lightness) ||
          gamut.hue_sectors < 1 || gamut.lightness_steps < 1 || gamut.hue_sectors > 3600 ||
          gamut.lightness_steps > 1001)
        fail("expected hue sectors (1-3600), lightness steps (1-1001) and the lightness range");
      gamut.max_chroma.assign(size_t(gamut.hue_sectors) * size_t(gamut.lightness_steps), -1.0f);
    } else if (part == 2) {
      if (line != kHeader) fail(std::string("expected the header \"") + kHeader + "\"");
    } else {
      int s = -1, l = -1;
      float c = -1.0f;
      if (!(fields >> s >> l >> c)) fail("expected sector, lightness step and chroma");
      if (s < 0 || s >= gamut.hue_sectors || l < 0 || l >= gamut.lightness_steps)
        fail("sector " + std::to_string(s) + " or lightness step " + std::to_string(l) +
             " outside the dimensions");
      if (!(c >= 0.0f && c < 200.0f)) fail("chroma outside [0, 200)");
      gamut.max_chroma[size_t(s) * size_t(gamut.lightness_steps) + size_t(l)] = c;
      continue;
    }
    ++part;
  }
  if (part < 3) throw InputError(path.string() + ": not a complete gamut file");
  return gamut;
}

}  // namespace unscatter
