#pragma once
// Welding coincident vertices, closedness and orientation: what the level set needs to be right.
#include <glm/vec3.hpp>
#include <vector>

#include "core/scene/scene.h"

namespace unscatter {

/// The scene's triangles over welded positions (coincident vertices merged), for topology
/// checks and the level set. Triangle i here is triangle i of the scene; degenerate triangles
/// (two corners welded together) are kept, so indices still match, but count in `degenerate`.
struct WeldedMesh {
  std::vector<glm::vec3> points;
  std::vector<glm::uvec3> triangles;
  size_t open_edges = 0;            ///< edges used by exactly one triangle
  size_t nonmanifold_edges = 0;     ///< edges used by more than two triangles
  size_t degenerate = 0;            ///< triangles with two equal corners after welding
  size_t components = 0;            ///< connected pieces (triangles sharing an edge)
  std::vector<uint32_t> component;  ///< per triangle: its piece, numbered in order of appearance
  double signed_volume = 0.0;       ///< positive when triangles wind counter-clockwise outside
};

/// Welds vertices closer than `tolerance` (in the scene's units; 0 picks 1e-6 of the
/// bounding-box diagonal) and counts open and non-manifold edges.
WeldedMesh weld_mesh(const Scene& scene, double tolerance = 0.0);

/// True for one closed, manifold piece: the level set can be built from it as it is.
bool is_single_closed_shell(const WeldedMesh& welded);

/// Makes triangles wind counter-clockwise seen from outside and vertex normals point the same
/// way as the faces. A single closed shell is flipped when its enclosed volume is negative;
/// otherwise each piece is flipped when the winding number of the whole mesh at its triangles
/// is negative on average (an inside-out shell, closed or with holes), so a piece nested in
/// another (a cavity) and an open sheet, whose winding is near zero, keep their winding.
/// Returns true when something was flipped.
bool orient_outward(Scene& scene, WeldedMesh& welded);

}  // namespace unscatter
