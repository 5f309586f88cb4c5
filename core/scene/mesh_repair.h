#pragma once
// Inside and outside for meshes that are not one closed shell (holes, gaps, overlapping or
// self-intersecting pieces, open sheets), decided by the generalized winding number rather than
// by the mesh being watertight. What is found here is what the voxelizer repairs and what the
// job report lists.
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene/mesh_topology.h"
#include "core/scene/scene.h"

namespace unscatter {

/// How a triangle takes part in the solid, from the winding number w at its centroid (w is 1/2
/// on a surface between inside and outside, 3/2 on one inside another part, 0 on an open sheet).
enum class TriangleRole : uint8_t {
  Boundary,  ///< between outside and inside: the printed surface
  Internal,  ///< inside the solid on both sides (overlaps, self-intersections): not a surface
  Sheet      ///< outside on both sides (zero thickness): thickened to the sheet thickness
};

/// The inside-outside analysis of a placed, welded and oriented mesh.
struct MeshRepair {
  bool needed = false;             ///< the mesh is not one closed, manifold shell
  std::vector<TriangleRole> role;  ///< per triangle (empty when not needed)
  size_t hole_loops = 0;           ///< loops of open edges around holes the solid closes
  double widest_hole_mm = 0.0;     ///< half the largest extent of such a loop
  size_t internal_triangles = 0;   ///< left out of the surface (inside other parts)
  size_t sheet_triangles = 0;      ///< thickened into a solid sheet
  double sheet_mm = 0.0;           ///< thickness of sheets
  size_t pieces = 0;               ///< connected pieces of the mesh

  /// One line for the job's report and warnings: what was repaired ("" when nothing was, as
  /// for separate closed pieces, which the winding number unites as they are).
  std::string summary() const;
};

/// Classifies the triangles of `welded` (placed in millimetres, oriented by orient_outward) by
/// the winding number, and measures the open-edge loops that bound holes. `sheet_mm` is the
/// thickness open sheets print at; 0 leaves them out.
MeshRepair analyse_inside_outside(const WeldedMesh& welded, double sheet_mm);

}  // namespace unscatter
