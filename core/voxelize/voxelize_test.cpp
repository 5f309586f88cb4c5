#include "core/voxelize/voxelize.h"

#include <gtest/gtest.h>

#include "core/correspond/nearest_sample.h"
#include "core/scene/mesh_topology.h"
#include "tests/test_meshes.h"

namespace unscatter {
namespace {

// A sphere of radius 3 mm tessellated finely enough (chord error ~0.001 mm) that the analytic
// distance |p - c| - r is the truth for the level set.
class SphereVoxelization : public ::testing::Test {
 protected:
  static constexpr double kRadius = 3.0;
  static constexpr double kVoxel = 25.4 / 300.0;
  void SetUp() override {
    scene = testing::make_icosphere(kRadius, centre, 6);
    welded = weld_mesh(scene);
    VoxelizeOptions options;
    options.voxel_mm = kVoxel;
    options.exterior_band_mm = 0.3;
    options.interior_band_mm = 0.5;
    grid = voxelize(scene, welded, options);
  }
  glm::dvec3 voxel_centre(const openvdb::Coord& c) const {
    return glm::dvec3(c.x(), c.y(), c.z()) * kVoxel;
  }
  double analytic(const openvdb::Coord& c) const {
    return glm::length(voxel_centre(c) - centre) - kRadius;
  }
  glm::dvec3 centre{4.0, 4.1, 3.9};
  Scene scene;
  WeldedMesh welded;
  SolutionGrid grid;
};

TEST_F(SphereVoxelization, MeshIsClosed) {
  EXPECT_EQ(welded.open_edges, 0u);
  EXPECT_GT(welded.signed_volume, 0.0);
}

TEST_F(SphereVoxelization, DistancesAndClassesMatchTheAnalyticSphere) {
  // Every voxel of the band, and a box around the sphere beyond it: the level set's distance
  // must be within half a voxel of the analytic one, and the class must be the analytic class
  // wherever the analytic distance is not within half a voxel of a class border.
  size_t checked = 0, surface = 0;
  const int lo = -2, hi = int((2 * kRadius + 8.5) / kVoxel);
  for (int z = lo; z < hi; ++z)
    for (int y = lo; y < hi; ++y)
      for (int x = lo; x < hi; ++x) {
        const openvdb::Coord c(x, y, z);
        const double truth = analytic(c);
        const double d = grid.sdf->tree().getValue(c);
        // OpenVDB's distances are exact near the surface and drift by up to a voxel deeper
        // inside the band (measured: < 0.0005 mm within 0.15 mm, < 0.06 mm at 0.3 mm).
        if (std::abs(truth) < 0.15)
          ASSERT_NEAR(d, truth, 0.5 * kVoxel) << "voxel " << c;
        else if (std::abs(truth) < 0.3)
          ASSERT_NEAR(d, truth, kVoxel) << "voxel " << c;
        else
          ASSERT_EQ(d > 0, truth > 0) << "sign at voxel " << c;
        const VoxelClass expected = classify_distance(truth, kVoxel);
        const double border = std::abs(std::abs(truth) - 0.5 * kVoxel);
        if (border > 0.5 * kVoxel) {
          ASSERT_EQ(grid.classify(c), expected) << "voxel " << c << " analytic " << truth;
          ++checked;
        }
        if (expected == VoxelClass::Surface) ++surface;
      }
  EXPECT_GT(checked, 100000u);
  EXPECT_GT(surface, 1000u);
}

TEST_F(SphereVoxelization, SurfaceSamplesLieOnTheSphereWithOutwardNormals) {
  ASSERT_FALSE(grid.samples.empty());
  // About the sphere's area over the voxel face area, times a factor for the band's slant.
  const double expected = 4.0 * M_PI * kRadius * kRadius / (kVoxel * kVoxel);
  EXPECT_GT(double(grid.samples.size()), 0.8 * expected);
  EXPECT_LT(double(grid.samples.size()), 2.5 * expected);
  for (const SurfaceSample& s : grid.samples) {
    const glm::dvec3 p(s.position);
    ASSERT_NEAR(glm::length(p - centre), kRadius, 0.002);
    ASSERT_GT(glm::dot(glm::dvec3(s.normal), glm::normalize(p - centre)), 0.999);
    ASSERT_LE(glm::length(p - voxel_centre(s.voxel)), 0.5 * kVoxel * std::sqrt(3.0) + 1e-6);
  }
}

TEST_F(SphereVoxelization, NearestSamplesAreNearest) {
  const openvdb::Int32Grid::Ptr nearest = compute_nearest_samples(grid, 0.3, 0.15);
  // Brute force on every 7th slice: the wavefront's sample is the nearest one within a quarter
  // voxel (propagation from neighbours is not exact Voronoi, but close).
  size_t checked = 0;
  for (auto it = nearest->tree().cbeginValueOn(); it; ++it) {
    if (*it < 0 || (it.getCoord().z() % 7) != 0) continue;
    const glm::dvec3 p = voxel_centre(it.getCoord());
    double best = 1e30;
    for (const auto& s : grid.samples)
      best = std::min(best, glm::length(glm::dvec3(s.position) - p));
    const double got = glm::length(glm::dvec3(grid.samples[size_t(*it)].position) - p);
    ASSERT_LE(got, best + 0.25 * kVoxel) << it.getCoord();
    if (++checked > 3000) break;
  }
  EXPECT_GT(checked, 500u);
}

// ---- Meshes that are not one closed shell, through the winding-number repair ----

SolutionGrid voxelize_repaired(Scene& scene, double sheet_mm, MeshRepair& repair) {
  WeldedMesh welded = weld_mesh(scene);
  orient_outward(scene, welded);
  repair = analyse_inside_outside(welded, sheet_mm);
  VoxelizeOptions options;
  options.voxel_mm = 25.4 / 300.0;
  options.exterior_band_mm = 0.3;
  options.interior_band_mm = 0.5;
  options.repair = &repair;
  return voxelize(scene, welded, options);
}

// A sphere with a cap cut away voxelizes like the closed sphere: the same signs everywhere off
// the cap, the cap closed (its surface samples take the rim's colour), and about as many
// surface samples.
TEST_F(SphereVoxelization, SphereWithHoleIsClosedByTheWindingNumber) {
  Scene open = scene;
  std::vector<glm::uvec3> kept;
  for (const auto& t : open.triangles)
    if (std::max({open.positions[t.x].z, open.positions[t.y].z, open.positions[t.z].z}) <
        centre.z + 0.95 * kRadius)
      kept.push_back(t);
  open.triangles = kept;
  open.triangle_material.clear();
  MeshRepair repair;
  const SolutionGrid repaired = voxelize_repaired(open, 1.0, repair);
  ASSERT_TRUE(repaired.repaired);
  EXPECT_EQ(repair.hole_loops, 1u);
  EXPECT_NEAR(double(repaired.samples.size()), double(grid.samples.size()),
              0.02 * double(grid.samples.size()));
  // Deep inside (beyond the band) and at the closed cap the sign is the sphere's.
  const openvdb::Coord middle(int(std::lround(centre.x / kVoxel)),
                              int(std::lround(centre.y / kVoxel)),
                              int(std::lround(centre.z / kVoxel)));
  EXPECT_LT(repaired.sdf->tree().getValue(middle), 0.0f);
  const openvdb::Coord under_cap = middle.offsetBy(0, 0, int((kRadius - 0.3) / kVoxel));
  EXPECT_EQ(repaired.classify(under_cap), VoxelClass::Interior);
  const openvdb::Coord over_cap = middle.offsetBy(0, 0, int((kRadius + 0.2) / kVoxel));
  EXPECT_EQ(repaired.classify(over_cap), VoxelClass::Exterior);
  // Off the cap the repaired distance holds what the closed sphere's does (the test above):
  // within half a voxel of the analytic distance in the outer 0.15 mm, the sign beyond.
  size_t compared = 0;
  for (auto it = grid.sdf->tree().cbeginValueOn(); it; ++it) {
    const glm::dvec3 p = voxel_centre(it.getCoord());
    if (p.z > centre.z + 0.8 * kRadius) continue;
    const double truth = analytic(it.getCoord());
    const float d = repaired.sdf->tree().getValue(it.getCoord());
    if (std::abs(truth) < 0.15)
      ASSERT_NEAR(d, truth, 0.5 * kVoxel) << it.getCoord();
    else
      ASSERT_EQ(d > 0, truth > 0) << it.getCoord();
    ++compared;
  }
  EXPECT_GT(compared, 10000u);
}

// A flat sheet becomes a slab of the sheet thickness centred on it, with surface samples on
// both faces whose normals point away from the sheet.
TEST(SheetVoxelization, FlatSheetBecomesASlab) {
  Scene sheet;
  sheet.positions = {{1, 1, 2}, {6, 1, 2}, {6, 6, 2}, {1, 6, 2}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  MeshRepair repair;
  const SolutionGrid grid = voxelize_repaired(sheet, 0.8, repair);
  EXPECT_EQ(repair.sheet_triangles, 2u);
  const double h = grid.voxel_mm;
  const int x = int(3.5 / h), y = int(3.5 / h);
  for (int k = int(1.0 / h); k < int(3.0 / h); ++k) {
    const double z = k * h, distance_to_faces = std::abs(z - 2.0) - 0.4;
    if (std::abs(distance_to_faces) < 0.6 * h) continue;
    EXPECT_EQ(grid.sdf->tree().getValue(openvdb::Coord(x, y, k)) < 0.0f, distance_to_faces < 0.0)
        << "z " << z;
    if (std::abs(distance_to_faces) < 0.25) {
      EXPECT_NEAR(grid.sdf->tree().getValue(openvdb::Coord(x, y, k)), distance_to_faces, 0.1 * h);
    }
  }
  size_t up = 0, down = 0;
  for (const SurfaceSample& s : grid.samples) {
    if (s.position.x < 2.0f || s.position.x > 5.0f || s.position.y < 2.0f || s.position.y > 5.0f)
      continue;
    ASSERT_NEAR(std::abs(s.position.z - 2.0f), 0.4f, 0.02f);
    ASSERT_GT(std::abs(s.normal.z), 0.99f);
    ASSERT_GT(s.normal.z * (s.position.z - 2.0f), 0.0f);
    (s.normal.z > 0 ? up : down) += 1;
  }
  EXPECT_GT(up, 1000u);
  EXPECT_NEAR(double(up), double(down), 0.02 * double(up));
}

}  // namespace
}  // namespace unscatter
