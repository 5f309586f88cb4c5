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

}  // namespace
}  // namespace unscatter
