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

/// Voxels that stand in for a surface sample in the iso-layers where it owns none. Samples are
/// about as dense as solution voxels, and under a convex surface the voxels of a layer get fewer
/// with depth, so some samples are nobody's nearest in a layer; their darkening then goes into
/// the voxel of that layer straight below them (their column, planar.h), shared with its owner,
/// instead of waiting for a deeper layer. Entries of layer z: [layer_begin[z], layer_begin[z+1]).
struct LayerStandIns {
  std::vector<size_t> layer_begin;
  std::vector<int32_t> sample;
  std::vector<size_t> voxel;  ///< index into the correspondences, a voxel of that layer
};

/// The share exp(-distance / negotiation_length_mm) of a further sample's residual that a voxel
/// `distance_mm` from it takes in the secondary Lighten passes (1 when the length is 0).
double negotiation_influence(const RefineParameters& parameters, double distance_mm);

/// Applies one update to `values` (the solution per voxel of `correspondences`) from
/// `residual` = target - prediction per surface sample (linear RGB). Order-free: inside one
/// iso-layer every voxel reads the residual its sample carried into the layer, and the residual
/// carried on is the mean over the layer's voxels of that sample, so the result depends on
/// neither visiting order nor threads. Values stay in [0, 1].
/// With `stand_ins`, Darken also gives each sample the voxels that stand in for it.
void refine_solution(const Correspondences& correspondences,
                     const std::vector<glm::dvec3>& residual, const RefineParameters& parameters,
                     SolutionValues& values, const LayerStandIns* stand_ins = nullptr);

}  // namespace unscatter
