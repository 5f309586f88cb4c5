// Texture look-up and the per-triangle surface queries, against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/scene/scene.h"
#include "core/scene/texture.h"

namespace unscatter {
namespace {

constexpr float kTol = 1e-5f;

void expect_near(const glm::vec3& actual, const glm::vec3& expected, float tol = kTol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

// 2x2: red, green on the first (top) row; blue, white on the second.
Texture two_by_two(TextureWrap wrap) {
  Texture t;
  t.width = 2;
  t.height = 2;
  t.texels = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  t.wrap_s = t.wrap_t = wrap;
  return t;
}

// 3x1 whose red channel is the column index, to follow the wrap modes texel by texel.
Texture ramp(TextureWrap wrap) {
  Texture t;
  t.width = 3;
  t.height = 1;
  t.texels = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  t.wrap_s = t.wrap_t = wrap;
  return t;
}

float ramp_at_column(const Texture& t, double column) {
  // Texel i is centred at u = (i + 0.5) / width.
  return t.sample_bilinear(glm::vec2(float((column + 0.5) / 3.0), 0.5f)).x;
}

TEST(TextureSample, TexelCentresReturnTexels) {
  const Texture t = two_by_two(TextureWrap::Repeat);
  expect_near(t.sample_bilinear({0.25f, 0.25f}), {1, 0, 0});
  expect_near(t.sample_bilinear({0.75f, 0.25f}), {0, 1, 0});
  expect_near(t.sample_bilinear({0.25f, 0.75f}), {0, 0, 1});
  expect_near(t.sample_bilinear({0.75f, 0.75f}), {1, 1, 1});
}

TEST(TextureSample, RowMajorLayoutOfNonSquareTexture) {
  Texture t;
  t.width = 3;
  t.height = 2;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) t.texels.emplace_back(float(x), float(y), float(10 * y + x));
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      expect_near(t.sample_bilinear({(float(x) + 0.5f) / 3.0f, (float(y) + 0.5f) / 2.0f}),
                  {float(x), float(y), float(10 * y + x)});
}

TEST(TextureSample, MidpointsAverageNeighbours) {
  const Texture t = two_by_two(TextureWrap::ClampToEdge);
  // Between the two top texels, between the two left texels, and the centre of all four.
  expect_near(t.sample_bilinear({0.5f, 0.25f}), {0.5f, 0.5f, 0.0f});
  expect_near(t.sample_bilinear({0.25f, 0.5f}), {0.5f, 0.0f, 0.5f});
  expect_near(t.sample_bilinear({0.5f, 0.5f}), {0.5f, 0.5f, 0.5f});
  // A quarter of the way from the red texel to the green one: x = 0.375 * 2 - 0.5 = 0.25.
  expect_near(t.sample_bilinear({0.375f, 0.25f}), {0.75f, 0.25f, 0.0f});
}

TEST(TextureSample, RepeatWrapsAround) {
  const Texture t = two_by_two(TextureWrap::Repeat);
  // u = 0 is the outer edge of the first column: halfway between the last and first columns.
  expect_near(t.sample_bilinear({0.0f, 0.25f}), {0.5f, 0.5f, 0.0f});
  expect_near(t.sample_bilinear({1.25f, 0.25f}), {1, 0, 0});
  expect_near(t.sample_bilinear({-0.75f, 0.75f}), {0, 0, 1});
  expect_near(t.sample_bilinear({3.75f, -2.75f}), {0, 1, 0});
  const Texture r = ramp(TextureWrap::Repeat);
  EXPECT_NEAR(ramp_at_column(r, 3), 0.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, -1), 2.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 2.5), 1.0f, kTol);  // between column 2 and column 0
}

TEST(TextureSample, ClampToEdgeHoldsBorderTexels) {
  const Texture t = two_by_two(TextureWrap::ClampToEdge);
  expect_near(t.sample_bilinear({0.0f, 0.25f}), {1, 0, 0});
  expect_near(t.sample_bilinear({-5.0f, 0.25f}), {1, 0, 0});
  expect_near(t.sample_bilinear({1.0f, 0.25f}), {0, 1, 0});
  expect_near(t.sample_bilinear({3.0f, 9.0f}), {1, 1, 1});
  const Texture r = ramp(TextureWrap::ClampToEdge);
  EXPECT_NEAR(ramp_at_column(r, -3), 0.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 7), 2.0f, kTol);
}

TEST(TextureSample, MirroredRepeatReflects) {
  const Texture r = ramp(TextureWrap::MirroredRepeat);
  // Columns ... -2 -1 | 0 1 2 | 3 4 5 | 6 read ... 1 0 | 0 1 2 | 2 1 0 | 0.
  EXPECT_NEAR(ramp_at_column(r, -2), 1.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, -1), 0.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 3), 2.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 4), 1.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 5), 0.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 6), 0.0f, kTol);
  EXPECT_NEAR(ramp_at_column(r, 2.5), 2.0f, kTol);  // u = 1: both neighbours are column 2
  EXPECT_NEAR(ramp_at_column(r, 3.5), 1.5f, kTol);
  const Texture t = two_by_two(TextureWrap::MirroredRepeat);
  expect_near(t.sample_bilinear({0.25f, 1.25f}), {0, 0, 1});
}

TEST(TextureSample, WrapModesPerAxis) {
  Texture t = two_by_two(TextureWrap::Repeat);
  t.wrap_s = TextureWrap::ClampToEdge;
  t.wrap_t = TextureWrap::Repeat;
  expect_near(t.sample_bilinear({-1.0f, 1.25f}), {1, 0, 0});
}

TEST(TextureSample, HugeNonFiniteAndEmptyAreSafe) {
  for (TextureWrap wrap :
       {TextureWrap::Repeat, TextureWrap::ClampToEdge, TextureWrap::MirroredRepeat}) {
    const Texture t = two_by_two(wrap);
    for (float u : {1e30f, -1e30f, std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::quiet_NaN()}) {
      const glm::vec3 c = t.sample_bilinear({u, u});
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(c[k]));
        EXPECT_GE(c[k], 0.0f);
        EXPECT_LE(c[k], 1.0f);
      }
    }
  }
  expect_near(Texture{}.sample_bilinear({0.5f, 0.5f}), {1, 1, 1});
}

// ---- scene queries ---------------------------------------------------------------------

Scene one_triangle() {
  Scene s;
  s.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  s.triangles = {{0, 1, 2}};
  return s;
}

TEST(SceneSurface, ColorWithoutAnythingIsWhite) {
  const Scene s = one_triangle();
  expect_near(surface_color(s, 0, {1, 0, 0}), {1, 1, 1});
}

TEST(SceneSurface, ColorMultipliesFactorTextureAndVertexColour) {
  Scene s = one_triangle();
  s.textures.push_back(two_by_two(TextureWrap::ClampToEdge));
  s.materials.push_back({"m", {0.5f, 1.0f, 0.25f}, 0});
  s.triangle_material = {0};
  s.uvs = {{0.75f, 0.25f}, {0.75f, 0.25f}, {0.25f, 0.75f}};
  s.colors = {{1, 1, 1}, {0.5f, 0.5f, 0.5f}, {1, 1, 1}};
  // At vertex 1: factor * green texel * grey vertex colour.
  expect_near(surface_color(s, 0, {0, 1, 0}), {0.0f, 0.5f, 0.0f});
  // At vertex 2: factor * blue texel.
  expect_near(surface_color(s, 0, {0, 0, 1}), {0.0f, 0.0f, 0.25f});
  // Between vertices 0 and 1: uv stays on green, colour halfway to grey.
  expect_near(surface_color(s, 0, {0.5f, 0.5f, 0}), {0.0f, 0.75f, 0.0f});
}

TEST(SceneSurface, NoMaterialMeansWhite) {
  Scene s = one_triangle();
  s.materials.push_back({"m", {0.5f, 0.5f, 0.5f}, -1});
  s.triangle_material = {-1};
  expect_near(surface_color(s, 0, {1, 0, 0}), {1, 1, 1});
  s.triangle_material = {0};
  expect_near(surface_color(s, 0, {1, 0, 0}), {0.5f, 0.5f, 0.5f});
}

TEST(SceneSurface, NormalInterpolatesAndNormalizes) {
  Scene s = one_triangle();
  s.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const glm::vec3 n = surface_normal(s, 0, {0.5f, 0.5f, 0.0f});
  expect_near(n, {std::sqrt(0.5f), std::sqrt(0.5f), 0.0f});
}

TEST(SceneSurface, NormalFallsBackToGeometric) {
  Scene s = one_triangle();
  expect_near(surface_normal(s, 0, {0.2f, 0.3f, 0.5f}), {0, 0, 1});
  // Opposite vertex normals cancel at the midpoint; zero normals mean "none".
  s.normals = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 0}};
  expect_near(surface_normal(s, 0, {0.5f, 0.5f, 0.0f}), {0, 0, 1});
  // Clockwise seen from +z: the face normal points down.
  s.normals.clear();
  s.triangles = {{0, 2, 1}};
  expect_near(surface_normal(s, 0, {0.3f, 0.3f, 0.4f}), {0, 0, -1});
  // Tiny triangles (a model in metres) still get a unit normal.
  s.positions = {{0, 0, 0}, {0, 1e-6f, 0}, {1e-6f, 0, 0}};
  expect_near(surface_normal(s, 0, {0.3f, 0.3f, 0.4f}), {0, 0, 1});
}

TEST(SceneSurface, Bounds) {
  Scene s;
  const Bounds empty = scene_bounds(s);
  EXPECT_EQ(empty.size(), glm::dvec3(0.0));
  s.positions = {{1, -2, 3}, {-1, 5, 0}, {0, 0, 7}};
  const Bounds b = scene_bounds(s);
  EXPECT_EQ(b.min, glm::dvec3(-1, -2, 0));
  EXPECT_EQ(b.max, glm::dvec3(1, 5, 7));
  EXPECT_EQ(b.size(), glm::dvec3(2, 7, 7));
}

}  // namespace
}  // namespace unscatter
