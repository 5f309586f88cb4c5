#pragma once
// Correspondence (§5.2), first part: each voxel's nearest surface sample.
#include "core/common/interrupter.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Each voxel's nearest surface sample (index into grid.samples; background -1), for every voxel
/// from `max_height_mm` outside to `max_depth_mm` inside the surface, by a wavefront that starts at
/// the surface voxels and lets each new voxel take, of its 26 neighbours' samples, the one closest
/// to its centre. Deterministic: each wavefront is computed from the previous one only.
openvdb::Int32Grid::Ptr compute_nearest_samples(const SolutionGrid& grid, double max_depth_mm,
                                                double max_height_mm,
                                                Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
