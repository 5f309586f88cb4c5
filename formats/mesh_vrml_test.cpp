// The VRML 2.0 reader: the demo model written as VRML loads to the scene of its OBJ and prints
// the same slices; Transform nesting, DEF/USE, colours per vertex and per face, ccw, concave
// faces, Switch and LOD; a Blender export from assimp's test models; broken files end in
// one-line errors naming the file, the line and the problem.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/mesh_io_detail.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_file;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// `scene` as one textured IndexedFaceSet: a point and a texture coordinate per scene vertex,
// indices as the scene's triangles.
std::string vrml_of(const Scene& scene, const std::string& texture) {
  std::string points, uvs, indices;
  for (const glm::vec3& p : scene.positions)
    points += number(p.x) + " " + number(p.y) + " " + number(p.z) + ",\n";
  for (const glm::vec2& uv : scene.uvs) uvs += number(uv.x) + " " + number(1.0f - uv.y) + ",\n";
  for (const glm::uvec3& t : scene.triangles)
    indices +=
        std::to_string(t.x) + " " + std::to_string(t.y) + " " + std::to_string(t.z) + " -1\n";
  return "#VRML V2.0 utf8\n# written by mesh_vrml_test\nShape {\n  appearance Appearance {\n"
         "    material Material { diffuseColor 0.2 0.3 0.4 }\n    texture ImageTexture { url [\"" +
         texture + "\"] }\n  }\n  geometry IndexedFaceSet {\n    coord Coordinate { point [\n" +
         points + "] }\n    texCoord TextureCoordinate { point [\n" + uvs +
         "] }\n    coordIndex [\n" + indices + "]\n    texCoordIndex [\n" + indices + "]\n  }\n}\n";
}

// The acceptance case: the demo model (a textured 20 mm cube) as VRML loads to the OBJ's scene,
// bit for bit, and prints the same slices (both read in mm).
TEST(MeshIoVrml, DemoModelLoadsAndPrintsAsItsObj) {
  TempDir dir;
  std::string log;
  ASSERT_EQ(testing::run_unscatter("demo-model --out '" + dir.path.string() + "'", &log), 0) << log;
  Diagnostics diagnostics;
  const Scene obj = load_mesh(dir.path / "demo.obj", diagnostics);
  write_file(dir.path / "demo.wrl", vrml_of(obj, "demo_texture.png"));
  const Scene scene = load_mesh(dir.path / "demo.wrl", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  ASSERT_EQ(scene.positions, obj.positions);
  EXPECT_EQ(scene.uvs, obj.uvs);
  EXPECT_EQ(scene.triangles, obj.triangles);
  EXPECT_TRUE(scene.colors.empty());
  EXPECT_EQ(scene.native_unit_mm, 1000.0);  // VRML is in metres unless --units
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].texels, obj.textures[0].texels);
  // An RGB texture replaces the diffuse colour (VRML 2.0 lighting).
  EXPECT_EQ(scene.materials[size_t(scene.triangle_material[0])].base_color_factor, glm::vec3(1.0f));

  const std::string options = "--up z --size-mm 8 --units mm";
  EXPECT_EQ(testing::direct_print_slices(dir.path / "demo.obj", dir.path / "obj.job", options),
            testing::direct_print_slices(dir.path / "demo.wrl", dir.path / "wrl.job", options));
}

TEST(MeshIoVrml, NestingDefUseColoursAndWinding) {
  TempDir dir;
  // A unit square face, DEF'd once and used three times: translated, rotated a quarter turn
  // about z and scaled, and mirrored (which flips its winding back).
  write_file(dir.path / "nest.wrl", R"(#VRML V2.0 utf8
PROTO Unused [ field SFFloat x 1 ] { Group { } }
DEF Face Shape {
  appearance Appearance { material Material { diffuseColor 1 0 0 } }
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
    coordIndex [ 0 1 2 3 ]
  }
}
Transform { translation 10 0 0 children [ USE Face ] }
Transform { rotation 0 0 1 1.5707963267948966 scale 2 2 2 children USE Face }
Transform { scale -1 1 1 children [ USE Face ] }
Switch { whichChoice 1 choice [ Box { } Shape {
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 5, 1 0 5, 0 1 5 ] }
    color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] }
    colorIndex [ 2 1 0 ]
    coordIndex [ 0 1 2 -1 ]
    ccw FALSE
  } } ] }
LOD { level [ Shape {
  geometry IndexedFaceSet {
    coord Coordinate { point [ 0 0 9, 4 0 9, 4 4 9, 2 1 9, 0 4 9 ] }
    color Color { color [ 0.5 0.5 0.5 ] }
    colorPerVertex FALSE
    convex FALSE
    coordIndex [ 0 1 2 3 4 -1 ]
  } } Shape { geometry Box { } } ] }
ROUTE A.b TO C.d
)");
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "nest.wrl", diagnostics);
  ASSERT_EQ(s.triangles.size(), 4u * 2u + 1u + 3u);
  ASSERT_EQ(s.colors.size(), s.positions.size());
  auto corner = [&](size_t t, int c) { return s.positions[s.triangles[t][c]]; };
  auto normal_z = [&](size_t t) {
    const glm::vec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  };
  EXPECT_EQ(corner(0, 1), glm::vec3(1, 0, 0));
  EXPECT_EQ(corner(2, 1), glm::vec3(11, 0, 0));
  EXPECT_NEAR(corner(4, 1).x, 0.0f, 1e-6f);  // (1, 0, 0) turned and doubled: (0, 2, 0)
  EXPECT_NEAR(corner(4, 1).y, 2.0f, 1e-6f);
  // Mirrored: corners taken in reverse to keep facing out, so corner 1 is point 2, (1, 1, 0).
  EXPECT_EQ(corner(6, 1), glm::vec3(-1, 1, 0));
  for (size_t t = 0; t < 8; ++t) EXPECT_GT(normal_z(t), 0.0f) << t;  // all facing +z
  // The Switch's choice 1, ccw FALSE: wound the other way (corners reversed: corner 0 is point
  // 2), colours by colorIndex (point 2 has colour 0, red).
  EXPECT_LT(normal_z(8), 0.0f);
  const auto& srgb = mesh_detail::srgb8_table();
  EXPECT_EQ(s.positions[s.triangles[8][0]], glm::vec3(0, 1, 5));
  EXPECT_EQ(s.colors[s.triangles[8][0]], glm::vec3(srgb[255], srgb[0], srgb[0]));
  // The LOD's first level: a concave pentagon in three triangles, one face colour.
  for (size_t t = 9; t < 12; ++t) {
    EXPECT_GT(normal_z(t), 0.0f);
    EXPECT_NEAR(s.colors[s.triangles[t][0]].r, mesh_detail::srgb_decode(0.5f), 1e-7f);
  }
  // Unlit red material on the squares.
  EXPECT_EQ(s.materials[size_t(s.triangle_material[0])].base_color_factor,
            glm::vec3(1.0f, 0.0f, 0.0f));
  ASSERT_EQ(diagnostics.warnings().size(), 0u) << diagnostics.warnings().front();
}

TEST(MeshIoVrml, BadFilesNameFileLineAndProblem) {
  TempDir dir;
  const std::string head = "#VRML V2.0 utf8\n";
  const std::string ifs =
      "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } "
      "coordIndex [ 0 1 ";
  std::string deep = head;
  for (int i = 0; i < 300; ++i) deep += "Group { children [\n";
  const struct {
    std::string name, bytes, expected;
  } cases[] = {
      {"v1.wrl", "#VRML V1.0 ascii\nSeparator { }\n", "a VRML 1.0 file"},
      {"plain.wrl", "Shape { }\n", "not a VRML 2.0 file"},
      {"gzip.wrl", std::string("\x1f\x8b\x08\x00", 4), "gzip-compressed"},
      {"string.wrl", head + "WorldInfo { title \"open\n", "line 2: a string is not closed"},
      {"brace.wrl", head + "Group { children [ ]\n", "line 2: Group is not closed"},
      {"use.wrl", head + "\nUSE Nothing\n", "line 3: USE 'Nothing' before its DEF"},
      {"index.wrl", head + ifs + "7 ] } }\n",
       "line 2: IndexedFaceSet: coordIndex entry 2 (7) out of range (3"},
      {"deep.wrl", deep, "nested more than 200 deep"},
      {"none.wrl", head + "Shape { geometry Sphere { } }\n", "no IndexedFaceSet triangles"},
      {"field.wrl", head + "Group { 12 }\n", "line 2: expected a field name, found the number 12"},
      {"char.wrl", head + "Group { children [ ] } \\\n", "line 2: unexpected character"},
  };
  for (const auto& c : cases) {
    write_file(dir.path / c.name, c.bytes);
    testing::expect_model_error(dir.path / c.name, c.expected);
  }
}

// Third-party file (assimp's test models, BSD licence, tests/data/vrml/LICENSE): "Wuson", a
// Blender VRML97 export with DEF'd Transform / Group / Coordinate, NavigationInfo, Background,
// a light and a camera. Its one IndexedFaceSet has no Material, so it is unlit white; the mesh
// has 393 open edges, so it prints with --allow-open.
TEST(MeshIoVrml, ThirdPartyBlenderExportLoadsAndPrints) {
  const fs::path file = testing::source_dir() / "tests/data/vrml/Wuson.wrl";
  Diagnostics diagnostics;
  const Scene s = load_mesh(file, diagnostics);
  EXPECT_GT(s.triangles.size(), 1000u);
  EXPECT_TRUE(s.textures.empty());
  EXPECT_TRUE(s.colors.empty());
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  TempDir dir;
  testing::direct_print_slices(file, dir.path / "wuson", "--size-mm 6 --allow-open");
}

// Every prefix and many single-byte corruptions of a valid file load or end in an InputError.
TEST(MeshIoVrml, CorruptedFilesNeverCrash) {
  TempDir dir;
  const std::string good = R"(#VRML V2.0 utf8
DEF T Transform { translation 1 2 3 children [ Shape {
  appearance Appearance { material Material { diffuseColor 0.5 0.5 0.5 } }
  geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 0 0 1 ] }
    color Color { color [ 1 0 0 ] } colorPerVertex FALSE colorIndex [ 0 0 0 0 ]
    coordIndex [ 0 2 1 -1 0 1 3 -1 0 3 2 -1 1 2 3 -1 ] } } ] }
Transform { children USE T }
)";
  const fs::path file = dir.path / "t.wrl";
  std::mt19937 rng(11);
  for (size_t length = 0; length < good.size(); length += 5)
    testing::expect_loads_or_input_error(file, good.substr(0, length),
                                         "prefix " + std::to_string(length));
  for (int i = 0; i < 400; ++i) {
    std::string bytes = good;
    const size_t at = std::uniform_int_distribution<size_t>(16, bytes.size() - 1)(rng);
    bytes[at] = "0123456789-[]{}\" #,.eTDU"[rng() % 24];
    testing::expect_loads_or_input_error(file, bytes, "corruption at " + std::to_string(at));
  }
}

}  // namespace
}  // namespace unscatter
