#pragma once
// The pair gamut a profile's calibration stores (calibration.pair_gamut): a TSV of the hulls'
// vertices, one row per thickness, channel and vertex, counter-clockwise.
#include <filesystem>
#include <string>

#include "core/gamut/pair_gamut.h"

namespace unscatter {

/// Writes `gamut` to `path` ('#' lines from `comment` first, then a header and
/// "thickness_mm<TAB>channel<TAB>vertex<TAB>mean<TAB>difference" rows, doubles exactly);
/// throws OutputError.
void write_pair_gamut_tsv(const PairGamut& gamut, const std::filesystem::path& path,
                          const std::string& comment);

/// Reads a file written by write_pair_gamut_tsv(); throws InputError naming the file and line
/// (bad numbers, a channel outside 0-2, vertices out of order, thicknesses not increasing, a
/// point outside [0, 1] x [0, 1], a thickness without all three channels).
PairGamut read_pair_gamut_tsv(const std::filesystem::path& path);

}  // namespace unscatter
