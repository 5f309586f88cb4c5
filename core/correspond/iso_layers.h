#pragma once
// Correspondence (§5.2): iso-layers, the voxels of equal rounded distance to the surface, each
// with its nearest surface sample. Algorithm 1 walks them deepest-first (lighten) and
// surface-first (darken); the layer index comes from an exact closest-point distance to the
// mesh, not from the level set, whose interior values drift deeper in.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/common/interrupter.h"
#include "core/scene/mesh_topology.h"
#include "core/scene/scene.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Every voxel that takes part in the solution, ordered by iso-layer, then by (z, y, x).
struct Correspondences {
  /// Further correspondences per voxel that thin parts will add (§5.2: nearest + lambda = 8).
  static constexpr int kFurther = 8;

  std::vector<openvdb::Coord> voxel;
  std::vector<int32_t> nearest;  ///< its nearest surface sample (index into the samples)
  std::vector<float> depth_mm;   ///< exact distance below the surface [mm]; negative outside
  /// Voxels of iso-layer z are [layer_begin[z], layer_begin[z + 1]); layer 0 holds the surface
  /// voxels and the voxels just outside that interpolation reads.
  std::vector<size_t> layer_begin;
  /// Further surface samples of voxels in thin parts (-1: none), parallel to `voxel` when
  /// computed; empty for the thick-part pipeline.
  std::vector<std::array<int32_t, kFurther>> further;
  /// Distance from the voxel's centre to each further sample [mm], parallel to `further`.
  std::vector<std::array<float, kFurther>> further_mm;
  double layer_mm = 0.0;  ///< iso-layer spacing (the solution voxel size)

  size_t size() const { return voxel.size(); }
  int layers() const { return layer_begin.empty() ? 0 : int(layer_begin.size()) - 1; }
};

/// Builds the iso-layers down to `max_depth_mm` below the surface, plus the voxels up to
/// `max_height_mm` outside it (in layer 0). Needs the nearest samples (compute_nearest_samples
/// over at least that band). A voxel's depth is the smallest distance from its centre to the
/// triangles of the nearest samples of itself and its 26 neighbours and to the triangles sharing
/// a vertex of `welded` with those (triangles may be smaller than voxels); its layer is round(depth
/// / voxel size). Deterministic; throws CancelledError on interruption.
Correspondences compute_iso_layers(const SolutionGrid& grid, const Scene& scene,
                                   const WeldedMesh& welded,
                                   const openvdb::Int32Grid& nearest_sample, double max_depth_mm,
                                   double max_height_mm,
                                   Interrupter& interrupter = null_interrupter());

}  // namespace unscatter
