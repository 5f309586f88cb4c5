#pragma once
// The RGB -> CMYKW look-up table file of a profile (a text table, see write_cmykw_table).
#include <filesystem>

#include "core/profile/printer_profile.h"

namespace unscatter {

/// Writes the table as text: '#' comment lines, then "size N", then N^3 lines of
/// "C M Y K W" fractions in node order (r fastest, then g, then b).
void write_cmykw_table(const CmykwTable& table, const std::filesystem::path& path,
                       const std::string& comment = {});
/// The table as write_cmykw_table() stores it and read_cmykw_table() gives it back (five
/// decimals): what a profile prints with, for checks made before the file is written.
CmykwTable as_written(const CmykwTable& table);
/// Reads a table written by write_cmykw_table; throws ProfileError naming the file and line.
CmykwTable read_cmykw_table(const std::filesystem::path& path);

}  // namespace unscatter
