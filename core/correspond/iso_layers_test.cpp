// Iso-layers (§5.2) against analytic distances: in a sphere and a box every voxel's depth is
// known in closed form, so the layer index must be exact (the level set's interior values drift
// by up to a voxel this deep, which is why the layers use the closest-triangle distance).
#include "core/correspond/iso_layers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "core/job/job.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

JobState prepared(Scene scene) {
  Diagnostics diagnostics;
  JobSettings settings;  // compensate: iso-layers down to 3 mm
  return prepare_job(std::move(scene), testing::shipped_profile("j750"), settings,
                     null_interrupter(), diagnostics);
}

// Checks every voxel of the layers against `depth_of` (analytic depth below the surface [mm]):
// depth within `tolerance`, layer = round(depth / h) except within `tolerance` of a rounding
// boundary; and the layers reach 3 mm.
template <typename DepthOf>
void expect_exact_layers(const JobState& job, DepthOf depth_of, double tolerance) {
  const Correspondences& k = job.correspondences;
  const double h = k.layer_mm;
  ASSERT_EQ(k.layers(), int(std::lround(3.0 / h)) + 1);
  size_t checked = 0, deep = 0, off = 0, wrong_layer = 0;
  double worst = 0.0;
  for (int z = 0; z < k.layers(); ++z)
    for (size_t i = k.layer_begin[size_t(z)]; i < k.layer_begin[size_t(z) + 1]; ++i) {
      const openvdb::Coord& c = k.voxel[i];
      const double analytic = depth_of(glm::dvec3(c.x(), c.y(), c.z()) * h);
      if (analytic <= 0.0) {  // outside: layer 0
        EXPECT_EQ(z, 0);
        continue;
      }
      const double error = std::abs(k.depth_mm[i] - analytic);
      worst = std::max(worst, error);
      if (error > tolerance) ++off;
      const double layer = analytic / h;
      if (std::abs(layer - std::floor(layer) - 0.5) > tolerance / h) {
        if (z != int(std::lround(layer))) ++wrong_layer;
        ++checked;
      }
      if (analytic > 2.5) ++deep;
    }
  std::printf(
      "%zu voxels checked, depth error up to %.4f mm, %zu beyond %.4f mm, %zu in another "
      "layer\n",
      checked, worst, off, tolerance, wrong_layer);
  EXPECT_EQ(off, 0u);
  EXPECT_EQ(wrong_layer, 0u);
  EXPECT_GT(checked, 10000u);
  EXPECT_GT(deep, 100u) << "the layers do not reach 3 mm";
}

TEST(IsoLayers, SphereDepthIsTheAnalyticDistance) {
  const double r = 4.0;
  const JobState job = prepared(testing::make_icosphere(r, glm::dvec3(0.0), 6));
  const glm::dvec3 centre(r + job.coat_mm);
  // The icosphere's facets lie inside the sphere by about 0.0003 mm at 6 subdivisions; float
  // positions add 1e-6. Measured: 0.0013 mm at worst; 0.003 mm is asked (4 % of a voxel). The
  // level set the layers used to come from drifts by up to a voxel this deep.
  expect_exact_layers(
      job, [&](const glm::dvec3& p) { return r - glm::length(p - centre); }, 0.003);
}

TEST(IsoLayers, BoxDepthIsTheDistanceToTheNearestFace) {
  Scene box;
  box.source_path = "box";
  const double side = 7.0;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x)
        box.positions.emplace_back(float(x * side), float(y * side), float(z * side));
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  JobSettings settings;
  settings.placement.up = UpAxis::Z;
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(box), testing::shipped_profile("j750"), settings,
                                   null_interrupter(), diagnostics);
  const double lo = job.coat_mm, hi = job.coat_mm + side;
  expect_exact_layers(
      job,
      [&](const glm::dvec3& p) {
        return std::min({p.x - lo, hi - p.x, p.y - lo, hi - p.y, p.z - lo, hi - p.z});
      },
      1e-4);
}

}  // namespace
}  // namespace unscatter
