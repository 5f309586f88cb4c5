#include "formats/measured_patches_io.h"

#include <array>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "core/color/color.h"
#include "core/common/error.h"
#include "formats/atomic_output.h"
#include "formats/comment_lines.h"
#include "formats/text_fields.h"

namespace unscatter {
namespace {

std::optional<size_t> find_column(const std::vector<std::string>& header,
                                  std::initializer_list<const char*> names) {
  for (size_t i = 0; i < header.size(); ++i)
    for (const char* name : names)
      if (lower(header[i]) == name) return i;
  return std::nullopt;
}

}  // namespace

std::vector<MeasuredPatch> read_measured_patches(const std::filesystem::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string() + ": cannot open the measurement file");
  std::vector<MeasuredPatch> patches;
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& what) {
    throw InputError(csv.string() + ":" + std::to_string(number) + ": " + what);
  };
  char separator = ',';
  std::vector<std::string> header;
  size_t id_column = 0;
  std::optional<size_t> name_column;
  std::array<size_t, 3> colour_columns{};
  bool lab = true;
  std::set<int> seen;
  while (std::getline(in, line)) {
    ++number;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    if (header.empty()) {
      // The separator is whichever of tab, semicolon and comma the header uses.
      for (char candidate : {'\t', ';', ','})
        if (text.find(candidate) != std::string_view::npos) {
          separator = candidate;
          break;
        }
      header = split_csv_fields(text, separator);
      const auto id = find_column(header, {"sample_id", "id", "patch"});
      if (!id) fail("the header names no patch column (SAMPLE_ID, id or patch)");
      id_column = *id;
      name_column = find_column(header, {"sample_name", "name"});
      const auto l = find_column(header, {"lab_l"}), a = find_column(header, {"lab_a"}),
                 b = find_column(header, {"lab_b"});
      const auto r = find_column(header, {"rgb_r"}), g = find_column(header, {"rgb_g"}),
                 bl = find_column(header, {"rgb_b"});
      if (l && a && b) {
        colour_columns = {*l, *a, *b};
      } else if (r && g && bl) {
        colour_columns = {*r, *g, *bl};
        lab = false;
      } else {
        fail(
            "the header names neither LAB_L, LAB_A, LAB_B (CIELAB D50) nor RGB_R, RGB_G, "
            "RGB_B (8-bit sRGB)");
      }
      continue;
    }
    const std::vector<std::string> fields = split_csv_fields(text, separator);
    auto field = [&](size_t column) -> const std::string& {
      if (column >= fields.size())
        fail("no " + header[column] + " field (" + std::to_string(fields.size()) + " fields, " +
             std::to_string(header.size()) + " in the header)");
      return fields[column];
    };
    MeasuredPatch p;
    p.line = number;
    if (!parse_int(field(id_column), p.id) || p.id <= 0)
      fail(header[id_column] + " '" + field(id_column) + "' is not a patch number");
    if (!seen.insert(p.id).second) fail("patch " + std::to_string(p.id) + " is measured twice");
    if (name_column) p.name = field(*name_column);
    glm::dvec3 value(0.0);
    for (int c = 0; c < 3; ++c) {
      const std::string& f = field(colour_columns[size_t(c)]);
      if (!parse_double(f, value[c]))
        fail(header[colour_columns[size_t(c)]] + " '" + f + "' is not a number");
    }
    if (lab) {
      // L* by definition; a* and b* of printed colours lie within about +-130, and a huge
      // one (1e130 is still a finite double) would overflow the conversion to linear RGB.
      const double low[3] = {0.0, -200.0, -200.0}, high[3] = {100.0, 200.0, 200.0};
      for (int c = 0; c < 3; ++c)
        if (!(value[c] >= low[c] && value[c] <= high[c])) {
          char shown[96];
          std::snprintf(shown, sizeof shown, " %g is outside %g..%g", value[c], low[c], high[c]);
          fail(header[colour_columns[size_t(c)]] + shown);
        }
      p.lab_d50 = value;
      p.linear_rgb = lab_d50_to_linear_rgb(value);
    } else {
      for (int c = 0; c < 3; ++c)
        if (!(value[c] >= 0.0 && value[c] <= 255.0))
          fail(header[colour_columns[size_t(c)]] + " " + std::to_string(value[c]) +
               " is outside 0..255");
      p.linear_rgb = srgb_to_linear(value / 255.0);
      p.lab_d50 = linear_rgb_to_lab_d50(p.linear_rgb);
    }
    patches.push_back(p);
  }
  if (header.empty()) throw InputError(csv.string() + ": no header line (the file is empty)");
  if (patches.empty()) throw InputError(csv.string() + ": no patches after the header");
  return patches;
}

void write_measured_patches(const std::vector<MeasuredPatch>& patches,
                            const std::filesystem::path& csv, const std::string& comment) {
  std::ostringstream out;
  write_comment_lines(out, comment);
  out << "SAMPLE_ID,SAMPLE_NAME,LAB_L,LAB_A,LAB_B\n";
  for (const MeasuredPatch& p : patches) {
    std::string name;
    for (char c : p.name) name += c == '"' ? std::string("\"\"") : std::string(1, c);
    char row[64];
    std::snprintf(row, sizeof row, ",%.4f,%.4f,%.4f\n", p.lab_d50.x, p.lab_d50.y, p.lab_d50.z);
    out << p.id << ",\"" << name << '"' << row;
  }
  write_file_atomically(csv, out.str());
}

}  // namespace unscatter
