#include "core/scene/winding_number.h"

#include <gtest/gtest.h>

#include <numbers>

#include "tests/test_meshes.h"

namespace unscatter {
namespace {

const glm::dvec3 kCentre{1.0, -2.0, 0.5};

// The octant triangle subtends an eighth of the sphere from the origin.
TEST(TriangleSolidAngle, OctantIsAnEighthOfTheSphere) {
  const double omega = triangle_solid_angle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  EXPECT_NEAR(omega, 4.0 * std::numbers::pi / 8.0, 1e-12);
  EXPECT_NEAR(triangle_solid_angle({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}), -omega, 1e-12);
  // From its own plane, outside it, a triangle subtends nothing.
  EXPECT_NEAR(triangle_solid_angle({1, 1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 0.0, 1e-12);
}

// A closed surface: 1 inside, 0 outside, exactly (the solid angles sum to 4 pi or 0), and the
// tree within its dipole error at beta = 2: measured up to 0.032 of a turn here and 0.058 next to
// an 82k-triangle sphere, where the value is near 0 or 1; inside/outside is decided at 1/2 and
// the triangles' roles at 1/4 and 3/4.
TEST(WindingNumber, ClosedSphereIsOneInsideZeroOutside) {
  const Scene sphere = testing::make_icosphere(2.0, kCentre, 4);
  const WindingNumber w(sphere.positions, sphere.triangles);
  for (const glm::dvec3& d : testing::sphere_directions(64)) {
    for (double r : {0.0, 0.5, 1.5, 1.95}) {
      EXPECT_NEAR(w.exact(kCentre + r * d), 1.0, 1e-9);
      EXPECT_NEAR(w(kCentre + r * d), 1.0, 0.05) << "r " << r;
    }
    for (double r : {2.05, 3.0, 10.0, 100.0}) {
      EXPECT_NEAR(w.exact(kCentre + r * d), 0.0, 1e-9);
      EXPECT_NEAR(w(kCentre + r * d), 0.0, 0.05) << "r " << r;
    }
  }
}

// Reversed winding counts the other way: -1 inside.
TEST(WindingNumber, InsideOutSphereIsMinusOne) {
  Scene sphere = testing::make_icosphere(2.0, kCentre, 3);
  for (auto& t : sphere.triangles) std::swap(t.y, t.z);
  const WindingNumber w(sphere.positions, sphere.triangles);
  EXPECT_NEAR(w(kCentre), -1.0, 0.05);
}

// A sphere with its top cap (z above 0.9 r) removed: at the centre the missing cap's solid
// angle, 2 pi (1 - cos theta) with cos theta = 0.9... read off the remaining triangles exactly,
// is missing from the full turn; the tree agrees with the exact sum everywhere.
TEST(WindingNumber, OpenSphereDegradesSmoothlyAndTreeMatchesExactSum) {
  Scene sphere = testing::make_icosphere(2.0, kCentre, 4);
  std::vector<glm::uvec3> kept;
  for (const auto& t : sphere.triangles) {
    const double top =
        std::max({sphere.positions[t.x].z, sphere.positions[t.y].z, sphere.positions[t.z].z}) -
        kCentre.z;
    if (top < 0.9 * 2.0) kept.push_back(t);
  }
  ASSERT_LT(kept.size(), sphere.triangles.size());
  sphere.triangles = kept;
  const WindingNumber w(sphere.positions, sphere.triangles);
  const double at_centre = w.exact(kCentre);
  EXPECT_GT(at_centre, 0.9);
  EXPECT_LT(at_centre, 1.0 - 1e-3);
  // Just below the hole, well inside by the winding number; just above it, outside.
  EXPECT_GT(w(kCentre + glm::dvec3(0, 0, 1.6)), 0.5);
  EXPECT_LT(w(kCentre + glm::dvec3(0, 0, 2.2)), 0.5);
  for (const glm::dvec3& d : testing::sphere_directions(200))
    for (double r : {0.3, 1.0, 1.8, 2.3, 4.0})
      EXPECT_NEAR(w(kCentre + r * d), w.exact(kCentre + r * d), 0.05) << "r " << r;
}

// A flat sheet: w jumps by one across it and is about -1/2 and +1/2 on its two sides near the
// middle, so neither side is inside.
TEST(WindingNumber, FlatSheetIsHalfOnEitherSide) {
  const std::vector<glm::vec3> points = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const std::vector<glm::uvec3> triangles = {{0, 1, 2}, {0, 2, 3}};
  const WindingNumber w(points, triangles);
  EXPECT_NEAR(w.exact({0, 0, 1e-4}), -0.5, 1e-3);
  EXPECT_NEAR(w.exact({0, 0, -1e-4}), 0.5, 1e-3);
  EXPECT_NEAR(w.across({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}), 0.0, 1e-3);
}

}  // namespace
}  // namespace unscatter
