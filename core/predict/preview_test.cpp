#include "core/predict/preview.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <cstring>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/job/job.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "formats/profile_json.h"
#include "tests/test_meshes.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

PrinterProfile j750() {
  return testing::shipped_profile("j750");
}

// The boundary answers rays from outside too, with the outward normal: a ray from far away
// towards a sphere's centre hits it at the near side, its normal facing the ray.
TEST(Preview, BoundaryIntersectsRaysFromOutside) {
  const PrinterProfile profile = j750();
  Scene sphere = testing::make_icosphere(1.5, {0, 0, 0}, 4);
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(sphere), profile, testing::direct_settings(),
                                   null_interrupter(), diagnostics);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  const glm::dvec3 centre = 0.5 * (boundary.bounds_min() + boundary.bounds_max());
  const glm::dvec3 eye = centre + glm::dvec3(0.0, -50.0, 0.0);
  const auto hit = boundary.intersect(eye, glm::dvec3(0.0, 1.0, 0.0));
  ASSERT_TRUE(hit.has_value());
  const double r = 1.5 + profile.clear_coat_mm;
  EXPECT_NEAR(hit->distance, 50.0 - r, 0.05);
  EXPECT_LT(hit->normal.y, -0.95);
}

class DuckPreview : public ::testing::Test {
 protected:
  static PreviewImage render(const JobState& job, const MaterialGrid& medium,
                             const Boundary& boundary, const PrinterProfile& profile, int width,
                             std::uint64_t paths, bool specular = true) {
    PreviewOptions options;
    options.specular = specular;
    options.width = width;
    options.paths = paths;
    return render_preview(scene_bounds(job.scene), medium, boundary, profile, options);
  }
};

// The mean colour [linear RGB] of the pixels whose primary rays all hit the print.
glm::dvec3 object_mean(const PreviewImage& image, size_t* pixels = nullptr) {
  glm::dvec3 sum(0.0);
  size_t n = 0;
  for (size_t i = 0; i < image.linear.size(); ++i)
    if (image.coverage[i] == 1.0) {
      sum += image.linear[i];
      ++n;
    }
  if (pixels) *pixels = n;
  return n ? sum / double(n) : sum;
}

// The Duck at 20 mm, 96 px, 4 paths: the print stands out from the background, and its pixels
// have the texture's colours. Two references, both compared in sRGB per channel:
//  - without highlights, the colour the direct mode prints, averaged over the surface by area:
//    within 0.2 (the printed yellow cannot reach the texture's zero blue: the CMYKW gamut, and
//    light from the white core through the 0.1 mm shell of an uncompensated print, the wash-out
//    compensation exists for; 0.156 in blue with the Monte Carlo calibrated white, 0.14 before);
//  - with highlights (the white environment mirrored with the Fresnel reflectance, which
//    brightens every channel), the mean of the texture's texels: within 0.25, a quarter of full
//    scale. (Within 25 % of each channel's value fails on blue: the texel mean's blue, 0.27, is
//    the texture's unused area; the duck's surface has 0.01.)
// Means are taken in linear RGB, then encoded: the mean of encoded noisy pixels would be biased
// low (sRGB is concave).
TEST_F(DuckPreview, LooksLikeItsTexture) {
  UNSCATTER_SHARED_DATA(data);
  const PrinterProfile profile = j750();
  Diagnostics diagnostics;
  Scene duck = load_mesh(data / "meshes/duck/Duck.glb", diagnostics);
  ASSERT_FALSE(duck.textures.empty());
  glm::dvec3 texture_mean(0.0);
  for (const glm::vec3& t : duck.textures[0].texels) texture_mean += glm::dvec3(t);
  texture_mean /= double(duck.textures[0].texels.size());
  const glm::dvec3 texture_srgb = linear_to_srgb(texture_mean);

  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = 20.0;
  const JobState job =
      prepare_job(std::move(duck), profile, settings, null_interrupter(), diagnostics);
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  const PreviewImage image = render(job, medium, boundary, profile, 96, 4);
  ASSERT_EQ(image.width, 96);
  ASSERT_EQ(image.height, 96);
  ASSERT_EQ(image.linear.size(), size_t(96 * 96));

  glm::dvec3 lo(1e9), hi(-1e9);
  size_t background_pixels = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const auto srgb = image.srgb8(x, y);
      const glm::dvec3 c(srgb[0] / 255.0, srgb[1] / 255.0, srgb[2] / 255.0);
      lo = glm::min(lo, c);
      hi = glm::max(hi, c);
      if (image.coverage[size_t(y * image.width + x)] == 0.0) ++background_pixels;
    }
  EXPECT_GT(hi.x - lo.x, 0.2) << "the image is (nearly) uniform";
  size_t object_pixels = 0;
  const glm::dvec3 shiny = object_mean(image, &object_pixels);
  // The camera fits the print's bounding sphere: it covers a good part of the image but not all.
  EXPECT_GT(object_pixels, size_t(96 * 96 / 10));
  EXPECT_GT(background_pixels, size_t(96 * 96 / 4));

  // The colour the direct mode prints, averaged over the surface (by area, at triangle centres).
  glm::dvec3 surface_sum(0.0);
  double area_sum = 0.0;
  for (size_t t = 0; t < job.scene.triangles.size(); ++t) {
    const glm::uvec3& tri = job.scene.triangles[t];
    const glm::dvec3 a(job.scene.positions[tri.x]), b(job.scene.positions[tri.y]),
        c(job.scene.positions[tri.z]);
    const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
    surface_sum += area * glm::dvec3(surface_color(job.scene, t, glm::vec3(1.0f / 3.0f)));
    area_sum += area;
  }
  const glm::dvec3 surface_srgb = linear_to_srgb(surface_sum / area_sum);
  std::printf("surface mean sRGB %.3f %.3f %.3f\n", surface_srgb.x, surface_srgb.y, surface_srgb.z);

  const PreviewImage matte_image = render(job, medium, boundary, profile, 96, 4, false);
  EXPECT_EQ(matte_image.coverage, image.coverage);
  const glm::dvec3 matte = object_mean(matte_image);
  const glm::dvec3 matte_srgb = linear_to_srgb(glm::clamp(matte, 0.0, 1.0));
  const glm::dvec3 shiny_srgb = linear_to_srgb(glm::clamp(shiny, 0.0, 1.0));
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(matte_srgb[c], surface_srgb[c], 0.2)
        << "channel " << c << ": preview without highlights " << matte_srgb[c] << ", surface "
        << surface_srgb[c];
    EXPECT_NEAR(shiny_srgb[c], texture_srgb[c], 0.25)
        << "channel " << c << ": preview " << shiny_srgb[c] << ", texels " << texture_srgb[c];
    EXPECT_GT(shiny[c], matte[c] + 0.01) << "channel " << c;
  }
  std::printf(
      "object pixels %zu; mean sRGB %.3f %.3f %.3f, without highlights %.3f %.3f %.3f; "
      "texture mean sRGB %.3f %.3f %.3f\n",
      object_pixels, shiny_srgb.x, shiny_srgb.y, shiny_srgb.z, matte_srgb.x, matte_srgb.y,
      matte_srgb.z, texture_srgb.x, texture_srgb.y, texture_srgb.z);
}

// Same bytes whatever the thread count.
TEST(Preview, SameBytesWithOneAndTwoThreads) {
  const PrinterProfile profile = j750();
  Scene sphere = testing::make_icosphere(1.5, {0, 0, 0}, 4);
  sphere.colors.assign(sphere.positions.size(), glm::vec3(0.8f, 0.3f, 0.2f));
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(sphere), profile, testing::direct_settings(),
                                   null_interrupter(), diagnostics);
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  PreviewOptions options;
  options.width = 24;
  options.paths = 2;
  options.seed = 5;
  PreviewImage one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = render_preview(scene_bounds(job.scene), medium, boundary, profile, options);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = render_preview(scene_bounds(job.scene), medium, boundary, profile, options);
  }
  ASSERT_EQ(one.linear.size(), two.linear.size());
  EXPECT_EQ(
      std::memcmp(one.linear.data(), two.linear.data(), one.linear.size() * sizeof(glm::dvec3)), 0);
  EXPECT_EQ(one.coverage, two.coverage);
}

class StopAtOnce : public Interrupter {
 public:
  bool wasInterrupted(int) override { return true; }
};

TEST(Preview, Cancels) {
  const PrinterProfile profile = j750();
  Scene sphere = testing::make_icosphere(1.5, {0, 0, 0}, 3);
  Diagnostics diagnostics;
  const JobState job = prepare_job(std::move(sphere), profile, testing::direct_settings(),
                                   null_interrupter(), diagnostics);
  const MaterialGrid medium = testing::job_material_grid(job, profile);
  const Boundary boundary = Boundary(job.grid, profile.clear_coat_mm);
  PreviewOptions options;
  options.width = 64;
  options.paths = 1;
  StopAtOnce stop;
  EXPECT_THROW(render_preview(scene_bounds(job.scene), medium, boundary, profile, options, stop),
               CancelledError);
}

// The command line: a model in, a square PNG of --width pixels out.
TEST(Preview, CommandWritesAPng) {
  testing::TempDir dir;
  std::string output;
  ASSERT_EQ(testing::run_unscatter("demo-model --out " + dir.path.string(), &output), 0) << output;
  const std::filesystem::path png = dir.path / "preview.png";
  ASSERT_EQ(testing::run_unscatter("preview " + (dir.path / "demo.obj").string() +
                                       " --up z --size-mm 5 --width 32 --paths 1 --quiet --out " +
                                       png.string(),
                                   &output),
            0)
      << output;
  const RgbImage image = read_png(png);
  EXPECT_EQ(image.width, 32);
  EXPECT_EQ(image.height, 32);
  EXPECT_NE(
      testing::run_unscatter(
          "preview " + (dir.path / "missing.obj").string() + " --out " + png.string(), &output),
      0);
}

}  // namespace
}  // namespace unscatter
