#pragma once
// Content-aware gamut mapping (§6.2, DESIGN section 4): where a part is thinner than 3 mm, the
// colour of each surface sample and of its opposite sample must be a pair the wall can show.
// The surface colours are smoothed with a Gaussian first (each colour then answers for its
// neighbourhood, as the light that crosses the wall does); a pair outside the pair gamut of
// the wall's thickness moves to the closest achievable pair (CIE94 on both faces): one face
// keeps its colour, takes one of its nearest colours of a dense CIELCh sampling of the printer
// gamut or a colour on the way from its own to its per-channel clip onto the hulls (a pair far
// out of gamut finds its closest pair there, beyond the nearest samples), and the other takes
// the closest colour the wall's hulls allow opposite it. The target
// itself moves by what its smoothed colour moved, so texture detail finer than the smoothing
// survives.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/common/interrupter.h"
#include "core/correspond/thin_parts.h"
#include "core/gamut/pair_gamut.h"
#include "core/gamut/printer_gamut.h"

namespace unscatter {

/// How the content-aware mapping samples and smooths.
struct ContentAwareOptions {
  double smoothing_mm = 0.3;    ///< Gaussian sigma of the surface colours along the surface
  double lightness_step = 4.0;  ///< of the LCh sampling (L* units)
  double chroma_step = 6.0;     ///< (C*ab units)
  double hue_step_deg = 10.0;
  int candidates = 64;  ///< nearest sampled colours per face the pair is chosen from
  int line_steps = 32;  ///< steps from each face's colour to its per-channel clip, also tried
};

/// What the mapping did.
struct ContentAwareMapping {
  std::vector<glm::vec3> targets;  ///< per surface sample (linear RGB): the mapped targets
  std::vector<uint8_t> moved;      ///< 1 where the sample's pair was out of gamut and moved
  size_t thin_pairs = 0;           ///< thin samples that have an opposite sample
  size_t moved_count = 0;
  size_t lch_samples = 0;  ///< achievable colours the pairs were chosen from
};

/// Maps `targets` (per surface sample, already inside the printer gamut) of the thin samples of
/// `thin` into `pair_gamut` (closed over both orders of a pair, symmetric_pair_gamut); thick
/// samples keep theirs. Colours the search picks from lie in
/// `printer_gamut`. Deterministic whatever the thread count; throws CancelledError on
/// interruption, Error when `pair_gamut` is empty.
ContentAwareMapping map_thin_pairs(const SolutionGrid& grid, const ThinParts& thin,
                                   const PairGamut& pair_gamut, const PrinterGamut& printer_gamut,
                                   const std::vector<glm::vec3>& targets,
                                   const ContentAwareOptions& options = {},
                                   Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
