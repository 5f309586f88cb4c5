#pragma once
// Algorithm 1 of the paper (§5.5, DESIGN section 4 "Refine"): one update of the solution from
// the residual between target and prediction at every surface sample, dispersed over the
// iso-layers: lighten inside-out, darken outside-in, then lighten along further correspondences.
#include <vector>

#include <glm/vec3.hpp>

#include "core/correspond/iso_layers.h"
#include "core/refine/initialize.h"

namespace unscatter {

/// The constants of Algorithm 1.
struct RefineParameters {
  double c_p = 0.5;  ///< share of the negative residual a voxel takes (Elek et al. 2017)
  double c_a = 4.0;  ///< scale of what a voxel could not take before it travels deeper (paper: 12)
  double compression_stop_mm =
      0.25;  ///< no compression of the lightening this close to the surface
  /// Decay length [mm] of a voxel's influence on a sample across a thin part: the secondary
  /// Lighten passes give a voxel at distance d from the further sample exp(-d / length) of the
  /// residual (0: all of it, as the paper writes Algorithm 1). 0.65 is how fast the direct
  /// mode's cross-talk falls with wall thickness on the two-sided chart (BENCHMARKS.md).
  double negotiation_length_mm = 0.65;
};

/// The share exp(-distance / negotiation_length_mm) of a further sample's residual that a voxel
/// `distance_mm` from it takes in the secondary Lighten passes (1 when the length is 0).
double negotiation_influence(const RefineParameters& parameters, double distance_mm);

/// Applies one update to `values` (the solution per voxel of `correspondences`) from
/// `residual` = target - prediction per surface sample (linear RGB). Order-free: inside one
/// iso-layer every voxel reads the residual its sample carried into the layer, and the residual
/// carried on is the mean over the layer's voxels of that sample, so the result depends on
/// neither visiting order nor threads. Values stay in [0, 1].
void refine_solution(const Correspondences& correspondences,
                     const std::vector<glm::dvec3>& residual, const RefineParameters& parameters,
                     SolutionValues& values);

}  // namespace unscatter
