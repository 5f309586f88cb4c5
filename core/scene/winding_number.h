#pragma once
// The generalized winding number of a triangle soup (Jacobson et al. 2013): the solid angle the
// triangles subtend at a point over 4 pi. 1 inside a closed, outward-wound surface, 0 outside,
// and a smooth in-between across holes and gaps, so "inside" (w >= 1/2) stays meaningful for
// meshes that are not closed. Evaluated fast as in Barill et al. 2018: a bounding-volume tree
// whose far clusters count as one dipole (their vector area at their area centroid), near
// triangles exactly.
#include <cstdint>
#include <glm/vec3.hpp>
#include <vector>

namespace unscatter {

/// Solid angle [sr] of triangle (a, b, c) seen from p, positive when p is behind it (on the side
/// its counter-clockwise normal points away from); Van Oosterom and Strackee 1983.
double triangle_solid_angle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                            const glm::dvec3& c);

/// Fast winding number of a fixed triangle set; thread-safe to evaluate.
class WindingNumber {
 public:
  /// Builds the tree over `triangles` (indices into `points`). A cluster is taken by its
  /// expansion when the query is farther than `beta` times its radius from its centre (Barill et
  /// al.'s beta; at 2 the error is up to 0.06 of a turn next to a finely tessellated surface, where
  /// the value is near 0 or 1, far from the 1/2 that decides).
  WindingNumber(const std::vector<glm::vec3>& points, const std::vector<glm::uvec3>& triangles,
                double beta = 2.0);

  /// Winding number at `p`: the solid angle of all triangles over 4 pi.
  double operator()(const glm::dvec3& p) const;

  /// The mean of the winding numbers just in front of and just behind the centroid of triangle
  /// (a, b, c): 1/2 on a surface between outside and inside, 0 on an open sheet, 3/2 inside
  /// another part. (At the centroid itself rounding decides the triangle's own half turn.)
  double across(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) const;

  /// The same, summed exactly over every triangle (the reference the tree approximates).
  double exact(const glm::dvec3& p) const;

 private:
  struct Node {
    glm::dvec3 centre{0.0};       ///< area-weighted centroid of the cluster
    glm::dvec3 vector_area{0.0};  ///< sum of the triangles' area-weighted normals
    double radius = 0.0;          ///< farthest corner of a triangle from `centre`
    uint32_t begin = 0, end = 0;  ///< range in `order_` (leaves)
    int32_t left = -1, right = -1;
  };
  int32_t build(uint32_t begin, uint32_t end);

  std::vector<glm::dvec3> a_, b_, c_;  ///< triangle corners, in tree order
  std::vector<uint32_t> order_;
  std::vector<Node> nodes_;
  double beta_;
};

}  // namespace unscatter
