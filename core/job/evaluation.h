#pragma once
// What the job's report measures (DESIGN section 5, "job report"): a solution halftoned and
// predicted at the report's paths, against the mapped targets, and the direct mode's solution
// of the same job for comparison.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/common/interrupter.h"
#include "core/job/job.h"
#include "core/predict/material_grid.h"

namespace unscatter {

/// One solution's predicted appearance and its error.
struct SolutionEvaluation {
  std::vector<glm::dvec3> predicted;  ///< linear RGB per surface sample
  std::vector<double> delta_e;        ///< CIEDE2000 against the mapped target, per sample
  double mean_delta_e = 0.0;
  double p95_delta_e = 0.0;
  std::uint64_t spp = 0;
  double seconds = 0.0;
  MaterialGrid medium;  ///< the halftoned print that was predicted (for previews)
};

/// The direct mode's solution on the job's correspondences: the original targets in the
/// `shell_mm` shell over white, halftoned with that shell (what printer software does).
SolutionValues direct_solution(const JobState& job, double shell_mm);

/// Halftones `solution` with `halftone` and predicts every surface sample at `spp` paths with
/// `seed` (give the report a seed apart from the loop's, so it does not grade the loop on the
/// noise it was fitted to). Deterministic; throws CancelledError on interruption.
SolutionEvaluation evaluate_solution(JobState& job, const PrinterProfile& profile,
                                     const SolutionValues& solution,
                                     const HalftoneOptions& halftone, std::uint64_t spp,
                                     std::uint64_t seed, Interrupter& interrupter);

/// Of all black and colour (C, M, Y, K) printer voxels of `medium`, the share within `depth_mm`
/// below the surface (paper Fig. 9: compensation keeps absorbing material near the surface).
/// 0 when there are none.
double absorber_share_near_surface(const JobState& job, const PrinterProfile& profile,
                                   const MaterialGrid& medium, double depth_mm);

/// Michelson contrast (Ymax - Ymin) / (Ymax + Ymin) of a line-pair pattern from the luminance of
/// its samples: `phase` in [0, 1) is each sample's position within its period (dark half first:
/// [0, 0.5) dark, [0.5, 1) light); the central halves of each half ([0.125, 0.375) and
/// [0.625, 0.875)) are averaged, so samples on the transitions do not count. 0 when either half
/// has no sample.
double michelson_contrast(const std::vector<glm::dvec3>& linear_rgb,
                          const std::vector<double>& phase);

/// The imprint of another image on a prediction: per channel, the part of `predicted` that the
/// `aimed` target explains (its least-squares line) is removed; the rest, pooled over channels,
/// is correlated with `other` (the image on the other side). 0 when either has no variance.
/// The three vectors are parallel.
double imprint_correlation(const std::vector<glm::dvec3>& predicted,
                           const std::vector<glm::dvec3>& aimed,
                           const std::vector<glm::dvec3>& other);

/// Cross-talk on one face of a job's thin parts: its thin samples (ThinParts) that have an
/// opposite sample and look up (side +1: normal z > 0.5 in the printer frame) or down (side -1).
struct FaceCrossTalk {
  size_t samples = 0;
  /// imprint_correlation of the prediction, the mapped target the loop aimed at and the opposite
  /// sample's original (texture) target.
  double imprint = 0.0;
  double mean_de2000_original = 0.0;  ///< CIEDE2000 against the original (unmapped) target
};
FaceCrossTalk face_cross_talk(const JobState& job, const std::vector<glm::dvec3>& predicted,
                              int side);

}  // namespace unscatter
