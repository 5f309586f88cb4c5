#pragma once
// The ColorChecker Classic's 24 colours: test targets of the charts and the calibration.
#include <array>
#include <cstdint>
#include <string>

namespace unscatter {

/// One ColorChecker Classic patch: 1-based index in the standard order, name, 8-bit sRGB.
struct ColorCheckerPatch {
  int index;
  const char* name;
  std::array<uint8_t, 3> srgb;
};

/// The 24 ColorChecker Classic patches (dark skin ... black 2), the values of
/// ../shared/data/reference/colorchecker_srgb.tsv (post-2014 Lab D50, Bradford to D65 sRGB).
const std::array<ColorCheckerPatch, 24>& colorchecker_patches();

/// A patch's name as charts and calibration reports give it: "colorchecker 02 light skin".
std::string colorchecker_name(const ColorCheckerPatch& patch);

}  // namespace unscatter
