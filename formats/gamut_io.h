#pragma once
// The printer gamut a profile's calibration stores (calibration.gamut): a TSV of the segment-
// maxima boundary, one row per hue sector and lightness step that some mixture reaches.
#include <filesystem>
#include <string>

#include "core/profile/printer_profile.h"

namespace unscatter {

/// Writes `gamut` to `path` ('#' lines from `comment`, then a dimensions line, a header and
/// "sector<TAB>lightness<TAB>max_chroma" rows; floats exactly as held); throws OutputError.
void write_gamut_tsv(const GamutBoundary& gamut, const std::filesystem::path& path,
                     const std::string& comment);

/// Reads a file written by write_gamut_tsv(); throws InputError naming the file and line.
GamutBoundary read_gamut_tsv(const std::filesystem::path& path);

}  // namespace unscatter
