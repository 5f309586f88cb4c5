#pragma once
// The solution grid (DESIGN section 4, §5.1): an isotropic voxel grid at the coarsest printer
// pitch holding the signed distance to the mesh and the surface samples. What later stages
// compute on it (correspondences, the solution colour) lives in their own outputs.
#include <openvdb/openvdb.h>

#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <vector>

namespace unscatter {

/// Where a voxel lies relative to the surface.
enum class VoxelClass : uint8_t { Exterior, Surface, Interior };

/// One surface sample: a surface voxel's closest point on the mesh.
struct SurfaceSample {
  glm::vec3 position{0.0f};            ///< closest point on the mesh [mm, printer frame]
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  ///< interpolated outward unit normal there
  glm::vec3 target{1.0f};              ///< target colour, linear RGB
  openvdb::Coord voxel;                ///< the surface voxel it belongs to
  uint32_t triangle = 0;               ///< closest triangle of the scene
};

/// Whether two samples lie on the same face of the surface: their normals less than 60 degrees
/// apart. Where the residual filter mixes samples and where a planar column ends.
inline bool same_face(const SurfaceSample& a, const SurfaceSample& b) {
  return glm::dot(a.normal, b.normal) >= 0.5f;
}

/// The voxelized object. Voxel (i, j, k) has its centre at (i, j, k) * voxel_mm.
struct SolutionGrid {
  double voxel_mm = 0.0;
  double exterior_band_mm = 0.0;  ///< distances are exact up to this far outside
  double interior_band_mm = 0.0;  ///< ... and this deep inside; beyond, only the sign is known
  openvdb::FloatGrid::Ptr sdf;    ///< signed distance [mm], negative inside
  /// The level set was rebuilt from the winding number (holes closed, sheets thickened): its
  /// distances are to the repaired surface, which closes gaps no triangle covers.
  bool repaired = false;
  std::vector<SurfaceSample> samples;  ///< sorted by voxel (z, then y, then x); original targets

  /// Class of a voxel from its signed distance: surface within half a voxel of the mesh.
  VoxelClass classify(const openvdb::Coord& voxel) const;
  /// Index-space bounding box of the active band.
  openvdb::CoordBBox band_bounds() const;
  /// The original (texture) target of every sample, in sample order.
  std::vector<glm::vec3> targets() const;
  /// Each sample's index at its surface voxel, -1 (the background) elsewhere: how samples are
  /// found near a point.
  openvdb::Int32Grid::Ptr sample_index() const;
};

/// Class of a signed distance for voxel size h: |d| <= h/2 is surface.
inline VoxelClass classify_distance(double sdf_mm, double voxel_mm) {
  if (sdf_mm > 0.5 * voxel_mm) return VoxelClass::Exterior;
  if (sdf_mm < -0.5 * voxel_mm) return VoxelClass::Interior;
  return VoxelClass::Surface;
}

}  // namespace unscatter
