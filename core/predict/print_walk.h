#pragma once
// The material grid and the coat boundary of a print in the form the Monte Carlo walk
// (transport.h) takes them; shared by surface prediction and the preview renderer.
#include <array>
#include <cstdint>
#include <limits>

#include "core/predict/boundary.h"
#include "core/predict/material_grid.h"
#include "core/predict/shell_tracing.h"
#include "core/predict/transport.h"
#include "core/profile/printer_profile.h"

namespace unscatter {

// One colour channel of the material grid as the walk sees it: a coefficient table per label.
// With `shells`, the labels present carry shell tables too (fetched here, before any parallel
// work) and big steps follow the grid's homogeneous_radius_mm.
class GridChannelMedium {
 public:
  GridChannelMedium(const MaterialGrid& grid, int channel, bool shells) : grid_(grid) {
    for (int label = 0; label < 256; ++label) {
      const LabelOptics& o = grid.optics(uint8_t(label));
      const double sigma_t = o.sigma_t[channel], albedo = o.albedo[channel], g = o.g[channel];
      const bool present = grid.label_counts()[size_t(label)] > 0;
      coefficients_[size_t(label)] =
          shells && present ? ScatteringCoefficients::make_with_shells(sigma_t, albedo, g)
                            : ScatteringCoefficients::make(sigma_t, albedo, g);
    }
    majorant_ = grid.majorant()[channel];
  }
  double majorant() const { return majorant_; }
  const ScatteringCoefficients& coefficients(const glm::dvec3& p) const {
    return coefficients_[grid_.label_at(p)];
  }
  double homogeneous_radius(const glm::dvec3& p) const { return grid_.homogeneous_radius_mm(p); }

 private:
  const MaterialGrid& grid_;
  std::array<ScatteringCoefficients, 256> coefficients_;  // with shell tables where `shells`
  double majorant_ = 0.0;
};

// The coat's outer surface as the walk sees it: only crossings out of the print count
// (Boundary::exit_crossing), so the crossing a path starts on after an internal reflection is
// skipped and no real one close by is.
class PrintBoundary {
 public:
  explicit PrintBoundary(const Boundary& boundary) : boundary_(boundary) {}
  BoundaryHit intersect(const glm::dvec3& p, const glm::dvec3& d,
                        double tmax = std::numeric_limits<double>::infinity()) const {
    BoundaryHit hit;
    if (const auto crossing = boundary_.exit_crossing(p, d, tmax)) {
      hit.distance = crossing->distance;
      hit.normal = crossing->normal;
      hit.face = 0;
    }
    return hit;
  }
  double clearance(const glm::dvec3& p) const { return boundary_.clearance(p); }

 private:
  const Boundary& boundary_;
};

/// The walk of a whole-print prediction: the profile's index of refraction, and with `fast` the
/// speed-ups that keep the answer (rays that look ahead, reused clearances, prefetched step
/// tables; BENCHMARKS.md "Faster walk"). Without them: the walk the speed-ups are measured
/// against.
inline WalkSettings prediction_walk_settings(const PrinterProfile& profile, bool fast) {
  WalkSettings walk;
  walk.eta_inside = profile.index_of_refraction;
  if (fast) {
    walk.ray_lookahead_mfp = kRayLookaheadMfp;
    walk.reuse_clearance = true;
    walk.prefetch_steps = true;
  }
  return walk;
}

}  // namespace unscatter
