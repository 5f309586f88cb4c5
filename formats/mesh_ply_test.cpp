// The PLY reader: the same model written as OBJ and as PLY (ASCII, binary little and big
// endian) loads to the same scene and prints the same slices; colours and texture coordinates
// in each of their spellings; broken and hostile files end in one-line errors naming the file,
// the element and the problem, without allocating what a corrupt count claims.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "formats/mesh_io.h"
#include "formats/png_image.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::TempDir;
using testing::write_file;

// A 4 x 3 x 2 box with one texture coordinate and one colour per vertex (4 vertices a face, so
// the OBJ reader creates its vertices in file order), every number exact in binary.
struct Corner {
  float x, y, z, s, t, r, g, b;
};

std::vector<Corner> box_corners() {
  const float sx = 4, sy = 3, sz = 2;
  const float faces[6][4][3] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}};
  std::vector<Corner> corners;
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < 4; ++k) {
      const float* p = faces[f][k];
      corners.push_back({p[0] * sx, p[1] * sy, p[2] * sz, 0.125f + 0.25f * float(k % 2),
                         0.25f + 0.5f * float(k / 2), 0.25f * float(f % 4), 0.5f,
                         1.0f - 0.125f * float(f)});
    }
  return corners;
}

std::string number(float v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", double(v));
  return text;
}

std::string box_obj() {
  std::string obj = "mtllib box.mtl\nusemtl paint\n";
  for (const Corner& c : box_corners())
    obj += "v " + number(c.x) + " " + number(c.y) + " " + number(c.z) + " " + number(c.r) + " " +
           number(c.g) + " " + number(c.b) + "\n";
  for (const Corner& c : box_corners()) obj += "vt " + number(c.s) + " " + number(c.t) + "\n";
  for (int f = 0; f < 6; ++f) {
    const int a = 4 * f + 1;
    obj += "f " + std::to_string(a) + "/" + std::to_string(a) + " " + std::to_string(a + 1) + "/" +
           std::to_string(a + 1) + " " + std::to_string(a + 2) + "/" + std::to_string(a + 2) + " " +
           std::to_string(a + 3) + "/" + std::to_string(a + 3) + "\n";
  }
  return obj;
}

std::string ply_header(const std::string& format, size_t vertices, size_t faces) {
  return "ply\nformat " + format +
         " 1.0\ncomment written by mesh_ply_test\ncomment TextureFile tex.png\nelement vertex " +
         std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty "
         "float t\nproperty float red\nproperty float green\nproperty float blue\nelement face " +
         std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string box_ply_ascii() {
  std::string ply = ply_header("ascii", 24, 6);
  for (const Corner& c : box_corners())
    ply += number(c.x) + " " + number(c.y) + " " + number(c.z) + " " + number(c.s) + " " +
           number(c.t) + " " + number(c.r) + " " + number(c.g) + " " + number(c.b) + "\n";
  for (int f = 0; f < 6; ++f)
    ply += "4 " + std::to_string(4 * f) + " " + std::to_string(4 * f + 1) + " " +
           std::to_string(4 * f + 2) + " " + std::to_string(4 * f + 3) + "\n";
  return ply;
}

template <typename T>
void put(std::string& out, T value, bool big_endian) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian == (std::endian::native == std::endian::little))
    std::reverse(raw, raw + sizeof(T));
  out.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

std::string box_ply_binary(bool big_endian) {
  std::string ply = ply_header(big_endian ? "binary_big_endian" : "binary_little_endian", 24, 6);
  for (const Corner& c : box_corners())
    for (float v : {c.x, c.y, c.z, c.s, c.t, c.r, c.g, c.b}) put(ply, v, big_endian);
  for (int f = 0; f < 6; ++f) {
    put(ply, std::uint8_t(4), big_endian);
    for (int k = 0; k < 4; ++k) put(ply, std::int32_t(4 * f + k), big_endian);
  }
  return ply;
}

void write_texture(const fs::path& path) {
  RgbImage image;
  image.width = 4;
  image.height = 2;
  image.pixels = {255, 0,   0,   0,   255, 0,   0,   0,   255, 255, 255, 0,
                  0,   255, 255, 255, 0,   255, 128, 128, 128, 30,  60,  90};
  write_png(path, image);
}

void expect_same_scene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.textures.size(), 1u);
  ASSERT_EQ(b.textures.size(), 1u);
  EXPECT_EQ(a.textures[0].texels, b.textures[0].texels);
  ASSERT_EQ(a.triangle_material.size(), b.triangle_material.size());
  for (size_t t = 0; t < a.triangle_material.size(); ++t)
    EXPECT_EQ(a.materials[size_t(a.triangle_material[t])].texture,
              b.materials[size_t(b.triangle_material[t])].texture);
}

TEST(MeshIoPly, AsciiAndBinaryLoadTheSameSceneAsTheObj) {
  TempDir dir;
  write_texture(dir.path / "tex.png");
  write_file(dir.path / "box.obj", box_obj());
  write_file(dir.path / "box.mtl", "newmtl paint\nKd 1 1 1\nmap_Kd tex.png\n");
  write_file(dir.path / "ascii.ply", box_ply_ascii());
  write_file(dir.path / "little.ply", box_ply_binary(false));
  write_file(dir.path / "big.ply", box_ply_binary(true));
  Diagnostics diagnostics;
  const Scene obj = load_mesh(dir.path / "box.obj", diagnostics);
  for (const char* name : {"ascii.ply", "little.ply", "big.ply"}) {
    SCOPED_TRACE(name);
    const Scene ply = load_mesh(dir.path / name, diagnostics);
    expect_same_scene(obj, ply);
  }
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
}

// The print of the PLY is the print of the OBJ, byte for byte.
TEST(MeshIoPly, PrintsTheSameSlicesAsTheObj) {
  TempDir dir;
  write_texture(dir.path / "tex.png");
  write_file(dir.path / "box.obj", box_obj());
  write_file(dir.path / "box.mtl", "newmtl paint\nKd 1 1 1\nmap_Kd tex.png\n");
  write_file(dir.path / "box.ply", box_ply_binary(false));
  EXPECT_EQ(testing::direct_print_slices(dir.path / "box.obj", dir.path / "obj.job"),
            testing::direct_print_slices(dir.path / "box.ply", dir.path / "ply.job"));
}

TEST(MeshIoPly, ColourTypesNormalsAndCornerTextureCoordinates) {
  TempDir dir;
  write_texture(dir.path / "tex.png");
  // 8-bit and 16-bit colours, normals (one of zero length), MeshLab's per-corner texcoord list,
  // an extra element and a degenerate face that is skipped with a warning.
  write_file(dir.path / "tri.ply",
             "ply\nformat ascii 1.0\ncomment TextureFile tex.png\nelement vertex 4\n"
             "property float x\nproperty float y\nproperty float z\nproperty float nx\n"
             "property float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\n"
             "property uchar blue\nproperty uchar alpha\nelement face 3\n"
             "property list uchar int vertex_indices\nproperty list uchar float texcoord\n"
             "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
             "0 0 0 0 0 2 255 0 0 255\n1 0 0 0 0 1 0 128 0 255\n0 1 0 0 0 0 0 0 255 255\n"
             "1 1 0 0 0 1 10 20 30 255\n"
             "3 0 1 2 6 0.125 0.75 0.375 0.75 0.125 0.25\n"
             "4 1 3 2 0 8 0.375 0.75 0.375 0.25 0.125 0.25 0.125 0.75\n"
             "2 0 1 0\n0 1\n");
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "tri.ply", diagnostics);
  ASSERT_EQ(s.triangles.size(), 3u);  // a triangle and a quad's fan of two
  ASSERT_EQ(s.positions.size(), 9u);  // one vertex per corner: texture coordinates per corner
  EXPECT_EQ(s.normals[0], glm::vec3(0, 0, 1));  // normalised
  EXPECT_EQ(s.normals[2], glm::vec3(0, 0, 0));  // zero length: the face normal is used
  EXPECT_FLOAT_EQ(s.colors[0].x, 1.0f);
  EXPECT_NEAR(s.colors[1].y, 0.2158605f, 1e-6f);  // sRGB 128 decoded
  EXPECT_FLOAT_EQ(s.uvs[0].x, 0.125f);
  EXPECT_FLOAT_EQ(s.uvs[0].y, 0.25f);  // v flipped to glTF's convention
  ASSERT_EQ(s.textures.size(), 1u);
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_NE(diagnostics.warnings()[0].find("1 faces with fewer than three corners"),
            std::string::npos)
      << diagnostics.warnings()[0];

  write_file(dir.path / "c16.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
             "property double z\nproperty ushort red\nproperty ushort green\n"
             "property ushort blue\nelement face 1\nproperty list uint uint vertex_index\n"
             "end_header\n0 0 0 65535 0 0\n1 0 0 0 65535 0\n0 1 0 0 0 0\n3 0 1 2\n");
  const Scene c = load_mesh(dir.path / "c16.ply", diagnostics);
  EXPECT_FLOAT_EQ(c.colors[0].x, 1.0f);
  EXPECT_FLOAT_EQ(c.colors[1].y, 1.0f);
  EXPECT_FLOAT_EQ(c.colors[2].z, 0.0f);
  EXPECT_TRUE(c.textures.empty());
}

TEST(MeshIoPly, BadFilesNameFileElementAndProblem) {
  TempDir dir;
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  std::string vertices;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(vertices, v, false);
  std::string face;
  put(face, std::uint8_t(3), false);
  for (int i : {0, 1, 7}) put(face, std::int32_t(i), false);
  const struct {
    std::string name, bytes, expected;
  } cases[] = {
      {"magic.ply", "plx\nformat ascii 1.0\n", "not a PLY file"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n", "no 'end_header'"},
      {"format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n",
       "header line 2: unknown format"},
      {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
       "header line 4: unknown property type 'quad'"},
      {"count.ply",
       "ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float x\nproperty float "
       "y\nproperty float z\nend_header\n0 0 0\n",
       "element vertex (header line 3): 99999999999 entries cannot fit"},
      {"noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
       "element vertex: needs scalar properties x, y and z"},
      {"word.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n0 zero 0\n",
       "element vertex 0 property y: 'zero' is not a number"},
      {"index.ply", head + vertices + face, "element face 0: vertex index 7 out of range (3"},
      {"truncated.ply", head + vertices.substr(0, 30), "truncated"},
      {"nofaces.ply", head.substr(0, head.find("element face")) + "end_header\n" + vertices,
       "no faces with three or more corners"},
      {"nan.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
       "nan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
       "element vertex 0: position is not finite"},
      {"polygon.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n"
       "0 0 0\n1 0 0\n0 1 0\n100000 0 1 2\n",
       "element face 0 property vertex_indices: 100000 entries (at most 1024)"},
  };
  for (const auto& c : cases) {
    write_file(dir.path / c.name, c.bytes);
    testing::expect_model_error(dir.path / c.name, c.expected);
  }
}

// Third-party files (assimp's test models, BSD licence, tests/data/ply/LICENSE): a cube of 8
// shared vertices with quads, `float32`/`uint8`/`int32` type names and blanks after the header
// words; and Blender's export of a cube with normals and s/t per vertex. Both load as closed
// boxes and print.
TEST(MeshIoPly, ThirdPartyCubesLoadAndPrint) {
  const fs::path folder = testing::source_dir() / "tests/data/ply";
  Diagnostics diagnostics;
  const Scene cube = load_mesh(folder / "cube.ply", diagnostics);
  EXPECT_EQ(cube.positions.size(), 8u);
  EXPECT_EQ(cube.triangles.size(), 12u);
  const Scene uv = load_mesh(folder / "cube_uv.ply", diagnostics);
  EXPECT_EQ(uv.positions.size(), 24u);
  EXPECT_EQ(uv.triangles.size(), 12u);
  ASSERT_EQ(uv.uvs.size(), 24u);
  EXPECT_EQ(uv.uvs[1], glm::vec2(1.0f, 1.0f));  // s 1, t 0: glTF v = 1
  EXPECT_EQ(uv.normals[0], glm::vec3(0, 0, -1));
  EXPECT_TRUE(uv.textures.empty());  // no TextureFile
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  TempDir dir;
  for (const char* name : {"cube.ply", "cube_uv.ply"})
    testing::direct_print_slices(folder / name, dir.path / name, "--size-mm 4");
}

// Every prefix and many single-byte corruptions of a valid binary PLY load or end in an
// InputError: never a crash, a hang or another exception.
TEST(MeshIoPly, CorruptedFilesNeverCrash) {
  TempDir dir;
  const std::string good = box_ply_binary(false);
  const fs::path file = dir.path / "box.ply";
  std::mt19937 rng(777);
  auto try_load = [&](const std::string& bytes, const std::string& what) {
    testing::expect_loads_or_input_error(file, bytes, what);
  };
  for (size_t length = 0; length < good.size(); length += 7)
    try_load(good.substr(0, length), "prefix " + std::to_string(length));
  for (int i = 0; i < 400; ++i) {
    std::string bytes = good;
    const size_t at = std::uniform_int_distribution<size_t>(0, bytes.size() - 1)(rng);
    bytes[at] = char(rng() & 0xff);
    try_load(bytes, "corruption at " + std::to_string(at));
  }
}

}  // namespace
}  // namespace unscatter
