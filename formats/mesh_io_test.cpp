// Mesh input: the shared real meshes, small glTF and OBJ files written here with known
// content, and broken files that must end in a one-line InputError.
#include "formats/mesh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// 2x2 RGB PNG: red, green / blue, (128,128,128).
const char* const kPngRgb2x2 =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAACCAIAAAD91JpzAAAAE0lEQVR4nGP4z8DAAMIM/"
    "xsaGgAc9AR+KYBA2AAAAABJRU5ErkJggg==";
// 2x1 16-bit grey PNG: 0x8000, 0xffff.
const char* const kPngGrey16 =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAABEAAAAACB2fwVAAAADUlEQVR4nGNoYPj/HwAFAgJ/"
    "Fl7EZQAAAABJRU5ErkJggg==";
// 1x1 RGBA PNG: (200, 100, 50) with alpha 0.
const char* const kPngRgbaTransparent =
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR4nGM4kWLEAAAEtQFfoI2A0AAAAABJRU5ErkJggg"
    "==";

const char kBase64Alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(const std::string& bytes) {
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned(uint8_t(bytes[i])) << 16) |
                       (unsigned(uint8_t(bytes[i + 1])) << 8) | unsigned(uint8_t(bytes[i + 2]));
    for (int k = 3; k >= 0; --k) out += kBase64Alphabet[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = unsigned(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= unsigned(uint8_t(bytes[i + 1])) << 8;
    out += kBase64Alphabet[(v >> 18) & 63];
    out += kBase64Alphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kBase64Alphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string base64_decode(const std::string& text) {
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : text) {
    const char* p = std::strchr(kBase64Alphabet, c);
    if (c == '=' || !p || c == '\0') continue;
    v = (v << 6) | unsigned(p - kBase64Alphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += char((v >> bits) & 0xff);
    }
  }
  return out;
}

using testing::read_file;
using testing::write_file;

float srgb(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

void expect_near(const glm::vec3& actual, const glm::vec3& expected, float tol = 1e-4f) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

glm::vec3 face_normal(const Scene& s, size_t t) {
  const glm::uvec3 i = s.triangles[t];
  return glm::normalize(
      glm::cross(s.positions[i.y] - s.positions[i.x], s.positions[i.z] - s.positions[i.x]));
}

/// Expects `load` to throw InputError whose message is one line naming `name`; returns it.
std::string expect_input_error(const std::function<void()>& load, const std::string& name) {
  try {
    load();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(name), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.find('\r'), std::string::npos) << message;
    return message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError for " << name << ", but it loaded";
  return {};
}

/// Index of the scene vertex at `p` (the readers may order vertices as they like).
size_t vertex_at(const Scene& s, const glm::vec3& p) {
  for (size_t i = 0; i < s.positions.size(); ++i)
    if (glm::length(s.positions[i] - p) < 1e-6f) return i;
  ADD_FAILURE() << "no vertex at " << p.x << " " << p.y << " " << p.z;
  return 0;
}

/// surface_color at scene vertex `v`, through one of the triangles using it.
glm::vec3 color_at_vertex(const Scene& s, size_t v) {
  for (size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (s.triangles[t][k] == v) {
        glm::vec3 b(0.0f);
        b[k] = 1.0f;
        return surface_color(s, t, b);
      }
  ADD_FAILURE() << "vertex " << v << " is in no triangle";
  return glm::vec3(-1.0f);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---- binary buffers for hand-made glTF files ---------------------------------------------

struct Buffer {
  std::string bytes;
  template <typename T>
  size_t add(const std::vector<T>& values) {
    while (bytes.size() % 4) bytes += '\0';
    const size_t offset = bytes.size();
    bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    return offset;
  }
};

/// A quad (two triangles) in the z = 0 plane with normals, UVs, COLOR_0 (normalized bytes)
/// and 16-bit indices; `nodes`, `material_extra` and the tail of the JSON are up to the test.
struct QuadGltf {
  std::string nodes = R"([{"mesh": 0}])";
  std::string material = R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 0.25, 1]}})";
  std::string extra_top_level;  // e.g. textures, images, samplers (with leading comma)
  std::string mode_and_indices = R"("indices": 4)";
  std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
  size_t position_count = 4;

  std::string json() const {
    Buffer b;
    const size_t pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    const size_t nrm = b.add(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
    const size_t uv = b.add(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0});
    const size_t col = b.add(std::vector<uint8_t>{255, 255, 255, 255, 255, 128, 0, 255, 255, 255,
                                                  255, 255, 255, 255, 255, 255});
    const size_t idx = b.add(indices);
    const size_t idx_len = indices.size() * 2;
    std::ostringstream j;
    j << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],)"
      << R"("nodes": )" << nodes << ","
      << R"("meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1,)"
      << R"("TEXCOORD_0": 2, "COLOR_0": 3}, "material": 0, )" << mode_and_indices << "}]}],"
      << R"("materials": [)" << material << "],"
      << R"("buffers": [{"byteLength": )" << b.bytes.size()
      << R"(, "uri": "data:application/octet-stream;base64,)" << base64_encode(b.bytes) << R"("}],)"
      << R"("bufferViews": [)"
      << R"({"buffer": 0, "byteOffset": )" << pos << R"(, "byteLength": 48},)"
      << R"({"buffer": 0, "byteOffset": )" << nrm << R"(, "byteLength": 48},)"
      << R"({"buffer": 0, "byteOffset": )" << uv << R"(, "byteLength": 32},)"
      << R"({"buffer": 0, "byteOffset": )" << col << R"(, "byteLength": 16},)"
      << R"({"buffer": 0, "byteOffset": )" << idx << R"(, "byteLength": )" << idx_len << "}],"
      << R"("accessors": [)"
      << R"({"bufferView": 0, "componentType": 5126, "count": )" << position_count
      << R"(, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},)"
      << R"({"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},)"
      << R"({"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},)"
      << R"({"bufferView": 3, "componentType": 5121, "normalized": true, "count": 4,)"
      << R"( "type": "VEC4"},)"
      << R"({"bufferView": 4, "componentType": 5123, "count": )" << indices.size()
      << R"(, "type": "SCALAR"}])" << extra_top_level << "}";
    return j.str();
  }
};

// ---- the shared real meshes --------------------------------------------------------------

TEST(MeshIoShared, DuckGlb) {
  UNSCATTER_SHARED_DATA(data);
  Diagnostics diagnostics;
  const Scene s = load_mesh(data / "meshes/duck/Duck.glb", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty());
  EXPECT_EQ(s.triangles.size(), 4212u);
  ASSERT_TRUE(s.native_unit_mm.has_value());
  EXPECT_EQ(*s.native_unit_mm, 1000.0);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 512);
  EXPECT_EQ(s.textures[0].height, 512);
  EXPECT_EQ(s.textures[0].texels.size(), 512u * 512u);
  EXPECT_EQ(s.uvs.size(), s.positions.size());
  EXPECT_EQ(s.normals.size(), s.positions.size());
  EXPECT_EQ(s.triangle_material.size(), s.triangles.size());
  // About 1.6 m as authored (README); the node scale of 0.01 must have been applied.
  const Bounds b = scene_bounds(s);
  const double extent = std::max({b.size().x, b.size().y, b.size().z});
  EXPECT_GT(extent, 0.5);
  EXPECT_LT(extent, 5.0);
  // A yellow duck: on average much more red and green than blue, and no nonsense values.
  glm::dvec3 mean(0.0);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::vec3 c = surface_color(s, t, glm::vec3(1.0f / 3.0f));
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(c[k], 0.0f);
      ASSERT_LE(c[k], 1.0f);
    }
    mean += glm::dvec3(c);
  }
  mean /= double(s.triangles.size());
  EXPECT_GT(mean.r, 2.0 * mean.b);
  EXPECT_GT(mean.g, 1.5 * mean.b);
  // Vertex normals agree with the winding (counter-clockwise seen from outside) nearly
  // everywhere.
  size_t agree = 0;
  for (size_t t = 0; t < s.triangles.size(); ++t)
    if (glm::dot(face_normal(s, t), surface_normal(s, t, glm::vec3(1.0f / 3.0f))) > 0.0f) ++agree;
  EXPECT_GT(agree, s.triangles.size() * 95 / 100);
}

TEST(MeshIoShared, BoxTexturedGlb) {
  UNSCATTER_SHARED_DATA(data);
  Diagnostics diagnostics;
  const Scene s = load_mesh(data / "meshes/box/BoxTextured.glb", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty());
  EXPECT_EQ(s.triangles.size(), 12u);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_GT(s.textures[0].width, 0);
  ASSERT_EQ(s.uvs.size(), s.positions.size());
  // The file's u runs over [0, 6] with a repeating sampler, one copy of the image per face.
  EXPECT_EQ(s.textures[0].wrap_s, TextureWrap::Repeat);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (int k = 0; k < 3; ++k) {
      lo = glm::min(lo, s.uvs[s.triangles[t][k]]);
      hi = glm::max(hi, s.uvs[s.triangles[t][k]]);
    }
    EXPECT_GE(lo.x, -1e-4f);
    EXPECT_LE(hi.x, 6.0001f);
    EXPECT_GE(lo.y, -1e-4f);
    EXPECT_LE(hi.y, 1.0001f);
    EXPECT_LE(hi.x - lo.x, 1.0001f);
  }
  const Bounds b = scene_bounds(s);
  expect_near(glm::vec3(b.size()), {1, 1, 1}, 1e-4f);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    EXPECT_GT(glm::dot(face_normal(s, t), surface_normal(s, t, glm::vec3(1.0f / 3.0f))), 0.99f);
    // Outward: the face normal points away from the cube's centre.
    const glm::uvec3 i = s.triangles[t];
    const glm::vec3 centroid = (s.positions[i.x] + s.positions[i.y] + s.positions[i.z]) / 3.0f;
    EXPECT_GT(glm::dot(face_normal(s, t), centroid - glm::vec3((b.min + b.max) * 0.5)), 0.0f);
  }
}

TEST(MeshIoShared, SpotObj) {
  UNSCATTER_SHARED_DATA(data);
  Diagnostics diagnostics;
  const Scene s = load_mesh(data / "meshes/spot/spot.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  EXPECT_EQ(s.triangles.size(), 5856u);
  EXPECT_FALSE(s.native_unit_mm.has_value());
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 1024);
  EXPECT_EQ(s.textures[0].height, 1024);
  ASSERT_EQ(s.materials.size(), 1u);
  // spot.mtl gives no Kd: the texture is shown as it is, not multiplied by black.
  expect_near(s.materials[0].base_color_factor, {1, 1, 1});
  EXPECT_EQ(s.uvs.size(), s.positions.size());
  // Shared corners are shared vertices: a closed genus-0 mesh has V = T / 2 + 2 positions,
  // texture seams add a few more.
  EXPECT_GE(s.positions.size(), s.triangles.size() / 2 + 2);
  EXPECT_LT(s.positions.size(), s.triangles.size());
  // High contrast texture: colours spread out, and none is black everywhere.
  glm::vec3 lo(1.0f), hi(0.0f);
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::vec3 c = surface_color(s, t, glm::vec3(1.0f / 3.0f));
    lo = glm::min(lo, c);
    hi = glm::max(hi, c);
  }
  EXPECT_GT(hi.r - lo.r, 0.3f);
  EXPECT_GT(hi.g - lo.g, 0.3f);
}

TEST(MeshIoShared, CardObjShowsDifferentHalvesOnEachSide) {
  UNSCATTER_SHARED_DATA(data);
  Diagnostics diagnostics;
  const Scene s = load_mesh(data / "meshes/card/card.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty());
  EXPECT_EQ(s.triangles.size(), 76u);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 512);
  // The README's halves are approximate (a few corners cross the middle): compare means.
  size_t front = 0, back = 0;
  double front_u = 0.0, back_u = 0.0;
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const float nz = face_normal(s, t).z;
    const glm::uvec3 i = s.triangles[t];
    const float u = (s.uvs[i.x].x + s.uvs[i.y].x + s.uvs[i.z].x) / 3.0f;
    if (nz > 0.5f) {
      front_u += u;
      ++front;
    } else if (nz < -0.5f) {
      back_u += u;
      ++back;
    }
  }
  ASSERT_GT(front, 0u);
  ASSERT_GT(back, 0u);
  EXPECT_GT(front_u / double(front), 0.6);  // front: right half of the image
  EXPECT_LT(back_u / double(back), 0.4);    // back: left half
}

TEST(MeshIoShared, MugObj) {
  UNSCATTER_SHARED_DATA(data);
  Diagnostics diagnostics;
  const Scene s = load_mesh(data / "meshes/mug/mug.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty());
  EXPECT_EQ(s.triangles.size(), 24544u);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].width, 1024);
}

// ---- hand-made glTF ------------------------------------------------------------------------

TEST(MeshIoGltf, NodeTransformsMaterialColourAndTextureTransform) {
  TempDir dir;
  QuadGltf g;
  // Parent: translate (1,2,3) and scale 2; child: 90 degrees about z.
  g.nodes = R"([{"translation": [1, 2, 3], "scale": [2, 2, 2], "children": [1]},
                {"mesh": 0, "rotation": [0, 0, 0.70710678, 0.70710678]}])";
  g.material = R"({"name": "quad", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 0.25, 1],
      "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform":
          {"offset": [0.5, 0], "scale": [0.5, 0.5]}}}}})";
  g.extra_top_level = std::string(R"(, "extensionsUsed": ["KHR_texture_transform"],
      "samplers": [{"wrapS": 33071, "wrapT": 33648}],
      "textures": [{"sampler": 0, "source": 0}],
      "images": [{"uri": "data:image/png;base64,)") +
                      kPngRgb2x2 + R"("}])";
  const fs::path file = dir.path / "quad.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const Scene s = load_mesh(file, diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  ASSERT_EQ(s.positions.size(), 4u);
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.native_unit_mm, 1000.0);
  // p' = T * S * R * p: (1,0,0) -> (0,1,0) -> (0,2,0) -> (1,4,3).
  expect_near(s.positions[0], {1, 2, 3});
  expect_near(s.positions[1], {1, 4, 3});
  expect_near(s.positions[2], {-1, 4, 3});
  expect_near(s.positions[3], {-1, 2, 3});
  expect_near(s.normals[0], {0, 0, 1});
  EXPECT_EQ(s.triangles[0], glm::uvec3(0, 1, 2));
  // uv' = uv * 0.5 + (0.5, 0).
  EXPECT_NEAR(s.uvs[0].x, 0.5f, 1e-6f);
  EXPECT_NEAR(s.uvs[0].y, 0.5f, 1e-6f);
  EXPECT_NEAR(s.uvs[1].x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.uvs[1].y, 0.5f, 1e-6f);
  EXPECT_NEAR(s.uvs[2].x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.uvs[2].y, 0.0f, 1e-6f);
  // COLOR_0 is linear, normalized unsigned bytes.
  expect_near(s.colors[1], {1.0f, 128.0f / 255.0f, 0.0f});
  expect_near(s.colors[0], {1, 1, 1});
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "quad");
  expect_near(s.materials[0].base_color_factor, {0.5f, 1.0f, 0.25f});
  ASSERT_EQ(s.textures.size(), 1u);
  const Texture& t = s.textures[0];
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  EXPECT_EQ(t.wrap_s, TextureWrap::ClampToEdge);
  EXPECT_EQ(t.wrap_t, TextureWrap::MirroredRepeat);
  const float g128 = srgb(128.0f / 255.0f);
  expect_near(t.texel(0, 0), {1, 0, 0});
  expect_near(t.texel(1, 0), {0, 1, 0});
  expect_near(t.texel(0, 1), {0, 0, 1});
  expect_near(t.texel(1, 1), {g128, g128, g128});
  // At vertex 1, uv (1, 0.5): clamped to the right column, halfway between its two texels.
  const glm::vec3 texel = 0.5f * (glm::vec3(0, 1, 0) + glm::vec3(g128));
  expect_near(surface_color(s, 0, {0, 1, 0}),
              glm::vec3(0.5f, 1.0f, 0.25f) * texel * glm::vec3(1.0f, 128.0f / 255.0f, 0.0f));
  // At vertex 0, uv (0.5, 0.5): the centre of the image.
  const glm::vec3 centre =
      0.25f * (glm::vec3(1, 0, 0) + glm::vec3(0, 1, 0) + glm::vec3(0, 0, 1) + glm::vec3(g128));
  expect_near(surface_color(s, 0, {1, 0, 0}), glm::vec3(0.5f, 1.0f, 0.25f) * centre);
}

TEST(MeshIoGltf, MatrixNode) {
  TempDir dir;
  QuadGltf g;
  g.nodes = R"([{"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 10,20,30,1]}])";
  const fs::path file = dir.path / "matrix.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const Scene s = load_gltf(file, diagnostics);
  expect_near(s.positions[2], {11, 21, 30});
  // No texture: the colour is factor times vertex colour.
  EXPECT_TRUE(s.textures.empty());
  expect_near(surface_color(s, 0, {0, 1, 0}), {0.5f, 128.0f / 255.0f, 0.0f});
}

TEST(MeshIoGltf, MirroringTransformFlipsWinding) {
  TempDir dir;
  QuadGltf g;
  g.nodes = R"([{"mesh": 0, "scale": [-1, 1, 1]}])";
  const fs::path file = dir.path / "mirror.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const Scene s = load_gltf(file, diagnostics);
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_near(s.positions[1], {-1, 0, 0});
  for (size_t t = 0; t < 2; ++t) {
    expect_near(face_normal(s, t), {0, 0, 1});
    expect_near(surface_normal(s, t, glm::vec3(1.0f / 3.0f)), {0, 0, 1});
  }
}

TEST(MeshIoGltf, TriangleStripAndFan) {
  TempDir dir;
  for (const auto& [mode, indices] :
       std::vector<std::pair<int, std::vector<uint16_t>>>{{5, {0, 1, 3, 2}}, {6, {0, 1, 2, 3}}}) {
    QuadGltf g;
    g.indices = indices;
    g.mode_and_indices = R"("indices": 4, "mode": )" + std::to_string(mode);
    const fs::path file = dir.path / ("mode" + std::to_string(mode) + ".gltf");
    write_file(file, g.json());
    Diagnostics diagnostics;
    const Scene s = load_gltf(file, diagnostics);
    ASSERT_EQ(s.triangles.size(), 2u) << "mode " << mode;
    for (size_t t = 0; t < 2; ++t) expect_near(face_normal(s, t), {0, 0, 1});
  }
}

TEST(MeshIoGltf, PointsAreSkippedWithWarning) {
  TempDir dir;
  QuadGltf g;
  g.mode_and_indices = R"("mode": 0)";
  const fs::path file = dir.path / "points.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const std::string message =
      expect_input_error([&] { load_gltf(file, diagnostics); }, "points.gltf");
  EXPECT_TRUE(contains(message, "no triangles")) << message;
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_TRUE(contains(diagnostics.warnings()[0], "points or lines")) << diagnostics.warnings()[0];
}

TEST(MeshIoGltf, IndexOutOfRangeNamesElement) {
  TempDir dir;
  QuadGltf g;
  g.indices = {0, 1, 9, 0, 2, 3};
  const fs::path file = dir.path / "badindex.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const std::string message =
      expect_input_error([&] { load_gltf(file, diagnostics); }, "badindex.gltf");
  EXPECT_TRUE(contains(message, "mesh 0 primitive 0")) << message;
  EXPECT_TRUE(contains(message, "index 9 out of range (4 vertices)")) << message;
}

TEST(MeshIoGltf, AccessorBeyondBufferViewIsAnError) {
  TempDir dir;
  QuadGltf g;
  g.position_count = 1000;
  const fs::path file = dir.path / "overrun.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const std::string message =
      expect_input_error([&] { load_gltf(file, diagnostics); }, "overrun.gltf");
  EXPECT_TRUE(contains(message, "POSITION")) << message;
}

// A missing external buffer is an error that names the full path it was looked for at.
TEST(MeshIoGltf, MissingBufferNamesThePathLookedAt) {
  TempDir dir;
  write_file(dir.path / "m.gltf",
             R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 48, "uri": "gone.bin"}],
                 "bufferViews": [{"buffer": 0, "byteLength": 48}],
                 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4,
                                "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}],
                 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                 "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})");
  testing::expect_model_error(dir.path / "m.gltf", "buffer file 'gone.bin' not found (" +
                                                       (dir.path / "gone.bin").string() + ")");
}

TEST(MeshIoGltf, MissingExternalImageIsAnErrorUnlessAllowedThenUsesFactor) {
  TempDir dir;
  QuadGltf g;
  g.material =
      R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 0.25, 1], "baseColorTexture": {"index": 0}}})";
  g.extra_top_level = R"(, "textures": [{"source": 0}], "images": [{"uri": "missing_image.png"}])";
  const fs::path file = dir.path / "noimage.gltf";
  write_file(file, g.json());
  testing::expect_model_error(file, "texture 0: image 'missing_image.png' not found (" +
                                        (dir.path / "missing_image.png").string() + ")");
  Diagnostics diagnostics;
  ModelLimits allow;
  allow.allow_missing_textures = true;
  const Scene s = load_gltf(file, diagnostics, allow);
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_TRUE(contains(diagnostics.warnings()[0], "missing_image.png"))
      << diagnostics.warnings()[0];
  EXPECT_TRUE(s.textures.empty());
  expect_near(surface_color(s, 0, {1, 0, 0}), {0.5f, 1.0f, 0.25f});
}

// alphaMode: MASK keeps its cutoff and the base colour's alpha for the voxelizer to cut by;
// BLEND is printed opaque, with a warning saying so; OPAQUE is the default.
TEST(MeshIoGltf, AlphaModeMaskKeepsItsCutoffAndBlendWarns) {
  TempDir dir;
  QuadGltf g;
  g.material =
      R"({"alphaMode": "MASK", "alphaCutoff": 0.3, "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.8]}})";
  write_file(dir.path / "mask.gltf", g.json());
  Diagnostics diagnostics;
  const Scene mask = load_gltf(dir.path / "mask.gltf", diagnostics);
  ASSERT_EQ(mask.materials.size(), 1u);
  EXPECT_FLOAT_EQ(mask.materials[0].alpha_cutoff, 0.3f);
  EXPECT_TRUE(masked(mask, 0));
  EXPECT_FLOAT_EQ(surface_alpha(mask, 0, {1, 0, 0}), 0.8f);
  EXPECT_TRUE(diagnostics.warnings().empty());
  g.material = R"({"alphaMode": "BLEND"})";
  write_file(dir.path / "blend.gltf", g.json());
  const Scene blend = load_gltf(dir.path / "blend.gltf", diagnostics);
  EXPECT_FALSE(masked(blend, 0));
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_TRUE(contains(diagnostics.warnings()[0],
                       "blend.gltf: material 0: alphaMode BLEND is "
                       "printed opaque"))
      << diagnostics.warnings()[0];
}

TEST(MeshIoGltf, ExternalImageAndGlbSniffing) {
  TempDir dir;
  QuadGltf g;
  g.material = R"({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})";
  g.extra_top_level = R"(, "textures": [{"source": 0}], "images": [{"uri": "tex.png"}])";
  write_file(dir.path / "tex.png", base64_decode(kPngRgb2x2));
  const fs::path file = dir.path / "external.gltf";
  write_file(file, g.json());
  Diagnostics diagnostics;
  const Scene s = load_gltf(file, diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty());
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].source, "tex.png");
  // Repeat is the default sampler.
  EXPECT_EQ(s.textures[0].wrap_s, TextureWrap::Repeat);
  // Vertex 3 has uv (0, 0): the corner of the red texel, blended with its repeated neighbours.
  expect_near(surface_color(s, 1, {0, 0, 1}),
              0.25f * (glm::vec3(1, 0, 0) + glm::vec3(0, 1, 0) + glm::vec3(0, 0, 1) +
                       glm::vec3(srgb(128.0f / 255.0f))));
}

// ---- hand-made OBJ -------------------------------------------------------------------------

const char* const kQuadObj =
    "mtllib quad.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0.25 0.75\nvt 0.75 0.75\nvt 0.75 0.25\nvt 0.25 0.25\n"
    "vn 0 0 1\n"
    "usemtl paint\n"
    "f 1/1/1 2/2/1 3/3/1 4/4/1\n";

TEST(MeshIoObj, TexturedQuadFlipsV) {
  TempDir dir;
  write_file(dir.path / "quad.obj", kQuadObj);
  write_file(dir.path / "quad.mtl", "newmtl paint\nKd 1 1 1\nmap_Kd -clamp on tex.png\n");
  write_file(dir.path / "tex.png", base64_decode(kPngRgb2x2));
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "quad.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.positions.size(), 4u);
  EXPECT_FALSE(s.native_unit_mm.has_value());
  for (size_t t = 0; t < 2; ++t) expect_near(face_normal(s, t), {0, 0, 1});
  // OBJ v = 0.75 is near the top of the image: glTF v = 0.25, the first row.
  const size_t v0 = vertex_at(s, {0, 0, 0});
  EXPECT_NEAR(s.uvs[v0].x, 0.25f, 1e-6f);
  EXPECT_NEAR(s.uvs[v0].y, 0.25f, 1e-6f);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].wrap_s, TextureWrap::ClampToEdge);
  // Corner 1 (OBJ vt 0.25 0.75) sits on the centre of the top-left (red) texel, corner 2 on the
  // top-right (green) one, corner 3 on the bottom-right (grey) one, corner 4 on the bottom-left
  // (blue) one.
  expect_near(color_at_vertex(s, v0), {1, 0, 0});
  expect_near(color_at_vertex(s, vertex_at(s, {1, 0, 0})), {0, 1, 0});
  expect_near(color_at_vertex(s, vertex_at(s, {1, 1, 0})), glm::vec3(srgb(128.0f / 255.0f)));
  expect_near(color_at_vertex(s, vertex_at(s, {0, 1, 0})), {0, 0, 1});
}

TEST(MeshIoObj, WindowsTexturePathFindsImageBesideMtl) {
  TempDir dir;
  write_file(dir.path / "quad.obj", kQuadObj);
  write_file(dir.path / "quad.mtl", "newmtl paint\nmap_Kd C:\\Users\\artist\\tex.png\n");
  write_file(dir.path / "tex.png", base64_decode(kPngRgb2x2));
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "quad.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  EXPECT_EQ(s.textures.size(), 1u);
  expect_near(color_at_vertex(s, vertex_at(s, {0, 0, 0})), {1, 0, 0});
}

TEST(MeshIoObj, MissingTextureIsAnErrorUnlessAllowedThenUsesKd) {
  TempDir dir;
  write_file(dir.path / "quad.obj", kQuadObj);
  write_file(dir.path / "quad.mtl",
             "newmtl paint\nKd 0.5 0.25 1\nmap_Kd -s 1 1 1 quad_texture.png\n");
  testing::expect_model_error(dir.path / "quad.obj", "texture 'quad_texture.png' not found");
  Diagnostics diagnostics;
  ModelLimits allow;
  allow.allow_missing_textures = true;
  const Scene s = load_mesh(dir.path / "quad.obj", diagnostics, allow);
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  const std::string& w = diagnostics.warnings()[0];
  EXPECT_TRUE(contains(w, "quad_texture.png")) << w;
  EXPECT_TRUE(contains(w, "quad.obj")) << w;
  EXPECT_TRUE(contains(w, "not found")) << w;
  EXPECT_EQ(w.find('\n'), std::string::npos);
  EXPECT_TRUE(s.textures.empty());
  ASSERT_EQ(s.triangles.size(), 2u);
  expect_near(surface_color(s, 0, {0.2f, 0.3f, 0.5f}), {0.5f, 0.25f, 1.0f});
  expect_near(surface_color(s, 1, {1, 0, 0}), {0.5f, 0.25f, 1.0f});
}

TEST(MeshIoObj, MissingMtlWarnsAndUsesWhite) {
  TempDir dir;
  write_file(dir.path / "quad.obj", kQuadObj);
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "quad.obj", diagnostics);
  ASSERT_EQ(diagnostics.warnings().size(), 1u);
  EXPECT_TRUE(contains(diagnostics.warnings()[0], "quad.mtl")) << diagnostics.warnings()[0];
  expect_near(surface_color(s, 0, {1, 0, 0}), {1, 1, 1});
}

TEST(MeshIoObj, TextureOptionsScaleAndOffsetUvs) {
  TempDir dir;
  write_file(dir.path / "quad.obj", kQuadObj);
  write_file(dir.path / "quad.mtl", "newmtl paint\nmap_Kd -s 2 2 1 -o 0.5 0 0 tex.png\n");
  write_file(dir.path / "tex.png", base64_decode(kPngRgb2x2));
  Diagnostics diagnostics;
  const Scene s = load_mesh(dir.path / "quad.obj", diagnostics);
  EXPECT_TRUE(diagnostics.warnings().empty()) << diagnostics.warnings().front();
  // (0.25, 0.75) * 2 + (0.5, 0) = (1.0, 1.5); flipped v: -0.5.
  const size_t v0 = vertex_at(s, {0, 0, 0});
  EXPECT_NEAR(s.uvs[v0].x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.uvs[v0].y, -0.5f, 1e-6f);
}

TEST(MeshIoObj, ConcavePolygonIsTriangulatedInside) {
  TempDir dir;
  // An L-shaped hexagon, area 3, counter-clockwise seen from +z.
  write_file(dir.path / "ell.obj",
             "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n");
  Diagnostics diagnostics;
  const Scene s = load_obj(dir.path / "ell.obj", diagnostics);
  ASSERT_EQ(s.triangles.size(), 4u);
  double area = 0.0;
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3 i = s.triangles[t];
    const glm::vec3 c =
        glm::cross(s.positions[i.y] - s.positions[i.x], s.positions[i.z] - s.positions[i.x]);
    EXPECT_GT(c.z, 0.0f);
    area += 0.5 * double(glm::length(c));
  }
  EXPECT_NEAR(area, 3.0, 1e-6);
  EXPECT_TRUE(s.uvs.empty());
  EXPECT_TRUE(s.normals.empty());
  EXPECT_TRUE(s.materials.empty());
  expect_near(surface_color(s, 0, {1, 0, 0}), {1, 1, 1});
}

TEST(MeshIoObj, FaceIndexOutOfRange) {
  TempDir dir;
  write_file(dir.path / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  Diagnostics diagnostics;
  const std::string message =
      expect_input_error([&] { load_obj(dir.path / "bad.obj", diagnostics); }, "bad.obj");
  EXPECT_TRUE(contains(message, "9 out of range (3 vertices)")) << message;
}

// ---- images ----------------------------------------------------------------------------------

TEST(MeshIoImage, SixteenBitGreyAndTransparentPixels) {
  TempDir dir;
  write_file(dir.path / "grey16.png", base64_decode(kPngGrey16));
  const Texture g = load_texture_image(dir.path / "grey16.png");
  ASSERT_EQ(g.width, 2);
  ASSERT_EQ(g.height, 1);
  expect_near(g.texel(0, 0), glm::vec3(srgb(32768.0f / 65535.0f)));
  expect_near(g.texel(1, 0), {1, 1, 1});
  // Alpha is ignored, and in particular not premultiplied into the colour.
  write_file(dir.path / "rgba.png", base64_decode(kPngRgbaTransparent));
  const Texture t = load_texture_image(dir.path / "rgba.png");
  expect_near(t.texel(0, 0), {srgb(200.0f / 255.0f), srgb(100.0f / 255.0f), srgb(50.0f / 255.0f)});
  expect_input_error([&] { load_texture_image(dir.path / "none.png"); }, "none.png");
  write_file(dir.path / "junk.png", "this is not an image");
  expect_input_error([&] { load_texture_image(dir.path / "junk.png"); }, "junk.png");
}

// The reader is chosen by the first bytes and is PNG's or JPEG's only: a PNG named .tga loads,
// and a valid PPM named .png is refused, where OpenImageIO alone would hand it to its PNM reader
// (as it would hand a broken PNG to each of its ~28 readers, not all safe on hostile bytes).
TEST(MeshIoImage, OnlyPngAndJpegTellingByTheirFirstBytes) {
  TempDir dir;
  const std::string png = base64_decode(kPngGrey16);
  write_file(dir.path / "grey16.tga", png);
  EXPECT_EQ(load_texture_image(dir.path / "grey16.tga").width, 2);
  EXPECT_EQ(decode_texture_image(png, "part.jpg").width, 2);
  const std::string jpeg = read_file(testing::source_dir() / "tests/fuzz/corpus/texture/rgb.jpg");
  EXPECT_GT(decode_texture_image(jpeg, "part.png").width, 0);
  const std::string ppm = std::string("P6\n1 1\n255\n") + std::string("\xff\x00\x00", 3);
  write_file(dir.path / "red.png", ppm);
  const std::string message =
      expect_input_error([&] { load_texture_image(dir.path / "red.png"); }, "red.png");
  EXPECT_TRUE(contains(message, "not a PNG or JPEG image")) << message;
  expect_input_error([&] { decode_texture_image(ppm, "part.png"); }, "part.png");
}

// ---- broken files ----------------------------------------------------------------------------

TEST(MeshIoBroken, TruncatedGlb) {
  UNSCATTER_SHARED_DATA(data);
  TempDir dir;
  const std::string duck = read_file(data / "meshes/duck/Duck.glb");
  const fs::path file = dir.path / "Duck.glb";
  write_file(file, duck.substr(0, 2000));
  Diagnostics diagnostics;
  expect_input_error([&] { load_mesh(file, diagnostics); }, "Duck.glb");
}

TEST(MeshIoBroken, EmptyGarbageMissingAndFaceless) {
  TempDir dir;
  Diagnostics diagnostics;
  write_file(dir.path / "empty.glb", "");
  EXPECT_TRUE(contains(
      expect_input_error([&] { load_mesh(dir.path / "empty.glb", diagnostics); }, "empty.glb"),
      "empty"));
  write_file(dir.path / "empty.obj", "");
  expect_input_error([&] { load_mesh(dir.path / "empty.obj", diagnostics); }, "empty.obj");
  write_file(dir.path / "garbage.gltf",
             "{ \"asset\": {\"version\": \"2.0\" }, this is not json\n]]");
  expect_input_error([&] { load_mesh(dir.path / "garbage.gltf", diagnostics); }, "garbage.gltf");
  write_file(dir.path / "faceless.obj", "# only points\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_TRUE(
      contains(expect_input_error([&] { load_mesh(dir.path / "faceless.obj", diagnostics); },
                                  "faceless.obj"),
               "no triangles"));
  EXPECT_TRUE(
      contains(expect_input_error([&] { load_mesh(dir.path / "nonexistent.obj", diagnostics); },
                                  "nonexistent.obj"),
               "not found"));
  expect_input_error([&] { load_mesh(dir.path / "nonexistent.glb", diagnostics); },
                     "nonexistent.glb");
  write_file(dir.path / "model.stl", "solid x\nendsolid x\n");
  EXPECT_TRUE(contains(
      expect_input_error([&] { load_mesh(dir.path / "model.stl", diagnostics); }, "model.stl"),
      "unsupported"));
  write_file(dir.path / "binary.obj", std::string("\x00\x01\xff\xfe garbage \x00 f 1 2 3\n", 24));
  expect_input_error([&] { load_mesh(dir.path / "binary.obj", diagnostics); }, "binary.obj");
  // A valid glTF without any mesh.
  write_file(dir.path / "nomesh.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
      "nodes": [{"name": "empty"}]})");
  expect_input_error([&] { load_mesh(dir.path / "nomesh.gltf", diagnostics); }, "nomesh.gltf");
  // A node cycle must not recurse forever.
  write_file(dir.path / "cycle.gltf", R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
      "nodes": [{"children": [1]}, {"children": [0]}]})");
  expect_input_error([&] { load_mesh(dir.path / "cycle.gltf", diagnostics); }, "cycle.gltf");
}

// Every prefix and many single-byte corruptions of a real GLB either load or end in an
// InputError: never a crash, never another exception.
TEST(MeshIoBroken, CorruptedGlbNeverCrashes) {
  UNSCATTER_SHARED_DATA(data);
  TempDir dir;
  const std::string duck = read_file(data / "meshes/duck/Duck.glb");
  const fs::path file = dir.path / "Duck.glb";
  std::mt19937 rng(12345);
  auto try_load = [&](const std::string& bytes, const std::string& what) {
    testing::expect_loads_or_input_error(file, bytes, what);
  };
  for (size_t length = 0; length < duck.size(); length += 1 + duck.size() / 97)
    try_load(duck.substr(0, length), "prefix " + std::to_string(length));
  // The JSON chunk is at the start; corrupt it more often than the binary chunk.
  for (int i = 0; i < 150; ++i) {
    std::string bytes = duck;
    const size_t limit = i % 3 == 0 ? bytes.size() : std::min<size_t>(bytes.size(), 4000);
    const size_t at = std::uniform_int_distribution<size_t>(0, limit - 1)(rng);
    const char digits[] = "0123456789-9";
    bytes[at] = i % 2 ? digits[rng() % 12] : char(rng() & 0xff);
    try_load(bytes, "corruption at " + std::to_string(at));
  }
}

}  // namespace
}  // namespace unscatter
