#pragma once
// Per-slice serpentine Floyd-Steinberg error diffusion over the five mixing materials (§5.3):
// the error is a vector in mixture space, so every voxel gets exactly one material and local
// averages keep the tonal mixture.
#include <cstdint>
#include <vector>

#include "core/profile/printer_profile.h"

namespace unscatter {

/// The pixels [begin, end) of one row; empty when begin >= end.
struct PixelSpan {
  int begin = 0;
  int end = 0;
};

/// Threshold modulation of the diffusion (Knox & Eschbach 1993, "Threshold modulation in error
/// diffusion"; Ulichney's dithered threshold): a pixel chooses the largest of its diffused
/// values plus a deterministic noise, uniform in [-amplitude / 2, amplitude / 2) per material,
/// while the error it passes on is the unmodulated one, so local means are kept. Without it a
/// tint starts late: the error of a fraction f grows by f per row, so a 0.1 % tint waits 500
/// rows for its first dot and, on a smaller region, comes all in its last row; and every slice
/// of a uniform mixture is the same pattern, stacked into columns. Amplitude 1 starts tints at
/// once without adding dots (larger overshoots at a region's start); at most 1, a pure mixture
/// with no error stays pure. 0: textbook Floyd-Steinberg.
struct ThresholdModulation {
  float amplitude = 0.0f;
  std::uint64_t key = 0;  ///< which noise, e.g. the slice's index: slices then differ
};

/// Halftones one slice of `width` x `height` pixels, row 0 first. `region` 0 marks fixed pixels
/// (clear coat, empty) that neither take nor pass on error; other values are regions (the
/// direct mode's colour shell and its white core) between which no error flows, so that each
/// keeps its own mean mixture. The Floyd-Steinberg weights of a pixel are renormalized over its
/// neighbours of the same region so that no error is lost inside a region. For each masked pixel,
/// `chosen` receives the mixing material (0..4 = C,M,Y,K,W). Rows alternate direction (serpentine)
/// to avoid directional worms. The noise of `modulation` depends only on the key and the pixel.
void diffuse_errors(int width, int height, const std::vector<Cmykw>& desired,
                    const std::vector<uint8_t>& region, std::vector<uint8_t>& chosen,
                    const ThresholdModulation& modulation = {});

/// The same diffusion, visiting only `spans[y]` of each row y, which must hold every pixel of
/// row y whose region is not 0: the work follows the regions, not the slice. Reads `desired`
/// and writes `chosen` only at region pixels (width * height entries each, row-major).
void diffuse_errors(int width, int height, const Cmykw* desired, const uint8_t* region,
                    const PixelSpan* spans, uint8_t* chosen,
                    const ThresholdModulation& modulation = {});

}  // namespace unscatter
