#pragma once
// Voxelize (§5.1): OpenVDB level set of the welded mesh at the solution voxel size, with the
// closest triangle per voxel, then one surface sample per surface voxel.
#include "core/common/interrupter.h"
#include "core/scene/mesh_repair.h"
#include "core/scene/mesh_topology.h"
#include "core/scene/scene.h"
#include "core/voxelize/solution_grid.h"

namespace unscatter {

/// Settings of the voxelization.
struct VoxelizeOptions {
  double voxel_mm = 25.4 / 300.0;  ///< solution voxel size (300 DPI)
  double exterior_band_mm = 0.3;   ///< exact distances this far outside (clear coat + margin)
  double interior_band_mm = 0.3;   ///< ... and this deep inside
  /// Inside-outside analysis of a mesh that is not one closed shell (null or not `needed`: the
  /// mesh is watertight and OpenVDB's own sign is used). With it, the solid is where the
  /// winding number is at least 1/2, united with the sheets thickened to `sheet_mm`, and the
  /// level set is rebuilt from that solid's surface.
  const MeshRepair* repair = nullptr;
};

/// Builds the level set and the surface samples (position, normal, target colour) of a scene
/// placed in the printer frame. `welded` gives the topology the level set is built from.
/// Throws CancelledError when the interrupter asks to stop.
SolutionGrid voxelize(const Scene& scene, const WeldedMesh& welded, const VoxelizeOptions& options,
                      Interrupter& interrupter = null_interrupter());

/// Closest point to `p` on triangle (a, b, c); returns its barycentric coordinates.
glm::dvec3 closest_point_barycentric(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                     const glm::dvec3& c);

}  // namespace unscatter
