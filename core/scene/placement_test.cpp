#include "core/scene/placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/common/error.h"

#include "core/scene/mesh_topology.h"
#include "tests/test_meshes.h"

namespace unscatter {
namespace {

TEST(Placement, UpAxesAreRotationsAsTheDesignSays) {
  const glm::dvec3 v(1, 2, 3);
  EXPECT_EQ(model_to_printer_axes(v, UpAxis::Y), glm::dvec3(1, -3, 2));
  EXPECT_EQ(model_to_printer_axes(v, UpAxis::Z), glm::dvec3(1, 2, 3));
  EXPECT_EQ(model_to_printer_axes(v, UpAxis::X), glm::dvec3(2, 3, 1));
  // Right-handed: x cross y stays z in every mapping, so textures are never mirrored.
  for (UpAxis up : {UpAxis::X, UpAxis::Y, UpAxis::Z}) {
    const glm::dvec3 x = model_to_printer_axes({1, 0, 0}, up),
                     y = model_to_printer_axes({0, 1, 0}, up);
    EXPECT_EQ(glm::cross(x, y), model_to_printer_axes({0, 0, 1}, up));
  }
}

TEST(Placement, UnitsScaleSizeAndOrigin) {
  Scene scene = testing::make_icosphere(1.0, {5, 5, 5}, 2);
  scene.native_unit_mm = 1000.0;  // as glTF: metres
  PlacementOptions options;
  options.scale = {1.0, 2.0, 1.0};
  const glm::dvec3 size = place_in_printer_frame(scene, options, 0.12);
  // 2 m x 4 m x 2 m in model axes; up y: printer (x, -z, y) -> 2000 x 2000 x 4000 mm.
  EXPECT_NEAR(size.x, 2000.0, 1e-3);
  EXPECT_NEAR(size.y, 2000.0, 1e-3);
  EXPECT_NEAR(size.z, 4000.0, 1e-3);
  const Bounds b = scene_bounds(scene);
  EXPECT_NEAR(b.min.x, 0.12, 1e-3);
  EXPECT_NEAR(b.min.z, 0.12, 1e-3);

  Scene fitted = testing::make_icosphere(1.0, {0, 0, 0}, 2);
  options = {};
  options.size_mm = 30.0;
  const glm::dvec3 fitted_size = place_in_printer_frame(fitted, options, 0.0);
  EXPECT_NEAR(std::max({fitted_size.x, fitted_size.y, fitted_size.z}), 30.0, 1e-4);
}

TEST(Placement, RotationTurnsAboutPrinterZAfterTheFit) {
  // A 10 x 20 x 30 mm box (up z) turned a quarter lies 20 x 10 x 30, exactly.
  Scene box = testing::make_box({10, 20, 30});
  PlacementOptions options;
  options.up = UpAxis::Z;
  options.size_mm = 30.0;
  options.rotation_deg = 90.0;
  const glm::dvec3 size = place_in_printer_frame(box, options, 0.0);
  EXPECT_DOUBLE_EQ(size.x, 20.0);
  EXPECT_DOUBLE_EQ(size.y, 10.0);
  EXPECT_DOUBLE_EQ(size.z, 30.0);
  // 45 degrees: the footprint's diagonal; the fit still measured the model upright.
  Scene turned = testing::make_box({10, 10, 30});
  options.rotation_deg = 45.0;
  const glm::dvec3 diagonal = place_in_printer_frame(turned, options, 0.0);
  EXPECT_NEAR(diagonal.x, 10.0 * std::sqrt(2.0), 1e-4);
  EXPECT_NEAR(diagonal.z, 30.0, 1e-4);
  options.rotation_deg = std::numeric_limits<double>::infinity();
  Scene bad = testing::make_box({1, 1, 1});
  EXPECT_THROW(place_in_printer_frame(bad, options, 0.0), InputError);
}

TEST(MeshTopology, OpenEdgesAreCountedAfterWelding) {
  Scene sphere = testing::make_icosphere(1.0, {0, 0, 0}, 1);
  // Duplicate each triangle's corners, as formats do at UV seams: welding must close it again.
  Scene split;
  for (const auto& t : sphere.triangles) {
    const unsigned base = unsigned(split.positions.size());
    for (int c = 0; c < 3; ++c) split.positions.push_back(sphere.positions[t[c]]);
    split.triangles.push_back({base, base + 1, base + 2});
  }
  EXPECT_EQ(weld_mesh(split).open_edges, 0u);
  split.triangles.pop_back();
  EXPECT_EQ(weld_mesh(split).open_edges, 3u);
}

TEST(MeshTopology, InwardWindingIsFlipped) {
  Scene sphere = testing::make_icosphere(1.0, {0, 0, 0}, 1);
  for (auto& t : sphere.triangles) std::swap(t.y, t.z);
  for (auto& n : sphere.normals) n = -n;
  WeldedMesh welded = weld_mesh(sphere);
  EXPECT_LT(welded.signed_volume, 0.0);
  EXPECT_TRUE(orient_outward(sphere, welded));
  EXPECT_GT(welded.signed_volume, 0.0);
  EXPECT_GT(glm::dot(sphere.normals[0], sphere.positions[0]), 0.0f);
}

}  // namespace
}  // namespace unscatter
