// Real-world meshes that are not one closed shell (#12 item 6): the Duck with holes and with an
// overlapping copy of its head prints like the intact Duck, without --allow-open; a textured
// plane prints as a solid sheet with its texture on both faces.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/job/job.h"
#include "formats/gltf_writer.h"
#include "formats/mesh_io.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

// Voxels of the colour materials (C, M, Y, K) in the direct-mode print of `scene` at 20 mm.
struct ColourCount {
  uint64_t colour = 0;
  MeshRepair repair;
};

ColourCount direct_colour_voxels(Scene scene, double size_mm = 20.0) {
  const PrinterProfile profile = testing::shipped_profile("j750");
  JobSettings settings = testing::direct_settings();
  settings.placement.size_mm = size_mm;
  Diagnostics diagnostics;
  const JobState job =
      prepare_job(std::move(scene), profile, settings, null_interrupter(), diagnostics);
  std::vector<bool> is_colour(profile.materials.size(), false);
  for (MaterialRole role :
       {MaterialRole::Cyan, MaterialRole::Magenta, MaterialRole::Yellow, MaterialRole::Black})
    is_colour[size_t(profile.material_index(role))] = true;
  std::atomic<uint64_t> colour{0};
  halftone_job(
      job, profile,
      [&](const MaterialSlice& slice) {
        uint64_t n = 0;
        for (uint8_t label : slice.labels)
          if (label < is_colour.size() && is_colour[label]) ++n;
        colour += n;
      },
      null_interrupter());
  return {colour.load(), job.repair};
}

Scene load_duck(const fs::path& data) {
  Diagnostics diagnostics;
  return load_mesh(data / "meshes/duck/Duck.glb", diagnostics);
}

// Acceptance: colour voxel counts within 2 % of the intact Duck's.
constexpr double kColourTolerance = 0.02;

TEST(RealWorldMesh, DuckWithFivePercentOfTrianglesRemovedPrintsLikeTheDuck) {
  UNSCATTER_SHARED_DATA(data);
  const Scene duck = load_duck(data);
  const ColourCount intact = direct_colour_voxels(duck);
  EXPECT_FALSE(intact.repair.needed);
  Scene holed = duck;
  holed.triangles.clear();
  holed.triangle_material.clear();
  for (size_t t = 0; t < duck.triangles.size(); ++t) {
    if (t % 20 == 7) continue;  // every 20th triangle: 5 %, scattered over the whole surface
    holed.triangles.push_back(duck.triangles[t]);
    holed.triangle_material.push_back(duck.triangle_material[t]);
  }
  const ColourCount repaired = direct_colour_voxels(holed);
  EXPECT_TRUE(repaired.repair.needed);
  EXPECT_GT(repaired.repair.hole_loops, 100u);
  std::printf("intact %llu colour voxels, with 5 %% of triangles removed %llu (%s)\n",
              (unsigned long long)intact.colour, (unsigned long long)repaired.colour,
              repaired.repair.summary().c_str());
  EXPECT_NEAR(double(repaired.colour), double(intact.colour),
              kColourTolerance * double(intact.colour));
}

TEST(RealWorldMesh, DuckWithOverlappingCopyOfItsHeadPrintsLikeTheDuck) {
  UNSCATTER_SHARED_DATA(data);
  const Scene duck = load_duck(data);
  const ColourCount intact = direct_colour_voxels(duck);
  // The head: triangles in the top quarter of the Duck (glTF: y up). Its copy, scaled by 0.9
  // about its centroid, overlaps the head from inside and is open where it was cut off.
  const Bounds bounds = scene_bounds(duck);
  const double head_from = bounds.max.y - 0.25 * bounds.size().y;
  Scene doubled = duck;
  std::vector<glm::uvec3> head;
  glm::dvec3 centroid(0.0);
  for (const glm::uvec3& t : duck.triangles) {
    if (std::min({duck.positions[t.x].y, duck.positions[t.y].y, duck.positions[t.z].y}) < head_from)
      continue;
    head.push_back(t);
    centroid += glm::dvec3(duck.positions[t.x]);
  }
  ASSERT_GT(head.size(), 200u);
  centroid /= double(head.size());
  for (const glm::uvec3& t : head) {
    const uint32_t first = uint32_t(doubled.positions.size());
    for (uint32_t v : {t.x, t.y, t.z}) {
      doubled.positions.push_back(
          glm::vec3(centroid + 0.9 * (glm::dvec3(duck.positions[v]) - centroid)));
      if (!duck.normals.empty()) doubled.normals.push_back(duck.normals[v]);
      if (!duck.uvs.empty()) doubled.uvs.push_back(duck.uvs[v]);
      if (!duck.colors.empty()) doubled.colors.push_back(duck.colors[v]);
    }
    doubled.triangles.push_back({first, first + 1, first + 2});
    doubled.triangle_material.push_back(0);
  }
  const ColourCount repaired = direct_colour_voxels(doubled);
  EXPECT_TRUE(repaired.repair.needed);
  EXPECT_GT(repaired.repair.internal_triangles, head.size() / 2);
  std::printf("intact %llu colour voxels, with a copy of its head %llu (%s)\n",
              (unsigned long long)intact.colour, (unsigned long long)repaired.colour,
              repaired.repair.summary().c_str());
  EXPECT_NEAR(double(repaired.colour), double(intact.colour),
              kColourTolerance * double(intact.colour));
}

// A 20 mm square textured plane, left half red, right half blue, facing up.
GlbMesh textured_plane() {
  GlbMesh plane;
  plane.name = "plane";
  plane.positions_mm = {{0, 0, 0}, {20, 0, 0}, {20, 0, -20}, {0, 0, -20}};  // glTF: y up
  plane.normals.assign(4, glm::vec3(0, 1, 0));
  plane.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  plane.indices = {0, 1, 2, 0, 2, 3};
  plane.texture.width = 16;
  plane.texture.height = 16;
  plane.texture.pixels.resize(16 * 16 * 3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      uint8_t* p = &plane.texture.pixels[size_t(y * 16 + x) * 3];
      p[0] = x < 8 ? 220 : 20;
      p[1] = 30;
      p[2] = x < 8 ? 20 : 220;
    }
  return plane;
}

// Acceptance: a textured plane prints as a sheet of --sheet-mm with its texture, on both faces,
// and the job says what it did; it needs no --allow-open.
TEST(RealWorldMesh, TexturedPlanePrintsAsASheetWithItsTexture) {
  testing::TempDir dir;
  const fs::path model = dir.path / "plane.glb";
  write_glb(model, textured_plane());
  const fs::path out = dir.path / "job";
  std::string log;
  ASSERT_EQ(testing::run_unscatter("print '" + model.string() +
                                       "' --mode direct --sheet-mm 1.5 "
                                       "--profile j750 --out '" +
                                       out.string() + "'",
                                   &log),
            0)
      << log;
  EXPECT_NE(log.find("thickened 2 triangles of open sheets to 1.50 mm"), std::string::npos) << log;
  EXPECT_EQ(log.find("flipped"), std::string::npos) << log;
  const nlohmann::json manifest = nlohmann::json::parse(std::ifstream(out / "job.json"));
  EXPECT_EQ(manifest["repair"]["sheet_triangles"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(manifest["repair"]["sheet_mm"].get<double>(), 1.5);
  // Height: the sheet plus the clear coat above and below, in 27 um layers (30 at least).
  const PrinterProfile profile = testing::shipped_profile("j750");
  const int expected_layers = int(std::ceil((1.5 + 2.0 * profile.clear_coat_mm) / 0.027));
  EXPECT_NEAR(manifest["slice_count"].get<double>(), std::max(30, expected_layers), 1.0);

  // Both faces carry the texture: the solid's top and bottom colour shells each hold about the
  // plane's area times the 0.1 mm shell in colour voxels, red on the left, blue on the right.
  Diagnostics diagnostics;
  JobSettings settings = testing::direct_settings();
  settings.sheet_mm = 1.5;
  const JobState job = prepare_job(load_mesh(model, diagnostics), profile, settings,
                                   null_interrupter(), diagnostics);
  EXPECT_NEAR(job.object_size_mm.z, 1.5, 1e-4);
  size_t top_red = 0, top_blue = 0, bottom_red = 0, bottom_blue = 0;
  for (const SurfaceSample& s : job.grid.samples) {
    if (std::abs(s.normal.z) < 0.9f) continue;  // the rim
    const bool red = s.target.r > s.target.b, left = s.position.x < job.coat_mm + 10.0 + 0.75;
    EXPECT_EQ(red, left) << "sample at x " << s.position.x;
    (s.normal.z > 0 ? (red ? top_red : top_blue) : (red ? bottom_red : bottom_blue)) += 1;
  }
  const double per_half = 10.0 * 20.0 / (job.grid.voxel_mm * job.grid.voxel_mm);
  for (size_t count : {top_red, top_blue, bottom_red, bottom_blue})
    EXPECT_NEAR(double(count), per_half, 0.1 * per_half);
}

// glTF alphaMode MASK cuts a sheet where the coverage is below the cutoff: a plane whose texture
// is transparent on its left half prints its right half only.
TEST(RealWorldMesh, MaskedSheetIsCutWhereItsAlphaIsBelowTheCutoff) {
  Scene plane;
  plane.source_path = "masked plane";
  plane.positions = {{0, 0, 0}, {20, 0, 0}, {20, 20, 0}, {0, 20, 0}};
  plane.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  plane.triangles = {{0, 1, 2}, {0, 2, 3}};
  plane.triangle_material = {0, 0};
  SurfaceMaterial material;
  material.texture = 0;
  material.alpha_cutoff = 0.5f;
  plane.materials = {material};
  Texture texture;
  texture.width = texture.height = 8;
  texture.wrap_s = texture.wrap_t = TextureWrap::ClampToEdge;
  texture.texels.assign(64, glm::vec3(0.2f, 0.6f, 0.2f));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) texture.alpha.push_back(x < 4 ? 0.0f : 1.0f);
  plane.textures = {texture};
  const PrinterProfile profile = testing::shipped_profile("j750");
  JobSettings settings = testing::direct_settings();
  settings.placement.unit_mm = 1.0;
  settings.placement.up = UpAxis::Z;
  Diagnostics diagnostics;
  const JobState job =
      prepare_job(std::move(plane), profile, settings, null_interrupter(), diagnostics);
  ASSERT_FALSE(job.grid.samples.empty());
  // The cut runs where the bilinear coverage crosses 1/2: at the middle, x = 10 mm from the
  // plane's edge (plus the coat and half the sheet the placement adds).
  const double middle = job.coat_mm + 0.5 * job.repair.sheet_mm + 10.0;
  size_t on_top = 0;
  for (const SurfaceSample& s : job.grid.samples) {
    EXPECT_GT(s.position.x, middle - 0.6) << "a sample where the mask cuts the sheet away";
    on_top += s.normal.z > 0.9f;
  }
  const double expected_top = 10.0 * 20.0 / (job.grid.voxel_mm * job.grid.voxel_mm);
  EXPECT_NEAR(double(on_top), expected_top, 0.1 * expected_top);
}

}  // namespace
}  // namespace unscatter
