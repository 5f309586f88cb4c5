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

/// Halftones one slice of `width` x `height` pixels, row 0 first. `region` 0 marks fixed pixels
/// (clear coat, empty) that neither take nor pass on error; other values are regions (the
/// direct mode's colour shell and its white core) between which no error flows, so that each
/// keeps its own mean mixture. The Floyd-Steinberg weights of a pixel are renormalized over its
/// neighbours of the same region so that no error is lost inside a region. For each masked pixel,
/// `chosen` receives the mixing material (0..4 = C,M,Y,K,W). Rows alternate direction (serpentine)
/// to avoid directional worms.
void diffuse_errors(int width, int height, const std::vector<Cmykw>& desired,
                    const std::vector<uint8_t>& region, std::vector<uint8_t>& chosen);

/// The same diffusion, visiting only `spans[y]` of each row y, which must hold every pixel of
/// row y whose region is not 0: the work follows the regions, not the slice. Reads `desired`
/// and writes `chosen` only at region pixels (width * height entries each, row-major).
void diffuse_errors(int width, int height, const Cmykw* desired, const uint8_t* region,
                    const PixelSpan* spans, uint8_t* chosen);

}  // namespace unscatter
