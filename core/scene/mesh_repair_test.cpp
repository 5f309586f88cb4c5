#include "core/scene/mesh_repair.h"

#include <gtest/gtest.h>

#include "tests/test_meshes.h"

namespace unscatter {
namespace {

const glm::dvec3 kCentre{5.0, 5.0, 5.0};

Scene without_top_cap(Scene sphere, double above) {
  std::vector<glm::uvec3> kept;
  for (const auto& t : sphere.triangles)
    if (std::max({sphere.positions[t.x].z, sphere.positions[t.y].z, sphere.positions[t.z].z}) <
        above)
      kept.push_back(t);
  sphere.triangles = kept;
  return sphere;
}

Scene quad(bool facing_up) {
  Scene s;
  s.positions = {{0, 0, 1}, {10, 0, 1}, {10, 10, 1}, {0, 10, 1}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  if (!facing_up)
    for (auto& t : s.triangles) std::swap(t.y, t.z);
  return s;
}

TEST(MeshRepair, ClosedShellNeedsNothing) {
  Scene sphere = testing::make_icosphere(3.0, kCentre, 3);
  WeldedMesh welded = weld_mesh(sphere);
  EXPECT_FALSE(orient_outward(sphere, welded));
  const MeshRepair repair = analyse_inside_outside(welded, 1.0);
  EXPECT_FALSE(repair.needed);
  EXPECT_EQ(repair.summary(), "");
}

// A hole is a loop of open edges around boundary triangles; its width is the loop's extent.
TEST(MeshRepair, HoleIsMeasuredAndNoTriangleChangesRole) {
  Scene sphere = without_top_cap(testing::make_icosphere(3.0, kCentre, 3), kCentre.z + 2.7);
  WeldedMesh welded = weld_mesh(sphere);
  ASSERT_GT(welded.open_edges, 0u);
  EXPECT_FALSE(orient_outward(sphere, welded));
  const MeshRepair repair = analyse_inside_outside(welded, 1.0);
  EXPECT_TRUE(repair.needed);
  EXPECT_EQ(repair.hole_loops, 1u);
  // The cap above z = 0.9 r has a rim of radius r sin(acos 0.9) = 1.31 mm; the loop runs along
  // triangle corners a little inside and outside that circle.
  EXPECT_NEAR(repair.widest_hole_mm, 3.0 * std::sqrt(1.0 - 0.81) * std::sqrt(2.0), 0.6);
  EXPECT_EQ(repair.internal_triangles, 0u);
  EXPECT_EQ(repair.sheet_triangles, 0u);
  EXPECT_NE(repair.summary().find("closed 1 hole"), std::string::npos) << repair.summary();
}

// An inside-out sphere with a hole is turned outward, by the winding number (its volume alone
// would not say, the mesh being open).
TEST(MeshRepair, InsideOutOpenShellIsFlipped) {
  Scene sphere = without_top_cap(testing::make_icosphere(3.0, kCentre, 3), kCentre.z + 2.7);
  for (auto& t : sphere.triangles) std::swap(t.y, t.z);
  WeldedMesh welded = weld_mesh(sphere);
  EXPECT_TRUE(orient_outward(sphere, welded));
  EXPECT_GT(welded.signed_volume, 0.0);
  EXPECT_EQ(analyse_inside_outside(welded, 1.0).sheet_triangles, 0u);
}

// Two overlapping spheres: each one's triangles inside the other are internal, the rest
// boundary; nothing is a sheet.
TEST(MeshRepair, OverlappingShellsHaveInternalTriangles) {
  Scene a = testing::make_icosphere(3.0, kCentre, 3);
  const Scene b = testing::make_icosphere(3.0, kCentre + glm::dvec3(3.0, 0, 0), 3);
  const uint32_t offset = uint32_t(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  for (const auto& t : b.triangles) a.triangles.push_back(t + glm::uvec3(offset));
  a.triangle_material.assign(a.triangles.size(), 0);
  WeldedMesh welded = weld_mesh(a);
  EXPECT_EQ(welded.components, 2u);
  EXPECT_FALSE(orient_outward(a, welded));
  const MeshRepair repair = analyse_inside_outside(welded, 1.0);
  EXPECT_TRUE(repair.needed);
  // The caps inside the other sphere (beyond the plane x = 1.5 mm from each centre) hold a
  // quarter of each sphere's area (a cap of height h has 2 pi r h: h = 1.5 of r = 3).
  const double fraction = double(repair.internal_triangles) / double(welded.triangles.size());
  EXPECT_NEAR(fraction, 0.25, 0.03);
  EXPECT_EQ(repair.sheet_triangles, 0u);
  EXPECT_EQ(repair.hole_loops, 0u);
}

// A consistently wound open sheet keeps its winding, facing up or down; all of it is sheet.
TEST(MeshRepair, OpenSheetIsNotFlippedAndIsASheet) {
  for (bool up : {true, false}) {
    Scene sheet = quad(up);
    WeldedMesh welded = weld_mesh(sheet);
    const glm::uvec3 before = sheet.triangles[0];
    EXPECT_FALSE(orient_outward(sheet, welded)) << (up ? "up" : "down");
    EXPECT_EQ(sheet.triangles[0], before);
    const MeshRepair repair = analyse_inside_outside(welded, 0.8);
    EXPECT_EQ(repair.sheet_triangles, 2u);
    EXPECT_EQ(repair.hole_loops, 0u);  // an outline, not a hole
    EXPECT_NE(repair.summary().find("0.80 mm"), std::string::npos) << repair.summary();
  }
}

}  // namespace
}  // namespace unscatter
