#pragma once
// Initialize (§5.5): the first solution, white inside, target colours in a thin shell.
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Sets grid.solution: every voxel with a nearest surface sample and at most `shell_depth_mm`
/// deep takes that sample's target colour, the rest is white. Voxels just outside the surface
/// get colours too, so that trilinear interpolation near the surface never blends in white
/// from outside. Needs compute_nearest_samples first.
void initialize_solution(SolutionGrid& grid, double shell_depth_mm);

}  // namespace unscatter
