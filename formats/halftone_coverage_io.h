#pragma once
// The halftone-aware correction a profile's calibration stores (calibration.halftone_coverage):
// a TSV with one row per knot fraction, the effective fraction of each ink per R, G, B channel.
#include <filesystem>
#include <string>

#include "core/profile/printer_profile.h"

namespace unscatter {

/// Writes `coverage` to `path` ('#' lines from `comment`; a header and the sharing per channel;
/// a header and "fraction<TAB>cyan_r<TAB>cyan_g ... black_b" rows; doubles exactly as held);
/// throws OutputError.
void write_halftone_coverage_tsv(const HalftoneCoverage& coverage,
                                 const std::filesystem::path& path, const std::string& comment);

/// Reads a file written by write_halftone_coverage_tsv(); throws InputError naming the file and
/// line for a bad header, a short row, sharing outside [0, 1], fractions not increasing in
/// (0, 1), or an effective fraction outside [0, 1] or decreasing along the knots.
HalftoneCoverage read_halftone_coverage_tsv(const std::filesystem::path& path);

}  // namespace unscatter
