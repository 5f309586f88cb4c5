#pragma once
// Initialize (§5.5): the first solution, white inside, target colours in a thin shell; and the
// solution as a volume the halftone reads.
#include <vector>

#include <glm/vec3.hpp>

#include "core/correspond/iso_layers.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// The solution (the "desired appearance", linear RGB in [0, 1]) per voxel of the
/// correspondences, in their order. Voxels without an entry are white.
using SolutionValues = std::vector<glm::vec3>;

/// The first solution: every voxel at most `shell_depth_mm` deep (voxels just outside included,
/// so that trilinear interpolation near the surface never blends in white from outside) takes
/// its nearest sample's colour in `targets` (one per surface sample), the rest is white.
SolutionValues initialize_solution(const Correspondences& correspondences,
                                   const std::vector<glm::vec3>& targets, double shell_depth_mm);

/// The solution as an OpenVDB grid on the solution grid's transform, background white (1,1,1).
openvdb::Vec3SGrid::Ptr solution_volume(const SolutionGrid& grid,
                                        const Correspondences& correspondences,
                                        const SolutionValues& values);

}  // namespace unscatter
