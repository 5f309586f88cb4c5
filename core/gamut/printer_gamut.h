#pragma once
// The printer gamut and the conventional gamut mapping (§5.1, DESIGN section 4): the colours a
// thick uniform patch of some CMYKW mixture shows, and a mapping of targets into them.
//
// Method: a segment-maxima gamut boundary descriptor (Morovic & Luo) in CIE LCh — per hue
// sector and lightness step, the largest chroma any mixture reaches — and HPMINDE, the
// hue-preserving minimum-colour-difference clip (CIE 156:2004's reference algorithm): a colour
// inside is left alone, one outside moves to the closest point of its own hue plane's gamut
// (Euclidean in L and C). Chosen because it is the reference clip and keeps hue, which viewers
// notice first; it does not compress, so in-gamut colours keep their exact values.
#include <vector>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "core/halftone/cmykw_mixture.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

/// Which colours thick patches of the printer's mixtures show, and the clip into them.
class PrinterGamut {
 public:
  static constexpr int kHueSectors = 120;      ///< 3 degrees each
  static constexpr int kLightnessSteps = 101;  ///< L = 0, 1, ..., 100

  PrinterGamut() = default;
  /// The gamut of the given linear RGB colours (the predicted colours of thick patches).
  explicit PrinterGamut(const std::vector<glm::dvec3>& patch_linear_rgb);

  /// The gamut of the profile's mixtures: every C, M, Y, K on `levels` quadratic steps (and W
  /// the rest) predicted by the tonal mixture model with `curve` (cmykw_mixture.h).
  static PrinterGamut from_profile(const PrinterProfile& profile, const ReflectanceCurve& curve,
                                   int levels = 24);
  /// A stored gamut (calibration data); throws Error when its dimensions are not this class's.
  explicit PrinterGamut(const GamutBoundary& boundary);
  /// The descriptor, for storing with the profile.
  GamutBoundary boundary() const;

  /// Whether a CIELAB colour lies inside (within the descriptor's resolution).
  bool contains_lab(const glm::dvec3& lab) const;
  /// HPMINDE: `lab` itself when inside, else the closest in-gamut colour of the same hue.
  glm::dvec3 map_lab(const glm::dvec3& lab) const;
  /// map_lab on linear RGB; the result is clamped to [0, 1].
  glm::dvec3 map_linear_rgb(const glm::dvec3& linear_rgb) const;
  /// Lightness range of the gamut (the neutral axis's ends).
  double min_lightness() const { return min_l_; }
  double max_lightness() const { return max_l_; }
  bool empty() const { return chroma_.empty(); }

 private:
  // Largest chroma per (hue sector, L step); -1 where no mixture reaches that lightness there.
  std::vector<float> chroma_;
  double min_l_ = 0.0, max_l_ = 0.0;
  float max_chroma(int sector, int step) const {
    return chroma_[size_t(sector) * kLightnessSteps + size_t(step)];
  }
};

}  // namespace unscatter
