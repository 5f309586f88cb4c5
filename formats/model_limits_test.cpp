// ModelLimits: every reader refuses a model with more triangles than the limit, naming the
// file, the element and the limit, and every image decoder refuses a texture with more pixels
// from its header, before the pixels are allocated; `print` takes both limits as options.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/common/error.h"
#include "formats/gltf_writer.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_file;

RgbImage image_4x2() {
  RgbImage image;
  image.width = 4;
  image.height = 2;
  image.pixels.assign(4 * 2 * 3, 200);
  return image;
}

// A textured tetrahedron (4 triangles) in every format the readers take.
void write_tetrahedra(const fs::path& dir) {
  write_png(dir / "t.png", image_4x2());
  const std::string vertices = "v 0 0 0\nv 4 0 0\nv 0 4 0\nv 0 0 4\n";
  write_file(dir / "tetra.obj", "mtllib tetra.mtl\nusemtl t\n" + vertices +
                                    "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                    "f 1/1 3/3 2/2\nf 1/1 2/2 4/4\nf 1/1 4/4 3/3\nf 2/2 3/3 4/4\n");
  write_file(dir / "tetra.mtl", "newmtl t\nKd 1 1 1\nmap_Kd t.png\n");
  write_file(dir / "tetra.ply",
             "ply\nformat ascii 1.0\ncomment TextureFile t.png\nelement vertex 4\n"
             "property float x\nproperty float y\nproperty float z\nproperty float s\n"
             "property float t\nelement face 4\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0 0 0\n4 0 0 1 0\n0 4 0 0 1\n0 0 4 1 1\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  GlbMesh glb;
  glb.positions_mm = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {0, 0, 4}};
  glb.normals.assign(4, glm::vec3(0, 0, 1));
  glb.uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  glb.indices = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  glb.texture = image_4x2();
  write_glb(dir / "tetra.glb", glb);
}

TEST(ModelLimits, EveryReaderRefusesMoreTrianglesThanTheLimit) {
  TempDir dir;
  write_tetrahedra(dir.path);
  ModelLimits limits;
  limits.max_triangles = 3;
  for (const char* name : {"tetra.obj", "tetra.ply", "tetra.glb"}) {
    Diagnostics diagnostics;
    EXPECT_EQ(load_mesh(dir.path / name, diagnostics).triangles.size(), 4u) << name;
    try {
      load_mesh(dir.path / name, diagnostics, limits);
      ADD_FAILURE() << name << " loaded past the limit";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(std::string(name) + ": ", 0), 0u) << what;
      EXPECT_NE(what.find("more than 3 triangles (the limit; raise it with --max-triangles)"),
                std::string::npos)
          << what;
    }
  }
}

Diagnostics& testing_diagnostics() {
  static Diagnostics diagnostics;
  return diagnostics;
}

TEST(ModelLimits, TexturesPastThePixelLimitAreRefusedFromTheirHeader) {
  TempDir dir;
  write_tetrahedra(dir.path);
  const std::string too_large = "image too large (4x2, more than the limit of 7 pixels";
  try {
    load_texture_image(dir.path / "t.png", 7);
    ADD_FAILURE() << "decoded past the limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.png: " + too_large), std::string::npos) << e.what();
  }
  EXPECT_EQ(load_texture_image(dir.path / "t.png", 8).width, 4);
  // In a model that is an error, as any unusable texture; with --allow-missing-textures the
  // texture is left out with a warning.
  ModelLimits limits;
  limits.max_texture_pixels = 7;
  for (const char* name : {"tetra.obj", "tetra.ply", "tetra.glb"}) {
    try {
      load_mesh(dir.path / name, testing_diagnostics(), limits);
      ADD_FAILURE() << name << ": loaded past the texture limit";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(too_large), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--allow-missing-textures"), std::string::npos);
    }
  }
  limits.allow_missing_textures = true;
  for (const char* name : {"tetra.obj", "tetra.ply", "tetra.glb"}) {
    Diagnostics diagnostics;
    const Scene scene = load_mesh(dir.path / name, diagnostics, limits);
    EXPECT_TRUE(scene.textures.empty()) << name;
    ASSERT_FALSE(diagnostics.warnings().empty()) << name;
    EXPECT_NE(diagnostics.warnings()[0].find(too_large), std::string::npos)
        << diagnostics.warnings()[0];
  }
}

TEST(ModelLimits, PrintTakesTheLimitsAndLeavesNoOutputPastThem) {
  TempDir dir;
  write_tetrahedra(dir.path);
  const fs::path out = dir.path / "job";
  std::string log;
  EXPECT_NE(testing::run_unscatter("print '" + (dir.path / "tetra.obj").string() + "' --out '" +
                                       out.string() + "' --mode direct --max-triangles 3",
                                   &log),
            0);
  EXPECT_NE(log.find("tetra.obj: shape 0 face 3: more than 3 triangles"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  EXPECT_EQ(testing::run_unscatter("print '" + (dir.path / "tetra.obj").string() + "' --out '" +
                                       out.string() + "' --mode direct --quiet --max-triangles 4",
                                   &log),
            0)
      << log;
  const std::string manifest = testing::read_file(out / "job.json");
  EXPECT_NE(manifest.find("\"max_triangles\": 4"), std::string::npos) << manifest;
}

}  // namespace
}  // namespace unscatter
