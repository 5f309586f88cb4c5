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
  size_t open_edges = 0;         ///< edges used by exactly one triangle
  size_t nonmanifold_edges = 0;  ///< edges used by more than two triangles
  size_t degenerate = 0;         ///< triangles with two equal corners after welding
  double signed_volume = 0.0;    ///< positive when triangles wind counter-clockwise outside
};

/// Welds vertices closer than `tolerance` (in the scene's units; 0 picks 1e-6 of the
/// bounding-box diagonal) and counts open and non-manifold edges.
WeldedMesh weld_mesh(const Scene& scene, double tolerance = 0.0);

/// Makes triangles wind counter-clockwise seen from outside (flips all of them when the
/// enclosed volume is negative) and vertex normals point the same way as the faces.
/// Returns true when something was flipped.
bool orient_outward(Scene& scene, WeldedMesh& welded);

}  // namespace unscatter
