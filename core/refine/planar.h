#pragma once
// The planar baseline (Elek et al. 2017, as paper §4 describes it): each surface sample owns a
// straight column of voxels below it along its inward normal; negative residuals are pushed down
// the column (the same darkening as Algorithm 1), positive ones lighten the whole column
// uniformly (their recovery from overshooting). No iso-layers, no inside-out lightening: it is
// what the geometry-aware refinement is compared against.
#include <vector>

#include "core/correspond/iso_layers.h"
#include "core/refine/algorithm1.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Per surface sample, the voxels of its column (indices into the correspondences), surface
/// first.
struct PlanarColumns {
  std::vector<size_t> begin;  ///< column of sample s: voxel[begin[s]] .. voxel[begin[s + 1] - 1]
  std::vector<size_t> voxel;
};

/// Marches from each sample's position down its inward normal in steps of one voxel, to
/// `depth_mm`, collecting the voxels it enters that take part in the solution; a column ends at
/// the first voxel whose nearest sample's normal is more than 60 degrees from its own (that
/// voxel lies under another face: a box's side columns would otherwise run along its top).
PlanarColumns build_planar_columns(const SolutionGrid& grid, const Correspondences& correspondences,
                                   double depth_mm);

/// The voxels that stand in for each sample in the iso-layers where it owns none: in each such
/// layer, the first voxel of its column that lies in it (LayerStandIns).
LayerStandIns find_layer_stand_ins(const Correspondences& correspondences,
                                   const PlanarColumns& columns);

/// One planar update of `values` from the residual per sample. Order-free: every column is
/// worked out from the same starting values, and a voxel in several columns takes the mean of
/// their results.
void refine_planar(const PlanarColumns& columns, const std::vector<glm::dvec3>& residual,
                   const RefineParameters& parameters, SolutionValues& values);

}  // namespace unscatter
