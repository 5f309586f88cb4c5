#pragma once
// Multi-surface correspondences (§5.2, Fig. 6): a voxel in a part thinner than 3 mm is close to
// more than one side of it, and light it scatters reaches all of them. Beyond its nearest surface
// sample it gets the closest sample of each further side: rays cast uniformly over the sphere
// find the sides (hits clustered by direction); each cluster is refined with directions drawn
// from a von Mises-Fisher lobe fitted to its best tau candidates, which homes in on the side's
// closest point; lobes that meet are merged and the sides sorted by distance.
#include <cstdint>

#include "core/common/interrupter.h"
#include "core/correspond/iso_layers.h"
#include "core/correspond/mesh_rays.h"
#include "core/correspond/thin_parts.h"

namespace unscatter {

/// How the further correspondences are searched.
struct MultiSurfaceOptions {
  int directions = 64;     ///< uniform rays of the first round (spherical Fibonacci)
  int tau = 8;             ///< best candidates a lobe is fitted to
  int rounds = 8;          ///< refinement rounds per lobe (fewer when a round finds nothing closer)
  int round_samples = 64;  ///< directions drawn from the lobe per round
  /// Sides whose closest points lie closer than this many voxels are one side.
  double separation_voxels = 2.0;
  std::uint64_t seed = 0;
};

/// Fills `correspondences.further`: for every voxel inside the part (depth >= 0) whose nearest
/// sample is thin (`thin`), the samples of up to Correspondences::kFurther further sides, each on
/// another side than the nearest sample (normals more than 90 degrees apart) and no farther than
/// thin_mm minus the voxel's depth, sorted by distance; -1 fills the rest. Deterministic whatever
/// the thread count; throws CancelledError on interruption. Returns the number of voxels that got
/// at least one.
size_t compute_further_correspondences(const SolutionGrid& grid, const MeshRays& rays,
                                       const SampleLocator& locator, const ThinParts& thin,
                                       const MultiSurfaceOptions& options,
                                       Correspondences& correspondences,
                                       Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
