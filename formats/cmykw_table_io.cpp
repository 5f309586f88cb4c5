#include "formats/cmykw_table_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>

#include "core/common/error.h"
#include "formats/comment_lines.h"
#include "formats/text_fields.h"

namespace unscatter {

namespace {

// The largest table a file may declare: keeps a corrupt "size" line from allocating gigabytes.
constexpr long kMaxTableSize = 256;

// Five decimals resolve 1e-5 of a material; trailing zeros are dropped ("0", "0.25") because
// most nodes leave some materials out, which keeps the shipped table small.
void append_fraction(std::string& line, float value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%.5f", static_cast<double>(value));
  std::string_view text(buffer, static_cast<size_t>(n));
  if (text.find('.') != std::string_view::npos) {
    while (text.back() == '0') text.remove_suffix(1);
    if (text.back() == '.') text.remove_suffix(1);
  }
  if (text == "-0") text = "0";
  line.append(text);
}

bool is_blank_or_comment(std::string_view line) {
  line = trim(line);
  return line.empty() || line.front() == '#';
}

}  // namespace

CmykwTable as_written(const CmykwTable& table) {
  CmykwTable stored = table;
  for (Cmykw& node : stored.nodes)
    for (float& f : node) {
      std::string text;
      append_fraction(text, f);
      double value = 0.0;
      std::from_chars(text.data(), text.data() + text.size(), value);
      f = static_cast<float>(value);
    }
  return stored;
}

void write_cmykw_table(const CmykwTable& table, const std::filesystem::path& path,
                       const std::string& comment) {
  const size_t n = static_cast<size_t>(table.size);
  if (table.size < 1 || table.nodes.size() != n * n * n)
    throw OutputError(path.string() + ": CMYKW table has " + std::to_string(table.nodes.size()) +
                      " nodes, not size^3 for size " + std::to_string(table.size));
  std::ofstream out(path, std::ios::binary);
  if (!out) throw OutputError(path.string() + ": cannot open for writing");
  write_comment_lines(out, comment);
  out << "# C M Y K W fractions per node; node (r, g, b) over gamma-encoded sRGB, r fastest\n";
  out << "size " << table.size << '\n';
  std::string line;
  for (const Cmykw& node : table.nodes) {
    line.clear();
    for (size_t i = 0; i < node.size(); ++i) {
      if (i > 0) line.push_back(' ');
      append_fraction(line, node[i]);
    }
    line.push_back('\n');
    out << line;
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": write failed");
}

CmykwTable read_cmykw_table(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProfileError(path.string() + ": cannot open CMYKW table");
  long line_number = 0;
  const auto fail = [&](const std::string& what) {
    throw ProfileError(path.string() + ":" + std::to_string(line_number) + ": " + what);
  };

  std::string line;
  CmykwTable table;
  // Header: comments, then "size N".
  for (;;) {
    if (!std::getline(in, line)) {
      ++line_number;
      fail("file ends before the \"size N\" line");
    }
    ++line_number;
    if (is_blank_or_comment(line)) continue;
    const std::string_view text = trim(line);
    constexpr std::string_view kSize = "size";
    if (text.substr(0, kSize.size()) != kSize) fail("expected \"size N\", found \"" + line + "\"");
    const std::string_view number = trim(text.substr(kSize.size()));
    long size = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), size);
    if (ec != std::errc() || end != number.data() + number.size() || number.empty() ||
        text.size() == kSize.size() || (text[kSize.size()] != ' ' && text[kSize.size()] != '\t'))
      fail("expected \"size N\", found \"" + line + "\"");
    if (size < 2 || size > kMaxTableSize)
      fail("table size " + std::to_string(size) + " is not in [2, " +
           std::to_string(kMaxTableSize) + "]");
    table.size = static_cast<int>(size);
    break;
  }

  const size_t n = static_cast<size_t>(table.size);
  const size_t expected = n * n * n;
  table.nodes.reserve(expected);
  while (std::getline(in, line)) {
    ++line_number;
    if (is_blank_or_comment(line)) continue;
    if (table.nodes.size() == expected)
      fail("more than the " + std::to_string(expected) + " node lines of a size " +
           std::to_string(n) + " table");
    Cmykw node{};
    double sum = 0.0;
    int count = 0;
    std::string_view rest = line;
    for (;;) {
      const size_t begin = rest.find_first_not_of(" \t\r");
      if (begin == std::string_view::npos) break;
      rest.remove_prefix(begin);
      const std::string_view token = rest.substr(0, rest.find_first_of(" \t\r"));
      rest.remove_prefix(token.size());
      if (count == kMixingMaterials) fail("more than 5 numbers (C M Y K W) on a node line");
      double value = 0.0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || end != token.data() + token.size())
        fail("not a number: \"" + std::string(token) + "\"");
      if (!(value >= 0.0 && value <= 1.0))
        fail("fraction " + std::string(token) + " is not in [0, 1]");
      node[static_cast<size_t>(count++)] = static_cast<float>(value);
      sum += value;
    }
    if (count != kMixingMaterials)
      fail("expected 5 numbers (C M Y K W), found " + std::to_string(count));
    if (std::abs(sum - 1.0) > 1e-3)
      fail("fractions sum to " + std::to_string(sum) + ", not 1 (within 1e-3)");
    table.nodes.push_back(node);
  }
  if (table.nodes.size() != expected) {
    ++line_number;
    fail("file ends after " + std::to_string(table.nodes.size()) + " of the " +
         std::to_string(expected) + " node lines of a size " + std::to_string(n) + " table");
  }
  return table;
}

}  // namespace unscatter
