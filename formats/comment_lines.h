#pragma once
// The '#' comment header the project's TSV data files open with.
#include <ostream>
#include <sstream>
#include <string>

namespace unscatter {

/// Writes each line of `comment` as "# line".
inline void write_comment_lines(std::ostream& out, const std::string& comment) {
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
}

}  // namespace unscatter
